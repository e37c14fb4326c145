# Issue 15: any roll up to 180° about the optical axis with the target kept in view.
# The J⊕ paper's square (1 m, desired 3 m ahead, f = 500 px, 640×480, λ = 0.2, dt = 1), started
# rolled by 180° — the case the classical laws cannot do (the current-L law retreats without
# bound, the desired-L law goes through the object plane).  The partitioned law
# (docs/LARGE_ROTATION.md) drives ω_z from the roll θ of the constellation, unwrapped with
# memory, and v_z from its size; the extractor centres each dot's tracking gate on the position
# predicted from the controller's last command (the first step rolls the image by 36°).
# Poses are cTo = [tx, ty, tz, θux, θuy, θuz] (m, rad): the target frame in the camera frame.
# `vs-ros run config/large_rotation.yaml`, `vs-ros sweep config/large_rotation.yaml`.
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
    initial_pose: [0.0, 0.0, 3.0, 0.0, 0.0, 3.141592653589793]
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
    tracker.command_dt: 1.0      # = sim_robot dt: each command moves the camera for 1 s

spherical_features:
  ros__parameters:
    feature: point_xy
    depth.source: ground_truth

controller:
  ros__parameters:
    law: partitioned
    lambda: 0.2
    feature_timeout: 0.5
    convergence_tolerance: 1.0e-5
    cmd_type: twist_stamped
