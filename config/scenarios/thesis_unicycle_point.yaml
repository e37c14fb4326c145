# Thesis §3.1 ([T]): a unicycle base carrying a paracatadioptric camera that looks up at one point
# (the ceiling); the base realises only the camera's vy and ωz, controlled from the point's
# spherical coordinates s = (φ, θ) (2.15) with the law (3.2) = (1.16) on those two columns.
# Depth guess |P̂z| = 0.8 m (the true |Pz| is 1 m, the point 63° off the optical axis), ‖P̂‖ = |P̂z|/|p_sz| (§3.1.2); the optical axis
# is tilted 0.05 rad from the robot axis (the thesis's misalignment; desired_pose is the base at
# the origin with that mount).  λ = 0.1 (cases 1–3), 0.05 (case 4, large rotation); case 5 adds
# the calibration errors û0 = u0 − 15 %, v̂0 = v0 + 17 %, f̂u = fu + 10 %, f̂v = fv + 20 %
# (image measurement: calibration errors act only through the image).  The thesis's initial poses
# are not given (real robot); ours are the robot.base_pose values below.
/**:
  ros__parameters:
    target.type: points
    target.points: [2.0, 0.0, 1.5]
    desired_pose: [0.02387346205, 0.007384927216, -0.499375130197, -0.025910438199, -0.049120105055, 1.570439569584]

sim_robot:
  ros__parameters:
    camera.model: paracatadioptric
    camera.fu: 200.0
    camera.fv: 200.0
    robot.type: unicycle
    robot.base_pose: [0.3, -0.3, 0.4]
    robot.mount: [0.5, 0.05, 0.3]
    robot.dof: [1, 5]
    mode: lockstep
    dt: 1.0
    render.mark_radius_px: 0.0

feature_extractor:
  ros__parameters:
    tracker.initial: nearest

spherical_features:
  ros__parameters:
    feature: point_spherical
    depth.source: constant
    depth.constant: 0.8

controller:
  ros__parameters:
    law: current
    lambda: 0.1
    dof: [1, 5]
    convergence_tolerance: 1.0e-4

reproduce:
  ros__parameters:
    title: Thesis §3.1, point servoing of a unicycle with s = (φ, θ)
    source: '[T] §3.1.2, Figs. 3.2–3.6'
    quick: true
    max_iterations: 3000
    quick_variants: ['case 1 λ=0.1', 'case 4 λ=0.05', 'case 4 λ=0.1']
    variants:
    - 'case 1 λ=0.1; robot.base_pose=[0.3, -0.3, 0.4]'
    - 'case 2 λ=0.1; robot.base_pose=[-0.4, 0.3, -0.6]'
    - 'case 3 λ=0.1; robot.base_pose=[0.6, 0.5, 1.0]'
    - 'case 4 λ=0.05; lambda=0.05; robot.base_pose=[0.2, -0.2, 2.6]'
    - 'case 4 λ=0.1; lambda=0.1; robot.base_pose=[0.2, -0.2, 2.6]'
    - 'case 5 calibration errors λ=0.1 (image, s* taught); measurement=image; teach=true; camera_info.error=[0.10, 0.20, -0.15, 0.17]; robot.base_pose=[0.3, -0.3, 0.4]'
    - 'case 5 calibration errors λ=0.1 (image, s* from the model); measurement=image; max_iterations=600; camera_info.error=[0.10, 0.20, -0.15, 0.17]; robot.base_pose=[0.3, -0.3, 0.4]'
    - 'case 1 λ=0.1 (image, no calibration error); measurement=image; robot.base_pose=[0.3, -0.3, 0.4]'
    claims: [U1, U4, U5]
    claim:
      U1:
        source: '[T] §3.1.2, Figs. 3.2–3.4'
        quote: 'in the first three cases the robot reaches a pose that realises the final image'
        expect: ['case 1 λ=0.1 | converged == true', 'case 2 λ=0.1 | converged == true',
                 'case 3 λ=0.1 | converged == true']
        note: 'With two features only the image of the point is fixed, not the robot pose (t err/R err are to the taught base pose and need not vanish).'
      U4:
        source: '[T] §3.1.2, Fig. 3.5'
        quote: 'for the fourth case (large rotation) λ = 0.05; this low gain gives smoother errors and velocities'
        expect: ['case 4 λ=0.05 | converged == true',
                 'case 4 λ=0.05 | max_jump < case 4 λ=0.1 | max_jump']
      U5:
        source: '[T] §3.1.2, Fig. 3.6'
        quote: 'with the calibration errors added, the system once more converges to the final image'
        expect: ['case 5 calibration errors λ=0.1 (image, s* taught) | converged == true']
        note: 's* is taught (measured with the same miscalibrated camera at the desired pose), as in the thesis; with s* computed from the model instead, the measured s never matches it and the base wanders off (row below).  Investigated: with the point 27° off the optical axis (our first choice) the 63 px principal-point error puts the estimated image centre outside the circle the point describes as the base turns, and case 5 fails even with a taught s*; 63° off axis (here) it converges.'
