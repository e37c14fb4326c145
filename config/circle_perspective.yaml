# A 3D circle (a ring of outer radius R = 10 cm, 1.5 cm wide) servoed with Chaumette's ellipse
# moments s1 = (gx, gy, 4n20, 4n11, 4n02) of its perspective image (thesis 2.110), the circle's
# plane from ground truth in L. A circle's image does not change under the rotation about its
# own axis, so five DOF are controlled: ωz is left out (controller.dof).
/**:
  ros__parameters:
    target.type: circle
    target.radius: 0.1
    target.width: 0.015
    desired_pose: [0.05, 0.03, 0.8, 0.3, -0.2, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.12, -0.04, 1.1, 0.1, 0.05, 0.3]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: circle

spherical_features:
  ros__parameters:
    feature: circle_ellipse_moments
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    dof: [0, 1, 2, 3, 4]
    convergence_tolerance: 5.0e-5
