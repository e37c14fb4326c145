# Eye-to-hand servoing of a simulated UR5e (issue 34): the camera is fixed and the UR5e holds
# the target (a 0.1 m square, 5 cm past its flange) in front of it; desired view 0.5 m ahead
# (centred, fronto-parallel); the start turns the wrist-3 joint 45° (and the others a few
# degrees) from the goal joints: the target seen rotated ~45°.  λ = 0.2, dt = 1.
# The controller turns its camera twist into joint velocities (damped least squares through
# −cVe eJe: eye-to-hand, the opposite motion, as ViSP's EYETOHAND_L_cVe_eJe) on
# joint_commands (sensor_msgs/JointState, what the simulated arm obeys) and
# forward_velocity_controller/commands (std_msgs/Float64MultiArray, for ros2_control).
# Poses are [tx, ty, tz, θux, θuy, θuz] (m, rad); joints in rad.
/**:
  ros__parameters:
    target.type: square
    target.side: 0.1
    desired_pose: [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world
    arm.model: ur5e
    arm.mount: eye_to_hand
    arm.target_on_flange: [0.0, 0.0, 0.05, 0.0, 0.0, 0.0]
    arm.goal_joints: [0.0, -1.9, 1.9, -1.57, -1.57, 0.0]

sim_robot:
  ros__parameters:
    robot.type: arm
    arm.initial_joints: [0.15, -2.0, 2.1, -1.47, -1.67, 0.7853981633974483]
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
    arm.avoidance: none
