# Pose-based visual servoing (PBVS) on one AprilTag's pose: ViSP's servoSimu3D_cdMc_CamVelocity
# (vpFeatureTranslation cdMc + vpFeatureThetaU cdRc, s = (c*t_c, θu), s* = 0, L = [[c*R_c, 0],
# [0, L_ω]], λ = 1, dt = 0.04 s; start cMo = (0.1, 0.2, 2, θu = (20°, 10°, 50°)), goal
# cdMo = (0, 0, 1)). The pose comes from the tag's four corners every frame (cv2.solvePnP,
# SOLVEPNP_IPPE_SQUARE, through the camera model of the CameraInfo). The camera centre moves on
# a straight line: path / chord <= 1.02 (docs/PHOTOMETRIC_PBVS.md).
# `vs-ros sim config/pbvs_tag.yaml`, `vs-ros run config/pbvs_tag.yaml`.
/**:
  ros__parameters:
    target.type: tag
    target.tag_dictionary: apriltag_36h11
    target.tag_id: 0
    target.tag_side: 0.25
    desired_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 800.0
    camera.fv: 800.0
    camera.u0: 319.5
    camera.v0: 239.5
    camera.width: 640
    camera.height: 480
    initial_pose: [0.1, 0.2, 2.0, 0.3490658503988659, 0.17453292519943295, 0.8726646259971648]
    mode: lockstep
    dt: 0.04
    rate_hz: 25.0
    render.supersample: 4
    render.noise_sigma: 0.5
    render.blur_sigma: 0.5

feature_extractor:
  ros__parameters:
    extractor: tags
    tags.refine: edges

spherical_features:
  ros__parameters:
    feature: pbvs

controller:
  ros__parameters:
    law: current
    lambda: 1.0
    feature_timeout: 0.5
    convergence_tolerance: 4.0e-4
    cmd_type: twist_stamped
