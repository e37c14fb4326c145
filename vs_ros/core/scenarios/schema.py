"""
The scenario / parameter schema: one format for the core runner and the nodes.

A scenario is a ROS 2 parameter file (``<node>: ros__parameters:``).  Values
every node needs (the target model, the desired pose, frame names) sit under
the ``/**`` wildcard section; the rest under each node's name.  The core
runner merges all sections, so the very same file drives both.

Poses are given as ``cTo`` — the object (target) frame in the camera optical
frame, ``[tx, ty, tz, θux, θuy, θuz]`` in metres and radians, the thesis's
``(ct_o, θu)`` (thesis §1.1.2, digest §1.1).
"""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from ..arm.config import ARM_COMMAND_PARAMS, ARM_PARAMS
from ..cameras.factory import MODELS
from ..control import partitioned
from ..kinds import EXTRACTORS, FAMILIES, IMAGE_POINT_FAMILIES, KINDS, TARGET_TYPE
from ..params import flatten, ParameterError, ParamSchema, ParamSpec

NODES = ('sim_robot', 'feature_extractor', 'spherical_features', 'controller')
#: nodes run on demand (not part of the servo loop); their sections are checked by the node
TOOL_NODES = ('jplus_learner', 'video_camera')
REPRODUCE_SECTION = 'reproduce'

POSE_HELP = 'as cTo = [tx, ty, tz, θux, θuy, θuz] (m, rad): the target frame in the camera frame'


def kind_params(attr: str) -> list[ParamSpec]:
    """
    Return every registered kind's specs of ``attr`` (``target_params``, ``extraction_params``).

    In the kinds' order, each once: a spec several kinds read (``target.radius``)
    is one object declared by one kind; two different specs of one name are an
    error.
    """
    out: dict[str, ParamSpec] = {}
    for kind in KINDS.values():
        for spec in getattr(kind, attr):
            if out.setdefault(spec.name, spec) is not spec:
                raise TypeError(f'kind {kind.name!r} declares {spec.name!r} again, differently')
    return list(out.values())


SHARED = ParamSchema([
    TARGET_TYPE,
    *kind_params('target_params'),
    ParamSpec('desired_pose', [0.0, 0.0, 3.0, 0.0, 0.0, 0.0], 'desired pose ' + POSE_HELP,
              length=6),
    ParamSpec('frames.camera', 'camera_optical_frame', 'frame id of the camera optical '
              'frame (z forward, x right, y down)'),
    ParamSpec('frames.world', 'world', 'frame id of the world / target frame'),
])

