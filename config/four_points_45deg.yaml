# The J⊕ paper's first simulation (Lapresté et al. §3.3): a 1 m square of four points,
# desired camera 3 m in front of it (centred, fronto-parallel), f = 500 px, principal point at
# the image centre, 640×480, λ = 0.2, initial pose rotated 45° about the optical axis.
# Poses are cTo = [tx, ty, tz, θux, θuy, θuz] (m, rad): the target frame in the camera frame.
# The same file drives the four nodes (ros2 run … --params-file) and the core runner.
/**:
  ros__parameters:
    target.type: square
    target.side: 1.0
    desired_pose: [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    camera.u0: 319.5
    camera.v0: 239.5
    camera.width: 640
    camera.height: 480
    initial_pose: [0.0, 0.0, 3.0, 0.0, 0.0, 0.7853981633974483]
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
