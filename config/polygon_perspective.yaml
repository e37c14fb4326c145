# The default planar polygon (an irregular non-convex pentagon) seen by a pinhole camera and
# servoed in all six DOF with the same spherical-moment features as polygon_spherical.yaml,
# s = (gx, gy, a_s, r2, r3, φz) (docs/features.md): the perspective image is lifted to the
# unit sphere with the area weight p_sz³ (thesis 2.64). Desired plane in L, mean law.
/**:
  ros__parameters:
    target.type: polygon
    desired_pose: [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.06, -0.04, 0.6, 0.15, -0.1, 0.3]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: polygon

spherical_features:
  ros__parameters:
    feature: polygon_spherical_moments
    depth.source: desired

controller:
  ros__parameters:
    law: mean
    lambda: 0.3
    convergence_tolerance: 3.0e-4
