# A board of four AprilTags (36h11, ids 0–3, 10 cm each, centres at the corners of a 30 cm
# square): every tag corner is a point (16 points), and tags that are hidden or out of the image
# simply drop out — the visible corners still give features, and the controller uses the
# matching rows of s* and L* (controller.partial_features) as long as they keep rank 6. Here the
# camera starts off to one side, rolled 45°, with tag 1 cut by the image border; it comes back
# into view as the camera servos. Desired: 1 m in front, fronto-parallel.
# Poses are cTo = [tx, ty, tz, θux, θuy, θuz] (m, rad). `vs-ros sim config/apriltag_board.yaml`.
/**:
  ros__parameters:
    target.type: tag_board
    target.tag_dictionary: apriltag_36h11
    # [id, x, y, side, angle] per tag; ids written as 0.0, 1.0 …: a ROS double array
    target.tags: [0.0, -0.15, -0.15, 0.1, 0.0,
                  1.0, 0.15, -0.15, 0.1, 0.0,
                  2.0, 0.15, 0.15, 0.1, 0.0,
                  3.0, -0.15, 0.15, 0.1, 0.0]
    desired_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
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
    initial_pose: [0.5, 0.0, 1.1, 0.0, 0.0, 0.7853981633974483]
    mode: lockstep
    dt: 1.0
    rate_hz: 20.0
    render.supersample: 4
    render.noise_sigma: 0.5
    render.blur_sigma: 0.5

feature_extractor:
  ros__parameters:
    extractor: tags
    tags.refine: edges

spherical_features:
  ros__parameters:
    feature: tag_point_xy
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    partial_features: true
    feature_timeout: 0.5
    convergence_tolerance: 5.0e-4
    cmd_type: twist_stamped
