# A sphere (R = 10 cm) servoed with the thesis's decoupled feature s_n1 = O/R computed from the
# ellipse moments of its image (thesis 2.52, 2.56–2.58), perspective camera. Three DOF are
# controlled (a sphere's image does not depend on the camera's rotation about O).
/**:
  ros__parameters:
    target.type: sphere
    target.radius: 0.1
    desired_pose: [0.0, 0.0, 0.8, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.15, -0.1, 1.2, 0.0, 0.0, 0.0]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: sphere

spherical_features:
  ros__parameters:
    feature: sphere_centre
    radius.estimate: 0.0

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    convergence_tolerance: 2.0e-3
