# 2.5D visual servoing (Malis, Chaumette & Boudet 1999) on one AprilTag: s = (x, y) of the tag
# centre, log(Z/Z*) (ViSP vpFeatureDepth, L = [0, 0, −1/Z, −y, x, 0]) and θu of c*R_c
# (vpFeatureThetaU cdRc), the pose from the tag's corners every frame (cv2.solvePnP,
# SOLVEPNP_IPPE_SQUARE, through the camera model of the CameraInfo). ViSP's servoSimu3D start
# cMo = (0.1, 0.2, 2, θu = (20°, 10°, 50°)), the goal 0.6 m in front (the tag 333 px wide: its
# tilt is then measured to ~0.5 mrad), λ = 1, dt = 0.04 s. The tag centre moves on a straight
# line in the image and stays in view (PBVS from the same start with this goal loses the tag).
# `vs-ros sim config/hybrid_2d5.yaml`, `vs-ros run config/hybrid_2d5.yaml`.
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
    feature: hybrid_2d5

controller:
  ros__parameters:
    law: current
    lambda: 1.0
    feature_timeout: 0.5
    convergence_tolerance: 4.0e-4
    cmd_type: twist_stamped
