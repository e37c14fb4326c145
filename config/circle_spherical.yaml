# A 3D circle (a filled disc of radius R = 10 cm) seen through a hyperbolic mirror (unified
# model, ξ = 0.8), servoed with the spherical-moment features s_n1 = (η g_d, φx, φy) of the
# disc's image lifted to the unit sphere (thesis 2.113), which any central camera gives. The
# plane in L is a constant estimate, the desired pose's plane (depth.source: desired), and the
# law uses the mean of the current and desired matrices (thesis 1.27): from this initial pose
# the current-matrix law leaves the five-DOF valley. Five DOF are controlled (the rotation
# about the circle's axis is invisible): ωz is left out.
/**:
  ros__parameters:
    target.type: circle
    target.radius: 0.1
    target.width: 0.0
    desired_pose: [0.05, 0.03, 0.6, 0.3, -0.2, 0.0]

sim_robot:
  ros__parameters:
    camera.model: hyperbolic
    camera.fu: 300.0
    camera.fv: 300.0
    camera.xi: 0.8
    initial_pose: [0.1, -0.05, 0.8, 0.1, 0.05, 0.3]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: circle

spherical_features:
  ros__parameters:
    feature: circle_spherical_moments
    depth.source: desired

controller:
  ros__parameters:
    law: mean
    lambda: 0.2
    dof: [0, 1, 2, 3, 4]
    convergence_tolerance: 3.0e-4
