# Photometric (direct) visual servoing: ViSP's photometricVisualServoingWithoutVpServo.cpp
# (Collewet & Marchand, T-RO 2011). The Klimt painting (test/data/textures/Klimt.pgm, GPL-2 data
# from Debian's visp-images-data 3.5.0-1, see its MANIFEST; target.texture: procedural:blobs runs
# without it) on a 0.6 × 0.43 m plane at Z = 0; camera px = py = 870, 320×240, (u0, v0) =
# (160, 120); desired cdMo = (0, 0, 1), start cMo = (0, 0, 1.2, θu = (15°, −5°, 20°)).
# Feature: vpFeatureLuminance (every pixel 10 px from the border, Z = 1, ViSP's 7-tap gradient);
# law: ViSP's Levenberg–Marquardt v = −λ (μ diag(H*) + H*)⁻¹ L*ᵀ (I − I*), λ = 30, μ = 0.01 for
# the first 89 commands then 1e-4, dt = 0.04 s. The extractor sends only the reduced system
# (H*, L*ᵀe: 29 numbers a frame); the features node turns it into the damped step δ, the
# estimated pose error, and the controller's current law on (δ, I₆) is exactly ViSP's command.
# Stop: ‖δ‖ < 3e-4 (≈ 0.3 mm / 0.02°; ViSP's own stop is Σe² < 1e4, see docs/PHOTOMETRIC_PBVS.md).
# `vs-ros sim config/photometric.yaml`, `vs-ros run config/photometric.yaml` (from the repo root).
/**:
  ros__parameters:
    target.type: texture
    target.texture: test/data/textures/Klimt.pgm
    target.texture_size: [0.6, 0.43]
    target.texture_supersample: 1
    desired_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 870.0
    camera.fv: 870.0
    camera.u0: 160.0
    camera.v0: 120.0
    camera.width: 320
    camera.height: 240
    initial_pose: [0.0, 0.0, 1.2, 0.2617993877991494, -0.08726646259971647, 0.3490658503988659]
    mode: lockstep
    dt: 0.04
    rate_hz: 30.0

feature_extractor:
  ros__parameters:
    extractor: photometric
    photometric.feature: luminance
    photometric.depth: 1.0
    photometric.border: 10
    photometric.law: desired

spherical_features:
  ros__parameters:
    feature: luminance
    lm.mu: [0.01, 0.0001, 89.0]

controller:
  ros__parameters:
    law: current
    lambda: 30.0
    feature_timeout: 0.5
    convergence_tolerance: 3.0e-4
    cmd_type: twist_stamped
