# The default planar polygon (an irregular non-convex pentagon) seen by a pinhole camera and
# servoed with the classical image moments of its region (Chaumette 2004, Tahri-Chaumette 2005;
# docs/features.md): s = (xg, yg, an, α, Ia, Ist), the centroid, the normalised area
# an = Z*√(a*/a), the orientation α = ½atan2(2μ11, μ20 − μ02) and two invariants of the
# second-order centred moments (thesis 2.92 and Tahri's scale/translation invariant) for ωx, ωy.
# Six DOF (the pentagon has no symmetry). Desired plane in L, mean law.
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
    feature: polygon_image_moments
    depth.source: desired

controller:
  ros__parameters:
    law: mean
    lambda: 0.3
    convergence_tolerance: 3.0e-4