SIM_ROBOT = ParamSchema([
    ParamSpec('camera.model', 'perspective', 'camera model (thesis §1.1)', choices=MODELS),
    ParamSpec('camera.fu', 500.0, 'focal length along u (px)', min=0.0, min_exclusive=True),
    ParamSpec('camera.fv', 500.0, 'focal length along v (px)', min=0.0, min_exclusive=True),
    ParamSpec('camera.u0', -1.0, 'principal point u (px); -1 = image centre', min=-1.0),
    ParamSpec('camera.v0', -1.0, 'principal point v (px); -1 = image centre', min=-1.0),
    ParamSpec('camera.width', 640, 'image width (px)', min=16, max=8192),
    ParamSpec('camera.height', 480, 'image height (px)', min=16, max=8192),
    ParamSpec('camera.xi', -1.0, 'mirror parameter ξ of the unified model (thesis 1.3); '
              '-1 = the model default (paracatadioptric: 1)', min=-1.0, max=1.0),
    ParamSpec('camera.phi', 0.0, 'mirror parameter φ of the unified model (informative; the '
              'pixel focal lengths already include φ − ξ); 0 = unknown', min=0.0),
    ParamSpec('camera.k', [0.0], 'fish-eye ρ(φ) = k1φ + k2φ³ + … coefficients (thesis 1.5); '
              '[0] = equidistant ρ = φ'),
    ParamSpec('camera.dead_zone_px', 0.0, 'catadioptric central dead zone radius (px)',
              min=0.0),
    ParamSpec('camera.max_angle', 0.0, 'widest imaged angle from the optical axis (rad); '
              '0 = the model default', min=0.0, max=3.141592653589793),
    ParamSpec('camera_info.error', [0.0, 0.0, 0.0, 0.0], 'relative calibration errors '
              '[fu, fv, u0, v0] of the published CameraInfo (the nodes see f̂u = fu(1 + e)); '
              'reproduces the thesis robustness runs', length=4),
    ParamSpec('initial_pose', [0.0, 0.0, 3.0, 0.0, 0.0, 0.7853981633974483],
              'initial pose ' + POSE_HELP, length=6),
    ParamSpec('robot.type', 'free_flying', 'free_flying: a 6-DOF camera; unicycle: a mobile '
              'base carrying the camera (thesis §3.1), driven through robot.dof; arm: a '
              'serial arm (arm.*) driven by joint velocities (joint_commands)',
              choices=('free_flying', 'unicycle', 'arm')),
    ParamSpec('robot.base_pose', [0.0, 0.0, 0.0], 'unicycle: initial base [x, y, yaw] in the '
              'world (m, rad); replaces initial_pose', length=3),
    ParamSpec('robot.mount', [0.5, 0.0, 0.0], 'unicycle: camera mount [height (m), tilt of the '
              'optical axis from vertical (rad), tilt azimuth (rad)] (thesis §3.1.2)', length=3),
    ParamSpec('robot.dof', [1, 5], 'unicycle: the two camera twist components the base '
              "realises (default the thesis's vy, ωz)", type='int[]', length=2, min=0, max=5),
    ParamSpec('mode', 'lockstep', 'lockstep: one frame per command (deterministic, as fast as '
              'the loop); realtime: frames at rate_hz, latest command integrated',
              choices=('lockstep', 'realtime')),
    ParamSpec('rate_hz', 30.0, 'frame rate in realtime mode; lockstep: an unanswered frame is '
              're-sent after 0.9/rate_hz (same stamp, then at doubling intervals)', min=0.1,
              max=2000.0, dynamic=True),
    ParamSpec('dt', 1.0, 'simulated seconds per frame in lockstep mode (the paper iterates '
              'with dt = 1)', min=0.0, min_exclusive=True, max=10.0, dynamic=True),
    ParamSpec('time_scale', 1.0, 'simulated seconds per wall second in realtime mode',
              min=0.0, min_exclusive=True, max=100.0, dynamic=True),
    ParamSpec('idle_rate_hz', 2.0, 'while the controller commands a zero twist (converged '
              'and holding, or features lost) the pose cannot change: frames go out at this '
              'heartbeat rate instead of one per command (lockstep) or rate_hz (realtime), '
              'and a non-zero command resumes the full rate (docs/PERFORMANCE.md §8); '
              '0 = never idle', min=0.0, max=2000.0, dynamic=True),
    ParamSpec('cmd_timeout', 0.5, 'a command older than this (wall s) is treated as zero '
              'velocity', min=0.0, min_exclusive=True, dynamic=True),
    ParamSpec('cmd_type', 'twist_stamped', 'message type of the velocity command',
              choices=('twist_stamped', 'twist')),
    ParamSpec('wait_for_subscribers', 0, 'publish no frame until camera/image_raw, '
              'camera/camera_info and camera/pose each have at least this many matched '
              'subscriptions and cmd_twist a publisher (0 = start at once; vs-ros run: 1, its '
              'monitor and the extractor, 2 with --record, so that a recorded run starts at '
              'its first frame)', min=0, max=64),
    ParamSpec('wait_for_node', '', 'with wait_for_subscribers > 0: the first frame also waits '
              'until this node (a name in the same namespace) subscribes to camera/pose, so '
              'that it sees the run from its first frame ("" = no such node; vs-ros run: its '
              'monitor, whose progress lines would otherwise start late when another node '
              'already counts as a subscriber of camera/pose)'),
    ParamSpec('render.dot_radius_px', 4.0, 'radius of a rendered dot (px)', min=0.5, max=100.0),
    ParamSpec('render.mark_radius_px', 6.0, 'radius of target point 0, drawn larger as a mark '
              'that makes the first assignment unambiguous (px); 0 = not marked', min=0.0,
              max=100.0),
    ParamSpec('render.supersample', 4, 'supersampling factor per axis', min=1, max=16),
    ParamSpec('render.noise_sigma', 0.0, 'Gaussian image noise (grey levels)', min=0.0,
              max=128.0, dynamic=True),
    ParamSpec('render.seed', 0, 'noise seed', min=0),
    ParamSpec('render.blur_sigma', 0.0, 'Gaussian blur of the rendered image before the noise '
              '(px; defocus)', min=0.0, max=20.0),
    ParamSpec('render.lighting', [1.0, 0.0], 'texture target: lighting change of the current '
              'images, I = gain·I + offset ([gain, offset]; the desired image has none)',
              length=2),
    ParamSpec('render.occluder', [0.0], 'texture target: a pixel rectangle [u0, v0, u1, v1, '
              'grey] painted over the current images (partial occlusion); [0.0] = none'),
    ParamSpec('rviz.path_length', 1000, 'camera poses kept in the camera/path Path (one per '
              'frame that moved the camera, oldest dropped)', min=1, max=100000, dynamic=True),
    ParamSpec('rviz.path_min_step', 1e-4, 'a pose joins camera/path only when the camera moved '
              'more than this since the last pose kept (m, or rad of rotation): the path '
              'records motion, not frames; 0 = every frame', min=0.0, dynamic=True),
    ParamSpec('rviz.rate_hz', 30.0, 'camera/path and the camera frustum markers at most this '
              'often per second of image time, while subscribed; 0 = not published (the '
              'latched target markers always are)', min=0.0, max=2000.0, dynamic=True),
    ParamSpec('rviz.frustum_depth', 0.2, 'length of the drawn camera frustum (m)', min=0.0,
              min_exclusive=True, max=100.0),
    ParamSpec('limits.max_linear', 0.0, 'max linear speed (m/s), 0 = unlimited', min=0.0,
              dynamic=True),
    ParamSpec('limits.max_angular', 0.0, 'max angular speed (rad/s), 0 = unlimited', min=0.0,
              dynamic=True),
    ParamSpec('allow_multiple_publishers', False, 'obey cmd_twist even when several nodes '
              'publish it; false = stop (no motion, error naming them) while there is more '
              'than one (one robot obeys one controller)', dynamic=True),
] + list(ARM_PARAMS))

