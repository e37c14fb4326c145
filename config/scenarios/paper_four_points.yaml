# The J⊕ paper's four-point experiment (Lapresté, Jurie, Dhome, Chaumette, §3.2–3.3, §4): a 1 m
# square, desired camera 3 m in front (θ_d = (0,0,0,0,0,3)), f = 500 px, λ = 0.2, J⊕ learned from
# 1000 perturbations (≤ 50°, ≤ 1 m).  The node sections run the 160° start with J_i⁺ (the
# current L̂⁺) through the four nodes: `vs-ros run config/scenarios/paper_four_points.yaml`.
# `vs-ros reproduce` runs the grid below with vs_ros/core/experiments (the paper's pose-parameter
# update θ ← θ − λ J⊕ e and the twist-space J⊕), plus two runs through the pipeline stages.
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
    camera.width: 640
    camera.height: 480
    initial_pose: [0.0, 0.0, 3.0, 0.0, 0.0, 2.792526803190927]
    mode: lockstep
    dt: 1.0
    render.mark_radius_px: 6.0

feature_extractor:
  ros__parameters:
    extractor: dots
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_xy
    depth.source: ground_truth

controller:
  ros__parameters:
    law: current
    lambda: 0.2
    convergence_tolerance: 1.0e-5

reproduce:
  ros__parameters:
    title: J⊕ paper, four points, classical laws vs J⊕
    source: '[L] §3.2–3.3, §4, Figs. 2–8'
    quick: true
    max_iterations: 25000
    paper.samples: 1000
    quick_variants: ['160° J_i+', '160° J+ desired', '180° J_i+', '180° J+ desired',
                     '180° J⊕ (pose params)', '160° J_i+ [pipeline stages]']
    variants:
    - '45° J_i+; engine=paper; paper.start=roll45; paper.law=J_i+ (current)'
    - '45° J+ desired; engine=paper; paper.start=roll45; paper.law=J+ (desired)'
    - '45° mean; engine=paper; paper.start=roll45; paper.law=mean'
    - '45° J⊕ (pose params); engine=paper; paper.start=roll45; paper.law=J+learned (pose params)'
    - '45° J⊕ (twist); engine=paper; paper.start=roll45; paper.law=J+learned (twist)'
    - '160° J_i+; engine=paper; paper.start=roll160; paper.law=J_i+ (current)'
    - '160° J+ desired; engine=paper; paper.start=roll160; paper.law=J+ (desired)'
    - '160° mean; engine=paper; paper.start=roll160; paper.law=mean'
    - '160° J⊕ (pose params); engine=paper; paper.start=roll160; paper.law=J+learned (pose params)'
    - '160° J⊕ (twist); engine=paper; paper.start=roll160; paper.law=J+learned (twist)'
    - '179° J_i+; engine=paper; paper.start=roll179; paper.law=J_i+ (current)'
    - '179° J+ desired; engine=paper; paper.start=roll179; paper.law=J+ (desired)'
    - '179° mean; engine=paper; paper.start=roll179; paper.law=mean'
    - '179° J⊕ (pose params); engine=paper; paper.start=roll179; paper.law=J+learned (pose params)'
    - '179° J⊕ (twist); engine=paper; paper.start=roll179; paper.law=J+learned (twist)'
    - '180° J_i+; engine=paper; paper.start=roll180; paper.law=J_i+ (current)'
    - '180° J+ desired; engine=paper; paper.start=roll180; paper.law=J+ (desired)'
    - '180° mean; engine=paper; paper.start=roll180; paper.law=mean'
    - '180° J⊕ (pose params); engine=paper; paper.start=roll180; paper.law=J+learned (pose params)'
    - '180° J⊕ (twist); engine=paper; paper.start=roll180; paper.law=J+learned (twist)'
    - '181° J_i+; engine=paper; paper.start=roll181; paper.law=J_i+ (current)'
    - '181° J+ desired; engine=paper; paper.start=roll181; paper.law=J+ (desired)'
    - '181° mean; engine=paper; paper.start=roll181; paper.law=mean'
    - '181° J⊕ (pose params); engine=paper; paper.start=roll181; paper.law=J+learned (pose params)'
    - '181° J⊕ (twist); engine=paper; paper.start=roll181; paper.law=J+learned (twist)'
    - '50°x+50°z J_i+; engine=paper; paper.start=x50z50; paper.law=J_i+ (current)'
    - '50°x+50°z J+ desired; engine=paper; paper.start=x50z50; paper.law=J+ (desired)'
    - '50°x+50°z mean; engine=paper; paper.start=x50z50; paper.law=mean'
    - '50°x+50°z J⊕ (pose params); engine=paper; paper.start=x50z50; paper.law=J+learned (pose params)'
    - '50°x+50°z J⊕ (twist); engine=paper; paper.start=x50z50; paper.law=J+learned (twist)'
    - '50°x+50°z J+ desired (digest rotation order); engine=paper; paper.start=x50z50; paper.law=J+ (desired); paper.convention=digest'
    - '50°x+50°z J_i+ (digest rotation order); engine=paper; paper.start=x50z50; paper.law=J_i+ (current); paper.convention=digest'
    - '160° J_i+ [pipeline stages]; engine=pipeline'
    - '160° J+ desired [pipeline stages]; engine=pipeline; law=desired'
    claims: [L45, L160, L50x50, L160rot, L180, Lspeed, Lpipe]
    claim:
      L45:
        source: '[L] §3.3, Figs. 3–4'
        quote: 'first simulation (45°): similar convergence with the three methods; J⊕ makes a pure rotation, the others add needless translations'
        expect: ['45° J_i+ | converged == true', '45° J+ desired | converged == true',
                 '45° J⊕ (pose params) | converged == true',
                 '45° J⊕ (pose params) | excursion < 0.05']
        note: 'All converge; J⊕ is not a pure rotation in our runs (the camera distance to the plane dips by 0.15 m; the mean law is the one that rotates purely).'
      L160:
        source: '[L] §3.3'
        quote: 'J⁺ computed at equilibrium is insufficient for satisfactory convergence (160° and 50°+50°)'
        expect: ['160° J+ desired | converged == false', '50°x+50°z J+ desired | converged == false']
        note: 'At 160° J⁺ drives the camera through the object plane in 4 iterations; at 50°x+50°z it converges in both rotation orders we tried.'
      L50x50:
        source: '[L] §3.3'
        quote: 'in the third experiment [50°α + 50°γ] the camera reaches the object plane (z = 0) with J⁺'
        expect: ['50°x+50°z J+ desired | min_depth <= 0.01',
                 '50°x+50°z J+ desired (digest rotation order) | min_depth <= 0.01']
        note: 'Investigated the rotation order (our reading cR_o = (RxRyRz)ᵀ and the digest cR_o = RxRyRz): J⁺ keeps at least 1.6 m from the plane in both; the paper gives no numbers, so its exact start (or per-step clipping) is unknown.'
      L160rot:
        source: '[L] §3.3'
        quote: 'the 160° rotation is compensated by a pure rotation with J⊕, while J_i⁺ produces a very large translation'
        expect: ['160° J⊕ (pose params) | converged == true',
                 '160° J⊕ (pose params) | excursion < 160° J_i+ | excursion',
                 '160° J⊕ (pose params) | excursion < 0.1']
        note: 'J_i⁺ does translate hugely (22 m depth excursion); J⊕ converges with far less, but it is not a pure rotation: the camera comes within 0.23 m of the plane (a radial contraction of the image read as depth, digest §5.3).'
      L180:
        source: '[L] §4, Fig. 2'
        quote: 'for a 180° rotation about the optical axis the pseudo-inverse laws no longer converge; the J⊕ method converges, with velocities compatible with a real robot'
        expect: ['180° J_i+ | converged == false', '180° J+ desired | converged == false',
                 '180° J⊕ (pose params) | converged == true', '180° J⊕ (twist) | converged == true']
        note: 'J_i⁺ runs away (t_z → km) and J⁺ crosses the plane, as stated; the paper-style pose-parameter J⊕ crosses the plane at 179°, 180° and 181° (7 iterations); a twist-space J⊕ converges, but in ~22 000 iterations. The mean law (not in the paper) converges at 179°/181° and diverges at exactly 180°.'
      Lspeed:
        source: '[L] §3.3'
        quote: 'the J⊕ velocities are always equal or smaller, although convergence is reached faster'
        expect: ['45° J⊕ (pose params) | iterations < 45° J_i+ | iterations',
                 '160° J⊕ (pose params) | iterations < 160° J_i+ | iterations',
                 '50°x+50°z J⊕ (pose params) | iterations < 50°x+50°z J_i+ | iterations']
        note: 'J⊕ needs ~3× the iterations of J_i⁺ to reach ‖e‖ < 1e-4 px: a constant J⊕ learned with 50°/1 m perturbations is a poor inverse near the goal (J⊕L* has small eigenvalues).'
      Lpipe:
        source: 'consistency check (not a seed claim)'
        quote: 'the pipeline stages (what the nodes run) give the same outcome as the experiment code'
        expect: ['160° J_i+ [pipeline stages] | converged == true',
                 '160° J+ desired [pipeline stages] | converged == false']
