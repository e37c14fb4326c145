# A filled planar polygon (the default irregular non-convex pentagon, about 26 × 21 cm) seen
# through a narrow hyperbolic-mirror camera (unified model, ξ = 0.8, f = 800 px: the region
# spans ~200 px, so its moments fix the pose to ~0.2 mm) and servoed in all six DOF with the
# spherical moments of its image lifted to the unit sphere (any central camera gives them):
# s = (gx, gy, a_s, r2, r3, φz) — the rotation invariants a_s = 1/√m000, r2 = tr(μ²)/(tr μ)²
# and r3 = ‖T‖²/m000⁵ for the translation, the centroid and the orientation φz for the
# rotation (docs/features.md). The plane in L is the desired pose's (depth.source: desired),
# and the law uses the mean of the current and desired matrices (thesis 1.27).
/**:
  ros__parameters:
    target.type: polygon
    desired_pose: [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: hyperbolic
    camera.fu: 800.0
    camera.fv: 800.0
    camera.xi: 0.8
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
