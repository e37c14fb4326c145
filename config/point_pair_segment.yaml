# Two points servoed with s4 = (gx, gy, l, α): the segment's midpoint, length and orientation
# (thesis 2.5–2.6, with the λ2 ½ fix of the digest). Four features fix four DOF; the camera's
# motion about the remaining two is the pseudo-inverse's least-norm choice.
/**:
  ros__parameters:
    target.type: points
    target.points: [-0.3, 0.0, 0.0, 0.3, 0.0, 0.0]
    desired_pose: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.15, -0.1, 2.4, 0.0, 0.0, 0.5]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_pair_segment
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    convergence_tolerance: 1.0e-5