FEATURE_EXTRACTOR = ParamSchema([
    ParamSpec('extractor', 'auto', 'which extractor runs; auto = from target.type (dots for '
              'points, sphere moments, sphere moments + marks, circle image and spherical '
              'moments, tags for tag targets)',
              choices=('auto',) + EXTRACTORS),
    *kind_params('extraction_params'),
    ParamSpec('cmd_type', 'twist_stamped', 'message type of the velocity command it listens to '
              '(tracker.command_dt)', choices=('twist_stamped', 'twist')),
    ParamSpec('image.transport', 'raw', 'raw: sensor_msgs/Image on camera/image_raw; '
              'compressed: sensor_msgs/CompressedImage (JPEG/PNG) on '
              'camera/image_raw/compressed, as image_transport publishes it',
              choices=('raw', 'compressed')),
    ParamSpec('image.sync_tolerance', 0.0, 'an image is processed with the CameraInfo of the '
              'same stamp (|Δt| ≤ this, s); -1 = with the latest CameraInfo', min=-1.0),
    ParamSpec('overlay.rate_hz', 0.0, '~/overlay (rgb8: detections, goal, trails, servo '
              'status) at most this often per second of image time, while subscribed; 0 = off '
              '(nothing drawn, no status subscription)', min=0.0, max=1000.0, dynamic=True),
    ParamSpec('overlay.trail_length', 50, 'frames of each point kept in its overlay trail',
              min=1, max=10000, dynamic=True),
    ParamSpec('overlay.goal', 'model', 'goal drawn on the overlay: model = the target projected '
              'at desired_pose; none = no goal (e.g. when s* is taught on the controller)',
              choices=('model', 'none'), dynamic=True),
])

