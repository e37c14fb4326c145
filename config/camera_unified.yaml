# Point servoing through a hyperbolic mirror (unified model, ξ = 0.8): the four dots are
# lifted to the unit sphere and controlled with the spherical point features (φ, θ)
# (thesis 2.15), which any central camera gives. Poses are cTo = [tx, ty, tz, θux, θuy, θuz]
# (m, rad). The same file drives the four nodes and the core runner (vs-ros sim).
/**:
  ros__parameters:
    target.type: square
    target.side: 1.0
    desired_pose: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: hyperbolic
    camera.fu: 300.0
    camera.fv: 300.0
    camera.xi: 0.8
    camera.width: 640
    camera.height: 480
    initial_pose: [0.2, -0.1, 2.5, 0.15, -0.1, 0.7]
    mode: lockstep
    dt: 1.0
    render.dot_radius_px: 3.0
    render.mark_radius_px: 4.2

feature_extractor:
  ros__parameters:
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_spherical
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    convergence_tolerance: 1.0e-4
