# Joint-limit avoidance on a simulated Franka Panda (7-DOF, redundant; issue 34).  Camera on
# the flange, four points of a 0.1 m square, desired view 0.5 m ahead.  The start is moved
# along the arm's self-motion so that the plain law (arm.avoidance: none) drives joint 7 into
# its upper limit at iteration 12 and joint 3 into its upper limit at ~205, where the simulated
# arm stops them; from ~300 on the feature error stops decreasing (‖e‖ 0.27 -> 0.047, flat for
# thousands of iterations: 7 joints minus 2 blocked leave 5 for a 6-DOF task).  With
# the Chaumette–Marchand secondary task (arm.avoidance: iterative, as vpServo::
# secondaryTaskJointLimitAvoidance, thresholds arm.rho/rho1/lambda_tune) it converges with
# every joint inside its range (47 iterations, joint 7 at 7 % of its range from its limit).
# Set arm.avoidance: none below to see the stall.
# Poses [tx, ty, tz, θux, θuy, θuz] (m, rad); joints in rad.
/**:
  ros__parameters:
    target.type: square
    target.side: 0.1
    desired_pose: [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world
    arm.model: panda
    arm.mount: eye_in_hand
    arm.hand_eye: [0.0, 0.05, 0.02, 0.0, 0.0, 0.0]
    arm.goal_joints: [-0.444, -0.1684, 0.5839, -2.7382, 0.1709, 0.4291, 2.8258]

sim_robot:
  ros__parameters:
    robot.type: arm
    arm.initial_joints: [-0.9409, -0.3052, 1.1574, -2.7299, 0.041, 0.4097, 1.733]
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    camera.u0: 319.5
    camera.v0: 239.5
    camera.width: 640
    camera.height: 480
    mode: lockstep
    dt: 1.0
    rate_hz: 20.0
    render.dot_radius_px: 4.0
    render.mark_radius_px: 6.0
    render.supersample: 4

feature_extractor:
  ros__parameters:
    extractor: dots
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_xy
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    feature_timeout: 0.5
    convergence_tolerance: 1.0e-5
    cmd_type: twist_stamped
    arm.avoidance: iterative
    arm.rho: 0.1
    arm.rho1: 0.3
    arm.lambda_tune: 0.7
