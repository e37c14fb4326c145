# Thesis §3.1: a unicycle mobile base carries a camera looking up (optical axis vertical, the
# camera's y axis forward) at a point on the ceiling. The base can only realise the camera's
# vy and ωz, so the controller commands those two DOF (dof: [1, 5]) from the point's
# spherical coordinates (φ, θ) (thesis 2.15, 3.1–3.2), with the constant depth |P̂z| = 0.8 m
# the thesis uses. desired_pose is cTo of the base at the world origin with this mount.
/**:
  ros__parameters:
    target.type: points
    target.points: [1.0, 0.0, 2.5]
    desired_pose: [0.0, 0.0, -0.5, 0.0, 0.0, 1.5707963267948966]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 400.0
    camera.fv: 400.0
    robot.type: unicycle
    robot.base_pose: [0.3, -0.3, 0.4]
    robot.mount: [0.5, 0.0, 0.0]
    robot.dof: [1, 5]
    mode: lockstep
    dt: 1.0
    render.mark_radius_px: 0.0

feature_extractor:
  ros__parameters:
    tracker.initial: nearest

spherical_features:
  ros__parameters:
    feature: point_spherical
    depth.source: constant
    depth.constant: 0.8

controller:
  ros__parameters:
    law: current
    lambda: 0.1
    dof: [1, 5]
    convergence_tolerance: 1.0e-4
