# Four lines (the sides of a 0.4 m × 0.3 m rectangle, drawn 0.24 m long so they do not touch)
# servoed with the spherical line feature s_n1 = (φ, θ), φ = arcsin n1z, θ = atan2(n1y, n1x)
# of each interpretation-plane normal (thesis 2.33–2.34). Eight features, rank 6: the whole
# pose. L uses each line's true n2/d2 (depth.source: ground_truth); `constant` puts the lines
# in the plane Z = depth.constant, `desired` uses the desired lines (docs/features.md).
/**:
  ros__parameters:
    target.type: lines
    target.line_length: 0.24
    target.line_width: 0.01
    desired_pose: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.05, -0.03, 1.2, 0.1, -0.1, 0.3]
    render.supersample: 8     # finer anti-aliasing: near grid-aligned lines fit to ~1e-5 rad
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: lines

spherical_features:
  ros__parameters:
    feature: line_spherical
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    convergence_tolerance: 1.0e-5
