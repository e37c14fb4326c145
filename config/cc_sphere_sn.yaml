# A CC sphere (R = 10 cm, a surface mark P1 and a mark P3 on the tangent at P1, thesis §3.4)
# servoed with the new decoupled features s_n = (O/R, θu(c*R_c)) (thesis 3.14–3.15): the
# object's pose is recovered from one image (3.13), all six DOF are controlled.
/**:
  ros__parameters:
    target.type: cc_sphere
    target.radius: 0.1
    desired_pose: [0.0, 0.0, 0.7, 0.2, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.05, -0.03, 0.8, 0.1, 0.05, 0.3]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: marked_sphere

spherical_features:
  ros__parameters:
    feature: marked_sphere_sn

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    convergence_tolerance: 2.0e-3