SPHERICAL_FEATURES = ParamSchema([
    ParamSpec('feature', 'point_xy', 'control feature family (docs/features.md)',
              choices=FAMILIES),
    ParamSpec('depth.source', 'ground_truth', 'depth used in the current interaction '
              'matrix: ground truth from the simulator pose, a constant, or the desired depth',
              choices=('ground_truth', 'constant', 'desired'), dynamic=True),
    ParamSpec('depth.constant', 0.8, 'constant depth estimate |P̂z| (m; thesis §3.1.2 uses '
              '0.8); spherical families use the distance |P̂z|/|p_sz| along each ray', min=0.0,
              min_exclusive=True, dynamic=True),
    ParamSpec('lm.mu', [0.01, 0.0001, 89.0], 'luminance families: the Levenberg–Marquardt '
              'damping [μ of the first commands, μ after, commands before the switch] of '
              "v = −λ (μ diag(H) + H)⁻¹ Mᵀe (ViSP's 0.01, 1e-4, 89); [0, 0, 0] = Gauss–Newton",
              length=3),
    ParamSpec('depth.scale', 1.0, 'depth.source desired: |P̂zi| = k |P*zi| (thesis §3.2 uses '
              'k = 0.5 and 2)', min=0.0, min_exclusive=True, dynamic=True),
    ParamSpec('radius.estimate', 0.0, 'sphere radius estimate R̂ in L (m); 0 = the true '
              'radius (thesis §3.3 uses R̂ = kR)', min=0.0, dynamic=True),
    ParamSpec('point_cloud.pairs', [0, 1, 0, 2], 'point cloud: the two point pairs whose '
              'distances are controlled (thesis §3.2; C1 shows the choice matters)',
              type='int[]', length=4, min=0),
    ParamSpec('point_cloud.frame', [0, 1], 'point cloud: the pair defining ζ’s frame',
              type='int[]', length=2, min=0),
])

