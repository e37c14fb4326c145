# Thesis §3.3.2 ([T]): a sphere with the general features s_n1 = O/R (2.52) and the classical law
# (1.16) = (3.9).  Perspective camera: ping-pong ball R = 2 cm, centring s* = (0, 0, τ*), λ = 0.5;
# R̂ = 10R; calibration errors û0 −25 %, v̂0 +57 %, f̂u +35 %, f̂v −47 % (image measurement, s*
# taught).  Paracatadioptric: R = 4 cm, λ = 0.1, R̂ = 0.2R (thesis: ~600 iterations).  Fish-eye:
# football R = 9.5 cm, λ = 0.1; the thesis measures s_n1 from spherical moments (2.105, App. D.2);
# our image extractor has no fish-eye sphere moments, so the fish-eye runs in geometry mode only
# (the sphere families are camera-agnostic there).  The thesis's poses are not given (real robot);
# ours are below.  Perspective runs use dt = 0.1 (λ dt = 0.05, so R̂ = 10R stays stable in
# discrete time), the others dt = 1 (one iteration = one control step).
# The node sections run the perspective ideal case: `vs-ros run config/scenarios/thesis_sphere.yaml`.
/**:
  ros__parameters:
    target.type: sphere
    target.radius: 0.02
    desired_pose: [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]

sim_robot:
  ros__parameters:
    camera.model: perspective
    camera.fu: 500.0
    camera.fv: 500.0
    initial_pose: [0.06, -0.04, 0.4, 0.0, 0.0, 0.0]
    mode: lockstep
    dt: 0.1

feature_extractor:
  ros__parameters:
    extractor: sphere

spherical_features:
  ros__parameters:
    feature: sphere_centre

controller:
  ros__parameters:
    law: current
    lambda: 0.5
    convergence_tolerance: 2.0e-3  # image measurement (nodes); the geometry runs set 1.0e-4

reproduce:
  ros__parameters:
    title: Thesis §3.3.2, sphere with s_n1 = O/R on three cameras
    source: '[T] §3.3.2, Theorems 3.2–3.3, Figs. 3.18–3.23'
    quick: true
    max_iterations: 5000
    quick_variants: ['perspective ideal', 'paracatadioptric ideal', 'paracatadioptric R̂=0.2R']
    variants:
    - 'perspective ideal; convergence_tolerance=1.0e-4'
    - 'perspective R̂=10R; radius.estimate=0.2; convergence_tolerance=1.0e-4'
    - 'perspective calibration errors (image, s* taught); measurement=image; teach=true; camera_info.error=[0.35, -0.47, -0.25, 0.57]; convergence_tolerance=1.0e-4'
    - 'paracatadioptric ideal; camera.model=paracatadioptric; camera.fu=200.0; camera.fv=200.0; target.radius=0.04; lambda=0.1; dt=1.0; desired_pose=[0.2, 0.1, 0.5, 0.0, 0.0, 0.0]; initial_pose=[-0.1, 0.25, 0.7, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-4'
    - 'paracatadioptric R̂=0.2R; camera.model=paracatadioptric; camera.fu=200.0; camera.fv=200.0; target.radius=0.04; radius.estimate=0.008; lambda=0.1; dt=1.0; desired_pose=[0.2, 0.1, 0.5, 0.0, 0.0, 0.0]; initial_pose=[-0.1, 0.25, 0.7, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-4'
    - 'paracatadioptric ideal (image); measurement=image; max_iterations=600; convergence_tolerance=2.0e-3; camera.model=paracatadioptric; camera.fu=200.0; camera.fv=200.0; target.radius=0.04; lambda=0.1; dt=1.0; desired_pose=[0.2, 0.1, 0.5, 0.0, 0.0, 0.0]; initial_pose=[-0.1, 0.25, 0.7, 0.0, 0.0, 0.0]'
    - 'fish-eye ideal (geometry only); camera.model=fisheye; camera.k=[1.0, -0.05]; camera.fu=250.0; camera.fv=250.0; target.radius=0.095; lambda=0.1; dt=1.0; desired_pose=[0.1, 0.0, 0.6, 0.0, 0.0, 0.0]; initial_pose=[-0.2, 0.15, 0.9, 0.0, 0.0, 0.0]; convergence_tolerance=1.0e-4'
    claims: [S1, S10R, Scal, Spara, Sslow, Sfish]
    claim:
      S1:
        source: '[T] §3.3.2, Fig. 3.20'
        quote: 'ideal case (R̂ = R): L L̂⁺ = I3, a nice exponential decrease of the errors'
        expect: ['perspective ideal | converged == true', 'paracatadioptric ideal | converged == true']
      S10R:
        source: '[T] §3.3.2, Fig. 3.21(c)'
        quote: 'R̂ = 10R (perspective): the control converges, fast'
        expect: ['perspective R̂=10R | converged == true',
                 'perspective R̂=10R | iterations < perspective ideal | iterations']
      Scal:
        source: '[T] §3.3.2, Fig. 3.22, Theorem 3.3'
        quote: 'with û0 −25 %, v̂0 +57 %, f̂u +35 %, f̂v −47 % the system converges, although only local stability was proved'
        expect: ['perspective calibration errors (image, s* taught) | converged == true']
      Spara:
        source: '[T] §3.3.2, Figs. 3.19–3.20'
        quote: 's_n1 is validated on a paracatadioptric system (ξ = 1) as well'
        expect: ['paracatadioptric ideal (image) | converged == true']
        note: 'From rendered images ‖e‖ settles at the extraction accuracy (~1e-3 for s = O/R ≈ 12), so this run uses ‖e‖ < 2e-3.'
      Sslow:
        source: '[T] §3.3.2, Fig. 3.21(d)'
        quote: 'R̂ = 0.2R (paracatadioptric): slow convergence (600 iterations); R̂ acts as a gain'
        expect: ['paracatadioptric R̂=0.2R | converged == true',
                 'paracatadioptric R̂=0.2R | iterations > 3 * paracatadioptric ideal | iterations',
                 'paracatadioptric R̂=0.2R | iterations > 300', 'paracatadioptric R̂=0.2R | iterations < 1200']
      Sfish:
        source: '[T] §3.3.2, Fig. 3.23'
        quote: 'with a fish-eye camera (no single viewpoint), s_n1 from spherical moments, the control converges'
        expect: ['fish-eye ideal (geometry only) | converged == true']
        note: 'Geometry mode only (s_n1 from the true sphere, not from fish-eye spherical moments): this checks the control, not the fish-eye measurement.'
