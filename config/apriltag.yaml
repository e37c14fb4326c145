# One AprilTag (36h11, id 0, 25 cm outer border) as the target: its four outer corners are the
# four points, in the tag's own order (printed top-left, top-right, bottom-right, bottom-left), so
# neither a mark nor tracking is needed and a roll of 180° is not ambiguous. The simulator ray
# casts the real tag bitmap (with a 1-cell white margin) onto the target plane; the extractor
# decodes it with OpenCV's ArucoDetector and refines the corners by fitting the border edges as
# great circles through the camera model (docs/TAGS.md). Desired: 0.6 m in front, fronto-parallel
# (the tag 208 px wide at f = 500 px); initial: rolled 45° about the optical axis, as the J⊕
# paper's first simulation; with `controller.law: partitioned` it also converges from a 180° roll.
# convergence_tolerance 5e-4 on ‖e‖ (normalised image units): the corners' accuracy on these
# renders (4×4 samples per pixel) is ~0.01–0.03 px; the run also requires the camera within
# 1 mm and 0.1° of the desired pose. Poses are cTo = [tx, ty, tz, θux, θuy, θuz] (m, rad).
# `vs-ros sim config/apriltag.yaml`, `vs-ros run config/apriltag.yaml`,
# `vs-ros extract frame.png --config config/apriltag.yaml`.
/**:
  ros__parameters:
    target.type: tag
    target.tag_dictionary: apriltag_36h11
    target.tag_id: 0
    target.tag_side: 0.25
    desired_pose: [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]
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
    initial_pose: [0.0, 0.0, 0.6, 0.0, 0.0, 0.7853981633974483]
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
    feature_timeout: 0.5
    convergence_tolerance: 5.0e-4
    cmd_type: twist_stamped
