# Thesis §3.2.4 ([T] Tatsambon Fomena 2008): four points, 6 DOF, the decoupled vector
# s_n = (r, d01, d02, ζ) of §3.2.2 with the classical law (1.16) (equivalently (3.5)), λ = 0.5,
# the point sets of Table 3.1 (object frame) and the object poses cTo = (ct_o, θu) of §3.2.4.
# Depth model |P̂_zi| = k|P*_zi| (run option depth_scale = k); ζ's frame V from (P0, P1) (the
# thesis does not say which pair).  Time step 0.1 s (λ dt = 0.05).  The node sections run
# scenario F (forward 0.6 m + π) with the NS set: `vs-ros run config/scenarios/thesis_four_points.yaml`.
/**:
  ros__parameters:
    target.type: ns
    desired_pose: [0.0, 0.0, 0.25, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 300.0
    camera.fv: 300.0
    camera.width: 800
    camera.height: 800
    initial_pose: [0.0, 0.0, 0.85, 0.0, 0.0, 3.14]
    mode: lockstep
    dt: 0.1

feature_extractor:
  ros__parameters:
    extractor: dots
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_cloud
    depth.source: ground_truth
    point_cloud.pairs: [0, 1, 0, 2]
    point_cloud.frame: [0, 1]

controller:
  ros__parameters:
    law: current
    lambda: 0.5
    convergence_tolerance: 1.0e-4  # image measurement (nodes); the geometry runs set 1.0e-6

reproduce:
  ros__parameters:
    title: Thesis §3.2.4, four points with s_n = (r, d01, d02, ζ)
    source: '[T] §3.2.4, Table 3.1, Figs. 3.8–3.14'
    quick: true
    max_iterations: 3000
    quick_variants: ['C1 CA k=2 d02', 'C1 CA k=2 d23', 'R CS exact']
    variants:
    - 'R CA exact; target.type=ca; initial_pose=[-0.21, -0.03, 0.14, 0.66, -0.82, -1.01]; convergence_tolerance=1.0e-6'
    - 'R NS exact; target.type=ns; initial_pose=[-0.21, -0.03, 0.14, 0.66, -0.82, -1.01]; convergence_tolerance=1.0e-6'
    - 'R CS exact; target.type=cs; initial_pose=[-0.21, -0.03, 0.14, 0.66, -0.82, -1.01]; convergence_tolerance=1.0e-6'
    - 'B CA exact; target.type=ca; initial_pose=[0.0, 0.0, 0.25, 0.0, 0.0, 3.14]; desired_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'B NS exact; target.type=ns; initial_pose=[0.0, 0.0, 0.25, 0.0, 0.0, 3.14]; desired_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'B CS exact; target.type=cs; initial_pose=[0.0, 0.0, 0.25, 0.0, 0.0, 3.14]; desired_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'B CA k=0.5; target.type=ca; depth_scale=0.5; initial_pose=[0.0, 0.0, 0.25, 0.0, 0.0, 3.14]; desired_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'B NS k=0.5; target.type=ns; depth_scale=0.5; initial_pose=[0.0, 0.0, 0.25, 0.0, 0.0, 3.14]; desired_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'F NA exact; target.type=na; initial_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 3.14]; convergence_tolerance=1.0e-6'
    - 'F NS exact; target.type=ns; initial_pose=[0.0, 0.0, 0.85, 0.0, 0.0, 3.14]; convergence_tolerance=1.0e-6'
    - 'C1 CA k=2 d02; target.type=ca; depth_scale=2.0; initial_pose=[0.45, 0.40, 0.07, -0.43, 0.43, -0.02]; convergence_tolerance=1.0e-6'
    - 'C1 CA k=2 d23; target.type=ca; depth_scale=2.0; point_cloud.pairs=[0, 1, 2, 3]; initial_pose=[0.45, 0.40, 0.07, -0.43, 0.43, -0.02]; convergence_tolerance=1.0e-6'
    - 'C1 CA k=2 d02 (printed θu_z = +0.02); target.type=ca; depth_scale=2.0; initial_pose=[0.45, 0.40, 0.07, -0.43, 0.43, 0.02]; convergence_tolerance=1.0e-6'
    - 'C1 CA k=2 d23 (printed θu_z = +0.02); target.type=ca; depth_scale=2.0; point_cloud.pairs=[0, 1, 2, 3]; initial_pose=[0.45, 0.40, 0.07, -0.43, 0.43, 0.02]; convergence_tolerance=1.0e-6'
    - 'C2 CS k=0.5; target.type=cs; depth_scale=0.5; initial_pose=[0.21, 0.19, 0.01, 0.44, 0.35, 0.79]; desired_pose=[0.0, 0.0, 0.75, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'C2 NS k=0.5; target.type=ns; depth_scale=0.5; initial_pose=[0.21, 0.19, 0.01, 0.44, 0.35, 0.79]; desired_pose=[0.0, 0.0, 0.75, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-6'
    - 'C3 NA k=2; target.type=na; depth_scale=2.0; initial_pose=[0.57, -0.46, 0.18, 0.40, 0.64, -0.62]; convergence_tolerance=1.0e-6'
    claims: [TR, TRcs, TB, TBk, TF, TC1, TC2, TC3]
    claim:
      TR:
        source: '[T] §3.2.4, Fig. 3.8'
        quote: 'pure rotation (CA, NS, exact depths): the rotation velocities decrease exponentially like the error on ζ'
        expect: ['R CA exact | converged == true', 'R NS exact | converged == true',
                 'R CA exact | path < 0.01', 'R NS exact | path < 0.01']
        note: 'Both converge with (almost) no camera translation: L is block-triangular and with exact depths v stays ~0.'
      TRcs:
        source: '[T] §3.2.4'
        quote: 'the coplanar symmetric configuration (CS) makes L_sn lose rank at the initial pose'
        expect: ['R CS exact | initial_rank < 6', 'B CS exact | initial_rank < 6']
        note: 'In our runs CS keeps rank 6 at the pure-rotation start R and loses it at the centred fronto-parallel start of B (the case the thesis explains by the symmetry of the spherical image); CS is also singular at every centred fronto-parallel goal (digest §4.2), the thesis mentions only the start.'
      TB:
        source: '[T] §3.2.4, Fig. 3.9'
        quote: 'back 0.6 m + π rotation (CA, NS): the system converges despite a slight initial oscillation'
        expect: ['B CA exact | converged == true', 'B NS exact | converged == true']
      TBk:
        source: '[T] §3.2.4, Fig. 3.11'
        quote: 'with |P̂_zi| = 0.5|P*_zi| (back motion, CA, NS) the system converges with satisfactory image paths'
        expect: ['B CA k=0.5 | converged == true', 'B NS k=0.5 | converged == true']
      TF:
        source: '[T] §3.2.4, Fig. 3.10'
        quote: 'forward 0.6 m + π rotation (NA, NS): the system converges'
        expect: ['F NA exact | converged == true', 'F NS exact | converged == true']
      TC1:
        source: '[T] §3.2.4, Fig. 3.12'
        quote: 'first case: for an unknown reason d02 does not give an adequate behaviour (CA); replaced by d23, s_nt = (d01, d23, r), the system converges'
        expect: ['C1 CA k=2 d02 | path > 3 * C1 CA k=2 d23 | path', 'C1 CA k=2 d23 | converged == true',
                 'C1 CA k=2 d02 (printed θu_z = +0.02) | converged == false',
                 'C1 CA k=2 d23 (printed θu_z = +0.02) | converged == true']
        note: 'θu of the object is taken with z = −0.02 (consistent with the printed camera pose, digest §1.1): d02 then still converges, but with a 10× longer camera path and twist jumps (not adequate), d23 converges directly; with the printed +0.02, d02 drives the camera through the object plane and d23 converges. The pair choice matters, as the thesis says.'
      TC2:
        source: '[T] §3.2.4, Fig. 3.13'
        quote: 'second case (k = 0.5): the system converges, even for the coplanar symmetric configuration'
        expect: ['C2 CS k=0.5 | converged == true', 'C2 NS k=0.5 | converged == true']
        note: 'CS is rank-deficient at the goal (centred, fronto-parallel), so its runs stop on ‖e‖ < 1e-6 and end a fraction of a mm to a few mm and up to 0.3° off (also B CS); NS reaches the pose.'
      TC3:
        source: '[T] §3.2.4, Fig. 3.14'
        quote: 'third case (NA, k = 2): the control converges satisfactorily despite the depth errors'
        expect: ['C3 NA k=2 | converged == true']
