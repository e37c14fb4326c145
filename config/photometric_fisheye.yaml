# Photometric visual servoing on the sphere through a fish-eye camera (Caron, Marchand & Mouaddib,
# "Photometric visual servoing for omnidirectional cameras", Autonomous Robots 2013): the
# luminance_spherical feature, each pixel's intensity at the sphere point the equidistant model
# lifts it to, rows −∇I_Sᵀ(X_S X_Sᵀ − I)/ρ and −(∇I_S × X_S)ᵀ with ∇I_S from the image gradient
# through the model's projection Jacobian (vs_ros/core/features/luminance.py). Camera: an
# equidistant fish-eye, f = 300 px, 320×240 (±31° across the width); the built-in procedural
# texture on a 0.96 × 0.69 m plane (its edges in view); ViSP's start and goal, law and schedule
# as config/photometric.yaml (λ = 30, μ = 0.01 then 1e-4 after 89 commands, dt = 0.04 s).
# `vs-ros sim config/photometric_fisheye.yaml`, `vs-ros run config/photometric_fisheye.yaml`.
/**:
  ros__parameters:
    target.type: texture
    target.texture: procedural:blobs
    target.texture_size: [0.96, 0.69]
    target.texture_supersample: 1
    desired_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world

sim_robot:
  ros__parameters:
    camera.model: equidistant
    camera.fu: 300.0
    camera.fv: 300.0
    camera.u0: 159.5
    camera.v0: 119.5
    camera.width: 320
    camera.height: 240
    initial_pose: [0.0, 0.0, 1.2, 0.2617993877991494, -0.08726646259971647, 0.3490658503988659]
    mode: lockstep
    dt: 0.04
    rate_hz: 30.0

feature_extractor:
  ros__parameters:
    extractor: photometric
    photometric.feature: luminance_spherical
    photometric.depth: 1.0
    photometric.border: 10
    photometric.law: desired

spherical_features:
  ros__parameters:
    feature: luminance_spherical
    lm.mu: [0.01, 0.0001, 89.0]

controller:
  ros__parameters:
    law: current
    lambda: 30.0
    feature_timeout: 0.5
    convergence_tolerance: 1.0e-4
    cmd_type: twist_stamped