CONTROLLER = ParamSchema([
    ParamSpec('law', 'current', 'the control law: L̂⁺ with L̂ current, desired, mean or blend '
              '(thesis 1.15, 1.26–1.28), jplus: the learned inverse Jacobian J⊕ (paper §2), '
              'jplus_bank: a multi-scale J⊕ bank, or partitioned: ω_z, v_z from the roll θ '
              '(unwrapped with memory) and size of the points, the rest by L̂⁺ (Corke & '
              'Hutchinson 2001; point_xy only; docs/LARGE_ROTATION.md)',
              choices=('current', 'desired', 'mean', 'blend', 'jplus', 'jplus_bank',
                       'partitioned'),
              dynamic=True),
    ParamSpec('partitioned.variant', 'rotated', 'partitioned law (docs/LARGE_ROTATION.md): '
              'rotated = in-plane error against s* rotated and scaled to the current roll and '
              'size (our design); ch2001 = e = s − s* as Corke & Hutchinson 2001',
              choices=('rotated', 'ch2001'), dynamic=True),
    ParamSpec('jplus.scales', [1.0, 0.4, 0.1, 0.02], 'jplus_bank: perturbation scales of the '
              'bank (× jplus.max_rotation / max_translation); the J⊕ whose training ‖Δs‖ '
              'matches ‖e‖ is used (our design, docs/REPRODUCTION.md)', min=0.0,
              min_exclusive=True, min_length=1),
    ParamSpec('jplus.file', '', 'J⊕ to load (.npz written by vs-ros learn); empty = learn it '
              'at start from the target model when the law is jplus'),
    ParamSpec('jplus.feature', 'point_xy', 'feature family J⊕ is learned on (must be the '
              "spherical_features node's feature; the labels are checked)", choices=FAMILIES),
    ParamSpec('jplus.samples', 1000, 'number of random perturbations (paper: 1000)', min=10,
              max=1000000),
    ParamSpec('jplus.max_rotation', 0.8726646259971648, 'largest perturbation per rotation '
              'axis (rad; paper: 50°)', min=0.0, min_exclusive=True, max=3.141592653589793),
    ParamSpec('jplus.max_translation', 1.0, 'largest perturbation per translation axis (m; '
              'paper: 1 m)', min=0.0, min_exclusive=True),
    ParamSpec('jplus.seed', 0, 'seed of the perturbations', min=0),
    ParamSpec('lambda', 0.2, 'control gain λ (1/s)', min=0.0, min_exclusive=True, max=100.0,
              dynamic=True),
    ParamSpec('blend_k', 0.5, 'weight k of the current matrix in the blend law (1.28)',
              min=0.0, min_exclusive=True, max=1.0, dynamic=True),
    ParamSpec('sv_threshold', 1e-6, 'relative singular-value threshold of the pseudo-inverse',
              min=0.0, min_exclusive=True, max=1.0, dynamic=True),
    ParamSpec('max_linear', 0.0, 'norm-preserving linear speed limit (m/s), 0 = none',
              min=0.0, dynamic=True),
    ParamSpec('max_angular', 0.0, 'norm-preserving angular speed limit (rad/s), 0 = none',
              min=0.0, dynamic=True),
    ParamSpec('dof', [0, 1, 2, 3, 4, 5], 'controlled twist components (0–5 = vx, vy, vz, ωx, '
              'ωy, ωz); the others are commanded zero (e.g. a unicycle: [1, 5], thesis 3.2)',
              type='int[]', min=0, max=5, min_length=1, dynamic=True),
    ParamSpec('partial_features', False, 'accept features whose labels are a subset of the '
              "desired ones (a tag board's visible tags): the matching rows of s* and L* are "
              'used, and the twist is zero when they have less than the rank of the controlled '
              'DOF', dynamic=True),
    ParamSpec('feature_timeout', 0.5, 'features older than this (s) → zero twist', min=0.0,
              min_exclusive=True, max=60.0, dynamic=True),
    ParamSpec('watchdog_rate_hz', 20.0, 'rate of the staleness check that publishes zero '
              'twists', min=0.1, max=1000.0),
    ParamSpec('convergence_tolerance', 1e-5, '‖e‖ below which the task is converged',
              min=0.0, min_exclusive=True, dynamic=True),
    ParamSpec('stop_on_convergence', False, 'command zero twist once converged', dynamic=True),
    ParamSpec('idle_on_convergence', True, 'the controller node: once converged, command a zero '
              'twist (as stop_on_convergence) so the robot holds still and the simulator idles '
              '(docs/PERFORMANCE.md §8) until the error exceeds the tolerance again; false = '
              'keep servoing below the tolerance, every frame computed forever (the core '
              'runner ignores it: it stops at its stop rule)', dynamic=True),
    ParamSpec('idle_timeout', 5.0, 'while holding still after convergence (zero twist), '
              'features may be this long apart (s) before the watchdog reports them lost '
              '(the simulator sends idle frames at its idle_rate_hz; a tool joining the '
              'graph may stall delivery for a second or two)', min=0.0, min_exclusive=True,
              max=600.0, dynamic=True),
    ParamSpec('cmd_type', 'twist_stamped', 'message type of the velocity command',
              choices=('twist_stamped', 'twist')),
    ParamSpec('desired.source', 'model', 's* in force (taught > file > model): model = the '
              'features/desired topic until a ~/teach; file = desired.file; taught = only '
              'after a ~/teach (docs/REAL_ROBOT.md)', choices=('model', 'taught', 'file')),
    ParamSpec('desired.file', '', 'YAML of s*, L* to load when desired.source = file'),
    ParamSpec('desired.save_path', '', 'where ~/teach and ~/save_desired write s*, L* '
              '(YAML); empty = desired.file, or not saved', dynamic=True),
    ParamSpec('dry_run', False, 'compute the twist but publish it on cmd_twist_dry_run and '
              'nothing on cmd_twist (one zero twist there when switched on)', dynamic=True),
    ParamSpec('allow_multiple_publishers', False, 'act on features even when several nodes '
              'publish them; false = zero twist and status error naming them while there is '
              'more than one', dynamic=True),
] + list(ARM_PARAMS) + list(ARM_COMMAND_PARAMS))

