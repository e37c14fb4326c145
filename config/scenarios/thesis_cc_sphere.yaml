# Thesis §3.4.4 ([T]): the CC sphere (a sphere with a surface mark P1 and a mark P3 on the tangent
# at P1), Cowan's s_cc = (r, o_s, ζ) (3.11) vs the new s_n = (O/R, θu(c*R_c)) (3.14) and the
# alternative s = (c*t_c/R, θu) (3.17), law (1.16), R = 9.5 cm, λ = 0.1, perspective f = 500 px,
# 640×480.  Table 3.3: the same random initial poses for s_cc and s_n, a fixed desired pose.  The
# thesis does not give its pose distribution; ours (reproduce.random_poses): centre 0.35–1.0 m away
# within 25° of the optical axis, object turned by a uniform random angle ≤ 150° about a uniform
# random axis, kept when both marks are visible and in the image (seed 7).  A run fails when a
# mark or O leaves the image or a mark is hidden (fov), as P1 leaving the view does in the thesis.
# The node sections run s_n from one pose: `vs-ros run config/scenarios/thesis_cc_sphere.yaml`.
/**:
  ros__parameters:
    target.type: cc_sphere
    target.radius: 0.095
    desired_pose: [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.12, -0.08, 0.75, 0.35, -0.3, 0.6]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: marked_sphere

spherical_features:
  ros__parameters:
    feature: marked_sphere_sn

controller:
  ros__parameters:
    law: current
    lambda: 0.1
    convergence_tolerance: 2.0e-3  # image measurement (nodes); the geometry runs set 1.0e-5

reproduce:
  ros__parameters:
    title: Thesis §3.4.4, CC sphere, s_cc vs s_n (Table 3.3)
    source: '[T] §3.4.4, Table 3.3, Figs. 3.28–3.33'
    quick: true
    fov: true
    max_iterations: 1500
    batch.seed: 7
    batch.distance: [0.35, 1.0]
    batch.max_offaxis_deg: 25.0
    batch.max_rotation_deg: 150.0
    quick_variants: ['s_cc (30 random poses)', 's_n (30 random poses)']
    variants:
    - 's_cc (100 random poses); engine=batch; poses=100; feature=marked_sphere_cowan; convergence_tolerance=1.0e-5'
    - 's_n (100 random poses); engine=batch; poses=100; feature=marked_sphere_sn; convergence_tolerance=1.0e-5'
    - 's_cc (30 random poses); engine=batch; poses=30; feature=marked_sphere_cowan; convergence_tolerance=1.0e-5'
    - 's_n (30 random poses); engine=batch; poses=30; feature=marked_sphere_sn; convergence_tolerance=1.0e-5'
    - 's_cc ideal; feature=marked_sphere_cowan; convergence_tolerance=1.0e-5'
    - 's_n ideal; feature=marked_sphere_sn; convergence_tolerance=1.0e-5'
    - 's ideal; feature=marked_sphere_translation; convergence_tolerance=1.0e-5'
    - 's_cc R̂=0.5R; feature=marked_sphere_cowan; radius.estimate=0.0475; convergence_tolerance=1.0e-5'
    - 's_n R̂=0.5R; feature=marked_sphere_sn; radius.estimate=0.0475; convergence_tolerance=1.0e-5'
    - 's_n calibration errors (image, s* taught); measurement=image; teach=true; feature=marked_sphere_sn; convergence_tolerance=2.0e-3; camera_info.error=[0.35, 0.30, -0.25, 0.27]'
    - 's_cc calibration errors (image, s* taught); measurement=image; teach=true; feature=marked_sphere_cowan; convergence_tolerance=2.0e-3; camera_info.error=[0.35, 0.30, -0.25, 0.27]'
    claims: [CCtable, CCpath, CCs, CCR, CCcal]
    claim:
      CCtable:
        source: '[T] §3.4.4, Table 3.3'
        quote: 'successes on 100 random initial poses: s_cc 51, s_n 100'
        expect: ['s_n (100 random poses) | successes > s_cc (100 random poses) | successes',
                 's_n (100 random poses) | successes >= 95']
        note: 'Investigated the sampling: with object rotations ≤ 60° (marks well inside the visible cap) both succeed 100/100; with rotations ≤ 150° (many starts at the visibility limit, as in the thesis) s_cc loses the marks on some poses (its ζ rows couple translation, (3.11)), s_n never does.  The counts depend on the unspecified distribution (s_cc 85–95 of 100, s_n 100, under nine choices of seed, rotation limit, distance and cone: docs/LARGE_ROTATION.md); the ordering reproduces, the 51 % does not.'
      CCpath:
        source: '[T] §3.4.4, Table 3.3'
        quote: 'on the 51 successes of s_cc the camera travels 88 % farther on average with s_cc (1.05 m) than with s_n (0.56 m)'
        expect: ['s_cc (100 random poses) | mean_path_common > 1.2 * s_n (100 random poses) | mean_path_common']
        note: 'Same poses, paths over the poses where both succeed.'
      CCs:
        source: '[T] §3.4.4, Fig. 3.28'
        quote: 's gives a straight-line camera path; s_n a shorter path than s_cc'
        expect: ['s ideal | path < 1.01 * s ideal | chord', 's_n ideal | path < s_cc ideal | path']
      CCR:
        source: '[T] §3.4.4, Fig. 3.32, Theorem 3.5'
        quote: 'with R̂ = 0.5R the control with s_n converges'
        expect: ['s_n R̂=0.5R | converged == true']
      CCcal:
        source: '[T] §3.4.4, Fig. 3.33'
        quote: 'with û0 −25 %, v̂0 +27 %, f̂u +35 %, f̂v +30 % the control with s_n converges (and is more robust than s_cc)'
        expect: ['s_n calibration errors (image, s* taught) | converged == true']
