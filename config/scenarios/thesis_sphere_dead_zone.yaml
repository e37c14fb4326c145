# Thesis §3.3.3 ([T]): a paracatadioptric camera with a central dead zone (40 px ≈ 22.6° around the
# optical axis for f = 200 px, ξ = 1); the motion is a rotation of π about z plus a zoom, so the
# initial and final images of the sphere are mirror images.  s_n1 = O/R moves the image of O on a
# straight line through the centre (the dead zone); s_n2 = (ρ, θ, s_z) (2.53) goes around it.
# R = 4 cm, λ = 0.1 (not given for this simulation), dt = 1.  R̂ = 5R; calibration errors
# f̂ = f + 17 %, û0 = u0 − 13 %, v̂0 = v0 + 12 % (image measurement, s* taught).
# The node sections run s_n2: `vs-ros run config/scenarios/thesis_sphere_dead_zone.yaml`.
/**:
  ros__parameters:
    target.type: sphere
    target.radius: 0.04
    desired_pose: [0.3, 0.15, 0.25, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: paracatadioptric
    camera.fu: 200.0
    camera.fv: 200.0
    camera.dead_zone_px: 40.0
    initial_pose: [-0.3, -0.15, 0.45, 0.0, 0.0, 3.141592653589793]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: sphere

spherical_features:
  ros__parameters:
    feature: sphere_cylindrical

controller:
  ros__parameters:
    law: current
    lambda: 0.1
    convergence_tolerance: 2.0e-3

reproduce:
  ros__parameters:
    title: Thesis §3.3.3, sphere on a dead-zone camera, s_n1 vs s_n2
    source: '[T] §3.3.3, Corollary 3.1, Figs. 3.24–3.26'
    quick: false
    max_iterations: 600
    variants:
    - 's_n1 ideal; feature=sphere_centre; convergence_tolerance=1.0e-5'
    - 's_n2 ideal; feature=sphere_cylindrical; convergence_tolerance=1.0e-5'
    - 's_n1 ideal (image); measurement=image; feature=sphere_centre'
    - 's_n2 ideal (image); measurement=image; feature=sphere_cylindrical'
    - 's_n2 R̂=5R; feature=sphere_cylindrical; radius.estimate=0.2; convergence_tolerance=1.0e-5'
    - 's_n2 calibration errors (image, s* taught); measurement=image; teach=true; feature=sphere_cylindrical; camera_info.error=[0.17, 0.17, -0.13, 0.12]'
    claims: [DZpath, DZimg, DZ5R, DZcal]
    claim:
      DZpath:
        source: '[T] §3.3.3, Fig. 3.24(c)'
        quote: 's_n1 induces a straight trajectory through the image centre, hence the dead zone; s_n2 goes around it'
        expect: ['s_n1 ideal | min_axis_deg < 22.6', 's_n2 ideal | min_axis_deg > 22.6',
                 's_n2 ideal | converged == true']
      DZimg:
        source: '[T] §3.3.3'
        quote: 'in a real case the object would leave the field of view and the servo would fail (s_n1)'
        expect: ['s_n1 ideal (image) | converged == false', 's_n2 ideal (image) | converged == true']
      DZ5R:
        source: '[T] §3.3.3, Fig. 3.25'
        quote: 'with R̂ = 5R the control (s_n2) converges quickly, as expected'
        expect: ['s_n2 R̂=5R | converged == true', 's_n2 R̂=5R | iterations < s_n2 ideal | iterations']
      DZcal:
        source: '[T] §3.3.3, Fig. 3.26'
        quote: 'with f̂ = f + 17 %, û0 − 13 %, v̂0 + 12 % the control (1.16) converges'
        expect: ['s_n2 calibration errors (image, s* taught) | converged == true']