JPLUS_LEARNER = ParamSchema([
    ParamSpec('learn.samples', 60, 'number of random displacements around the reference',
              min=1, max=100000),
    ParamSpec('learn.max_translation', 0.05, 'largest displacement per translation axis (m)',
              min=0.0, min_exclusive=True, max=1.0),
    ParamSpec('learn.max_rotation', 0.05, 'largest displacement per rotation axis (rad)',
              min=0.0, min_exclusive=True, max=1.0),
    ParamSpec('learn.seed', 0, 'seed of the displacements', min=0),
    ParamSpec('learn.gain', 1.0, 'gain of the move-to-target law (1/s)', min=0.0,
              min_exclusive=True, max=100.0),
    ParamSpec('learn.max_linear', 0.1, 'linear speed limit while learning (m/s)', min=0.0,
              min_exclusive=True),
    ParamSpec('learn.max_angular', 0.2, 'angular speed limit while learning (rad/s)', min=0.0,
              min_exclusive=True),
    ParamSpec('learn.position_tolerance', 1e-3, 'a target is reached within this (m)',
              min=0.0, min_exclusive=True),
    ParamSpec('learn.rotation_tolerance', 1e-3, 'a target is reached within this (rad)',
              min=0.0, min_exclusive=True),
    ParamSpec('learn.settle_frames', 1, 'frames within tolerance before a sample is recorded',
              min=1, max=1000),
    ParamSpec('learn.bound_margin', 0.5, 'abort when a displacement exceeds (1 + margin) × '
              'the amplitudes (measured or predicted)', min=0.0, max=10.0),
    ParamSpec('learn.max_steps_per_target', 500, 'abort when a target is not reached within '
              'this many frames', min=1),
    ParamSpec('learn.odometry', 'commanded', 'Δpose source: commanded = the commanded twists '
              'integrated; pose = camera/pose (PoseStamped oTc, e.g. the simulator)',
              choices=('commanded', 'pose')),
    ParamSpec('learn.command_dt', 0.0, 'seconds each command is applied (lockstep sim: its '
              'dt); 0 = the interval between feature stamps', min=0.0),
    ParamSpec('learn.feature_timeout', 1.0, 'abort when no features arrive for this long (s)',
              min=0.0, min_exclusive=True),
    ParamSpec('learn.output', 'jplus_on_robot.npz', 'where J⊕ is saved (for jplus.file)'),
    ParamSpec('learn.autostart', True, 'start at the first valid features; false = on '
              '~/start'),
    ParamSpec('cmd_type', 'twist_stamped', 'message type of the velocity command',
              choices=('twist_stamped', 'twist')),
])

#: what a law takes → the feature families that give it
_FEATURE_FORMS = {'image_points': IMAGE_POINT_FAMILIES}
#: the laws that take only some feature families (every other law takes every family)
LAW_FAMILIES: dict[str, tuple[str, ...]] = {'partitioned': _FEATURE_FORMS[partitioned.TAKES]}
_LAW_LABELS = {'partitioned': partitioned.accepts_labels}


