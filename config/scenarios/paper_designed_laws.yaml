# Our J⊕ designs on the paper's four-point setup ([L] §3.2), beyond the paper: a bank of J⊕
# learned at four perturbation scales (1, 0.4, 0.1, 0.02 × (50°, 1 m)), chosen by ‖e‖
# (vs_ros/core/learning/multiscale.py), a switch from J⊕ to J_i⁺ once ‖e‖ < 0.1‖s*‖
# (vs_ros/core/experiments/designed_laws.py), and the laws on cylindrical features (ρ, θ)
# ([T] (2.3), §3.2.4).  The node sections run the 180° start with the twist-space J⊕ learned at
# start (law jplus; the bank itself is not a node law yet).
/**:
  ros__parameters:
    target.type: square
    target.side: 1.0
    desired_pose: [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.0, 0.0, 3.0, 0.0, 0.0, 3.141592653589793]
    mode: lockstep
    dt: 1.0

feature_extractor:
  ros__parameters:
    extractor: dots
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_xy

controller:
  ros__parameters:
    law: jplus
    jplus.feature: point_xy
    jplus.samples: 1000
    lambda: 0.2
    convergence_tolerance: 1.0e-5

reproduce:
  ros__parameters:
    title: Our J⊕ designs (multi-scale bank, switching law) and cylindrical features
    source: 'ours, on the setup of [L] §3.2; cylindrical features [T] §3.2.4 and (2.3)'
    quick: true
    max_iterations: 25000
    quick_variants: ['180° bank (twist)', '180° cylindrical J_i+']
    variants:
    - '45° bank (twist); engine=paper; paper.start=roll45; paper.law=multi-scale J+ (twist)'
    - '160° bank (twist); engine=paper; paper.start=roll160; paper.law=multi-scale J+ (twist)'
    - '179° bank (twist); engine=paper; paper.start=roll179; paper.law=multi-scale J+ (twist)'
    - '180° bank (twist); engine=paper; paper.start=roll180; paper.law=multi-scale J+ (twist)'
    - '181° bank (twist); engine=paper; paper.start=roll181; paper.law=multi-scale J+ (twist)'
    - '50°x+50°z bank (twist); engine=paper; paper.start=x50z50; paper.law=multi-scale J+ (twist)'
    - '160° bank (pose params); engine=paper; paper.start=roll160; paper.law=multi-scale J+ (pose params)'
    - '160° J⊕ (twist) then J_i+; engine=paper; paper.start=roll160; paper.law=J+learned (twist) -> J_i+'
    - '180° bank (pose params); engine=paper; paper.start=roll180; paper.law=multi-scale J+ (pose params)'
    - '180° J⊕ (twist) then J_i+; engine=paper; paper.start=roll180; paper.law=J+learned (twist) -> J_i+'
    - '180° cylindrical J_i+; engine=paper; paper.feature=cylindrical; paper.start=roll180; paper.law=J_i+ (current)'
    - '180° cylindrical J+ desired; engine=paper; paper.feature=cylindrical; paper.start=roll180; paper.law=J+ (desired)'
    - '180° cylindrical mean; engine=paper; paper.feature=cylindrical; paper.start=roll180; paper.law=mean'
    - '180° cylindrical J⊕ (pose params); engine=paper; paper.feature=cylindrical; paper.start=roll180; paper.law=J+learned (pose params)'
    - '180° cylindrical J⊕ (twist); engine=paper; paper.feature=cylindrical; paper.start=roll180; paper.law=J+learned (twist)'
    - '180° cylindrical bank (twist); engine=paper; paper.feature=cylindrical; paper.start=roll180; paper.law=multi-scale J+ (twist)'
    - '160° cylindrical J⊕ (pose params); engine=paper; paper.feature=cylindrical; paper.start=roll160; paper.law=J+learned (pose params)'
    claims: [Dbank, Dparams, Dswitch, Tcyl, Dcyl]
    claim:
      Dbank:
        source: 'ours'
        quote: 'a twist-space multi-scale J⊕ bank converges from every start (45°–181°, 50°x+50°z) in under 150 iterations'
        expect: ['45° bank (twist) | converged == true', '160° bank (twist) | converged == true',
                 '179° bank (twist) | converged == true', '180° bank (twist) | converged == true',
                 '181° bank (twist) | converged == true', '50°x+50°z bank (twist) | converged == true',
                 '180° bank (twist) | iterations < 150', '160° bank (twist) | iterations < 150']
        note: 'Our result: the coarse J⊕ far from the goal, finer ones as ‖e‖ falls; it keeps ≥ 1.05 m from the plane at 180°.'
      Dparams:
        source: 'ours'
        quote: 'the same bank used with the paper''s pose-parameter update also converges at 180°'
        expect: ['160° bank (pose params) | converged == true', '180° bank (pose params) | converged == true']
        note: 'Converges at 160° (but within 0.23 m of the plane); at 180° it does not: in pose-parameter space the first (coarse) J⊕ step at 180° already moves the camera through the plane; the update space, not the bank, is what matters at 180°.'
      Dswitch:
        source: 'ours'
        quote: 'J⊕ (twist) far from the goal, then J_i⁺ near it, converges at 160° and 180°'
        expect: ['160° J⊕ (twist) then J_i+ | converged == true', '180° J⊕ (twist) then J_i+ | converged == true']
      Tcyl:
        source: '[T] §3.2.4 (citing Chaumette 98, Iwatsuki 05)'
        quote: 'for a rotation of π, the classical law (1.16) with Cartesian image coordinates is not judicious; cylindrical coordinates are a first solution'
        expect: ['180° cylindrical J_i+ | converged == true', '180° cylindrical J+ desired | converged == true',
                 '180° cylindrical mean | converged == true']
        note: 'With (ρ, θ) all three classical laws converge at 180° in ~51 iterations (a pure rotation), where the Cartesian J_i⁺ runs away (paper_four_points).'
      Dcyl:
        source: 'ours'
        quote: 'J⊕ learned on cylindrical features converges at 160° and 180°'
        expect: ['160° cylindrical J⊕ (pose params) | converged == true',
                 '180° cylindrical J⊕ (pose params) | converged == true',
                 '180° cylindrical J⊕ (twist) | converged == true',
                 '180° cylindrical bank (twist) | converged == true']
        note: 'Pose-parameter J⊕ converges (~800 iterations); the single twist-space J⊕ stops short (biased equilibrium, iteration limit); the bank converges in ~55.'
