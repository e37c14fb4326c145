# Thesis §3.4.5 ([T]): the special sphere (a sphere with two surface marks P1, P2, 45° apart seen
# from O), s_n = (O/R, θu(c*R_c)) with the pose of (3.16), law (1.16), football R = 9.5 cm,
# λ = 0.1 (not restated; as §3.4.4), perspective f = 500 px.  Ideal (L L̂⁻¹ = I6); R̂ = 0.5R;
# R̂ = 2R with û0 −47 %, v̂0 +20 %, f̂u −25 %, f̂v +25 % (image measurement, s* taught); fish-eye
# (the thesis measures s_n1 from spherical moments; geometry mode only here).  Poses are ours.
# The node sections run the ideal case: `vs-ros run config/scenarios/thesis_special_sphere.yaml`.
/**:
  ros__parameters:
    target.type: special_sphere
    target.radius: 0.095
    desired_pose: [0.0, 0.0, 0.5, 0.2, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.08, -0.05, 0.7, 0.4, -0.2, 0.5]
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
    title: Thesis §3.4.5, special sphere with s_n
    source: '[T] §3.4.5, Figs. 3.35–3.39'
    quick: false
    max_iterations: 1500
    variants:
    - 'ideal; convergence_tolerance=1.0e-5'
    - 'R̂=0.5R; radius.estimate=0.0475; convergence_tolerance=1.0e-5'
    - 'R̂=2R + calibration errors (image, s* taught); measurement=image; teach=true; radius.estimate=0.19; convergence_tolerance=2.0e-3; camera_info.error=[-0.25, 0.25, -0.47, 0.20]'
    - 'fish-eye (geometry only); camera.model=fisheye; camera.k=[1.0, -0.05]; camera.fu=250.0; camera.fv=250.0; convergence_tolerance=1.0e-5'
    claims: [SPideal, SPR, SPcal, SPfish]
    claim:
      SPideal:
        source: '[T] §3.4.5, Fig. 3.36'
        quote: 'ideal case: L L̂⁻¹ = I6, a nice exponential decrease of the error'
        expect: ['ideal | converged == true']
      SPR:
        source: '[T] §3.4.5, Fig. 3.37'
        quote: 'R̂ = 0.5R: the control converges'
        expect: ['R̂=0.5R | converged == true']
      SPcal:
        source: '[T] §3.4.5, Fig. 3.38'
        quote: 'R̂ = 2R with û0 −47 %, v̂0 +20 %, f̂u −25 %, f̂v +25 %: the control converges'
        expect: ['R̂=2R + calibration errors (image, s* taught) | converged == true']
        note: 'Not reproduced: with û0 −47 % the lifted mark rays miss the sphere estimated from the image moments, so the marks'' depth k_i (G.3) is undefined and the features are lost at the first image; the pose-from-image (3.16) needs a fallback (e.g. clamping r² − sin²φ at 0) to survive such errors.'
      SPfish:
        source: '[T] §3.4.5, Fig. 3.39'
        quote: 'with a fish-eye camera (s_n1 from spherical moments) the control with s_n converges'
        expect: ['fish-eye (geometry only) | converged == true']
        note: 'Geometry mode only: checks the control on a fish-eye model, not the spherical-moment measurement.'