def law_feature_error(law: str, feature: str | None = None, labels=None) -> str | None:
    """
    Return why ``law`` cannot servo the feature family ``feature``, or features ``labels``.

    None when it can (or when nothing is known: ``feature`` and ``labels``
    None).  The scenario loader checks ``controller.law`` against
    ``spherical_features.feature``; the controller node checks a live change
    of ``law`` against the labels of the features it holds.
    """
    accepted = LAW_FAMILIES.get(law)
    if accepted is None:
        return None
    if feature is not None and feature not in accepted:
        return (f'law {law!r} does not take feature {feature!r}: it takes only '
                f'{", ".join(accepted)} (controller.law vs spherical_features.feature)')
    if labels is not None and not _LAW_LABELS[law](labels):
        shown = ', '.join(list(labels)[:6]) + (', …' if len(labels) > 6 else '')
        return (f'law {law!r} takes only the feature families {", ".join(accepted)}; the '
                f'features it receives are not one of them (labels {shown})')
    return None


VIDEO_CAMERA = ParamSchema([
    ParamSpec('source', '', 'the recording played as the camera: a video file, a folder of '
              'frames (sorted by name), a glob ("frames/*.png") or a numbered pattern '
              '(image.%04d.pgm)'),
    ParamSpec('rate_hz', 0.0, "frames per second; 0 = the video's own rate (a folder: 10)",
              min=0.0, max=1000.0, dynamic=True),
    ParamSpec('loop', False, 'start again from the first frame after the last; false = the '
              'node exits after the last frame', dynamic=True),
    ParamSpec('camera_info_file', '', 'camera_calibration YAML (or CameraInfo fields) '
              'published on camera/camera_info; empty = a pinhole with fu = fv = the image '
              'width and the principal point at the image centre'),
    ParamSpec('encoding', 'auto', 'auto: mono8 (mono16) for grey frames and grey videos, '
              'bgr8 for colour; or force mono8 / bgr8', choices=('auto', 'mono8', 'bgr8')),
    ParamSpec('wait_for_subscribers', 0, 'publish no frame until camera/image_raw and '
              'camera/camera_info each have at least this many matched subscriptions (0 = '
              'start at once)', min=0, max=100),
])

NODE_SCHEMAS: dict[str, ParamSchema] = {
    'sim_robot': SIM_ROBOT,
    'feature_extractor': FEATURE_EXTRACTOR,
    'spherical_features': SPHERICAL_FEATURES,
    'controller': CONTROLLER,
    'jplus_learner': JPLUS_LEARNER,
    'video_camera': VIDEO_CAMERA,
}


#: the shared parameters a node reads, where it does not read them all (it declares only these)
SHARED_READ: dict[str, tuple[str, ...]] = {
    'jplus_learner': ('frames.camera',),     # no target model: it learns from the features
}


def node_schema(node: str) -> ParamSchema:
    """Shared specs the node reads plus its own (what a node declares)."""
    own = NODE_SCHEMAS[node]
    keep = SHARED_READ.get(node)
    return ParamSchema([s for s in SHARED if keep is None or s.name in keep] + list(own))


def declared_anywhere() -> set[str]:
    """Every parameter name some vs_ros node declares (what a ``/**`` section may hold)."""
    declared = set(SHARED.specs)
    for s in NODE_SCHEMAS.values():
        declared |= set(s.specs)
    return declared


def unknown_parameters(names: Iterable[str], declared: Iterable[str] | ParamSchema,
                       prefix: str = '') -> list[str]:
    """
    Return the ``names`` not in ``declared``, each with the closest declared name.

    ``lamda`` → ``"controller.lamda (did you mean controller.lambda?)"`` with
    ``prefix='controller.'`` (:mod:`difflib`'s closest match, if any is close).
    """
    known = list(declared.specs if isinstance(declared, ParamSchema) else declared)
    known_set = set(known)
    out = []
    for name in names:
        if name in known_set:
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        out.append(f'{prefix}{name}' + (f' (did you mean {prefix}{close[0]}?)' if close else ''))
    return out


class _StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects a key given twice in one mapping."""


def _mapping_without_duplicates(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f'duplicate key {key!r} (first on line {seen[key] + 1})',
                key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                              _mapping_without_duplicates)


def read_yaml(path: str | Path):
    """
    Parse a YAML file strictly; errors are one line with the file and line.

    A malformed document or a duplicate key raises :class:`ParameterError`
    (``file:line: problem``); so does a file with no content at all.
    """
    with open(path, 'r', encoding='utf-8') as f:
        text = f.read()
    try:
        doc = yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.context_mark or exc.problem_mark
        where = f'{path}:{mark.line + 1}' if mark is not None else str(path)
        what = ' '.join(str(x) for x in (exc.context, exc.problem) if x)
        raise ParameterError(f'{where}: malformed YAML: {what}') from None
    except yaml.YAMLError as exc:
        raise ParameterError(f'{path}: malformed YAML: {exc}') from None
    if doc is None:
        raise ParameterError(f'{path}: empty parameter file')
    return doc


def section_node(section: str) -> str:
    """
    Node name of a parameter-file section: ``sim_robot``, ``/sim_robot``, ``/**/sim_robot``.

    ``/**`` (every node) is returned as ``**``; a namespaced section such as
    ``/run1/sim_robot`` (what ``vs-ros run --namespace`` writes) gives
    ``sim_robot``.
    """
    name = str(section).strip('/')
    return name if name == '**' else name.rsplit('/', 1)[-1]


def load_parameter_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a ROS parameter YAML into ``{section: {dotted.name: value}}`` (strictly)."""
    doc = read_yaml(path)
    if not isinstance(doc, Mapping):
        raise ParameterError(f'{path}: top level must be a mapping of node names')
    if not doc:
        raise ParameterError(f'{path}: empty parameter file')
    out: dict[str, dict[str, Any]] = {}
    for section, body in doc.items():
        if not isinstance(body, Mapping) or 'ros__parameters' not in body:
            raise ParameterError(f'{path}: section {section!r} has no ros__parameters')
        name = section_node(section)
        if name in out:
            raise ParameterError(f'{path}: section {section!r} given twice')
        out[name] = flatten(body['ros__parameters'] or {})
    return out


def scenario_parameters(sections: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """
    Return the validated parameters of every node: ``{node: {name: value}}``.

    ``/**`` entries apply to every node, a node's own section overrides them;
    an entry no node declares is an error (a typo in a scenario file must not
    pass silently).
    """
    shared = dict(sections.get('**', {}))
    # a `reproduce:` section describes an experiment for `vs-ros reproduce` (no node has
    # that name, so ROS ignores it); it is not node parameters and is not validated here
    unknown_sections = set(sections) - set(NODES) - set(TOOL_NODES) - {'**', REPRODUCE_SECTION}
    if unknown_sections:
        raise ParameterError(f'unknown node section(s): {", ".join(sorted(unknown_sections))}')
    typos = unknown_parameters(shared, declared_anywhere())
    for node in NODES:
        typos += unknown_parameters(sections.get(node, {}), node_schema(node), prefix=f'{node}.')
    if typos:
        raise ParameterError(f'unknown parameter(s): {", ".join(sorted(typos))}')
    out = {}
    for node in NODES:
        schema = node_schema(node)
        vals = {k: v for k, v in shared.items() if k in schema}
        vals.update(sections.get(node, {}))
        out[node] = schema.resolve(vals)
    why = law_feature_error(out['controller']['law'], out['spherical_features']['feature'])
    if why is not None:
        raise ParameterError(why)
    return out


def load_scenario(path: str | Path) -> dict[str, dict[str, Any]]:
    """Load and validate a scenario file: ``{node: {name: value}}``."""
    return scenario_parameters(load_parameter_file(path))
