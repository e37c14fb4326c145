"""
The nodes' per-frame step for every point family, against the fused step, and how it grows.

Run: ``python bench/bench_node_step.py [--quick]`` (about a minute; ``--quick`` ~20 s).

For each point family of :data:`vs_ros.core.kinds.points.families.POINT_FAMILIES`, on the
45° scenario's target (4 points; ``--growth`` adds 16, 64, 256 and 1000 points on a
grid, for ``point_xy``, ``point_spherical`` and ``point_cloud``), at a pose near the
start of the servo, µs per call:

* **node step**: what the two nodes run per frame, messages included —
  ``spherical_features`` (measurements ``JointState`` → :class:`Measurement` →
  ``ControlFeatureStage.compute`` → features ``JointState``) plus ``controller``
  (features ``JointState`` → ``sample_from_msg`` → ``ServoStage.step``);
* **staged core**: the same without the messages (``compute`` + ``step``);
* **fused**: for ``point_xy`` the in-process
  :class:`~vs_ros.core.stages.point_servo.PointServo` ``.step(uv, Z)``; for the other
  families the staged core is the only path.

The floor printed first (one small numpy call, a 6×6 product) is measured in the same
run; ``[x floor]`` = median / one numpy call.  Growth: µs per extra point from a
least-squares line through the (points, median) pairs.  All candidates give the same
twist (checked before timing).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

# as in the node processes (vs_ros/nodes/__init__.py): one BLAS (and OpenCV) thread, set
# before numpy loads
import vs_ros.nodes  # noqa: E402, F401, I100

import numpy as np  # noqa: E402, I100

from machine import floor_line, interleaved, machine_info, numpy_floor  # noqa: E402, I100

CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
GROWTH_FAMILIES = ('point_xy', 'point_spherical', 'point_cloud')
GROWTH_POINTS = (4, 16, 64, 256, 1000)
#: the point-pair families take two points
PAIR_FAMILIES = ('point_pair_segment', 'point_pair_normalised',
                 'point_pair_distance_orientation')


def _grid(n: int, side: float = 0.2) -> np.ndarray:
    """``n`` coplanar target points (object frame, z = 0): a jittered grid of ``side`` m."""
    if n == 4:
        return None
    k = int(np.ceil(np.sqrt(n)))
    g = np.linspace(-side / 2, side / 2, k)
    P = np.array([(x, y, 0.0) for y in g for x in g])[:n]
    rng = np.random.default_rng(n)
    P[:, :2] += rng.uniform(-0.2, 0.2, (n, 2)) * side / k      # no symmetry
    return P


def build(family: str, n_points: int = 4):
    """Return ``{candidate: fn}`` and a twist check for one family and number of points."""
    from vs_ros.core.stages.control_features import ControlFeatureStage
    from vs_ros.core.vision.measurement import Measurement
    from vs_ros.core.stages.servo import ServoStage
    from vs_ros.core.stages.simulation import camera_from_params, pose_param
    from vs_ros.core.kinds import make_target
    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.nodes.controller import sample_from_msg
    from vs_ros.ros.conversions import features_to_msg, msg_to_features

    p = load_scenario(CONFIG)
    sp, fp, cp = p['sim_robot'], dict(p['spherical_features']), p['controller']
    P = _grid(n_points)
    if family in PAIR_FAMILIES:            # two points (the scenario's first two corners)
        P = np.array([[-0.1, 0.05, 0.0], [0.12, -0.04, 0.0]])
        n_points = 2
    if P is not None:
        fp['target.type'] = 'points'
        fp['target.points'] = P.reshape(-1).tolist()
    target = make_target(fp)
    cam = camera_from_params(sp)
    cTo_star = pose_param(fp['desired_pose'])
    # a pose a few steps into the servo: 10° about the optical axis, 3 cm off, 10 % farther
    from vs_ros.core.geometry.se3 import inv, pose_from_tu
    cTo = pose_from_tu(cTo_star[:3, 3] * 1.1 + [0.03, -0.02, 0], [0.05, -0.03, 0.17]) \
        if P is not None else pose_param(sp['initial_pose'])
    opts = {}
    if family.startswith('point_'):
        opts = {'cloud_pairs': ((0, 1), (0, 2)), 'cloud_frame': (0, 1)}
    stage = ControlFeatureStage(family, target, 'ground_truth', 0.8, 0.0, **opts)
    desired = stage.desired(cTo_star)
    servo = ServoStage(law=cp['law'], lam=cp['lambda'])
    servo.set_desired(desired)
    uv = cam.project(target.camera_points(cTo))
    if not np.isfinite(uv).all():
        raise ValueError('a point leaves the image')
    labels = tuple(f'p{i}.{c}' for i in range(n_points) for c in 'uv')
    meas_msg = features_to_msg(labels, uv.reshape(-1), velocity=np.ones(2 * n_points))
    oTc = inv(cTo)

    from sensor_msgs.msg import JointState
    out_msg = JointState()          # the node fills one output message frame after frame

    def features_node():
        lab, values, quality, _ = msg_to_features(meas_msg)
        meas = Measurement(lab, values, quality)
        sample = stage.compute(meas, cam, oTc)
        return features_to_msg(sample.labels, sample.s, effort=sample.L, out=out_msg)
    feat_msg = features_node()

    def controller_node():
        return servo.step(sample_from_msg(feat_msg))

    meas = Measurement(labels, uv.reshape(-1), np.ones(2 * n_points))

    def staged():
        return servo.step(stage.compute(meas, cam, oTc))

    out = {'node step': lambda: (features_node(), controller_node())[1],
           'staged core': staged,
           'node: features half': features_node, 'node: controller half': controller_node}
    twists = {'node step': out['node step']().twist, 'staged core': staged().twist}
    if family == 'point_xy':
        from vs_ros.core.stages.point_servo import PointServo
        ps = PointServo(cam, cam.project(target.camera_points(cTo_star)),
                        target.camera_points(cTo_star)[:, 2],
                        stage=ServoStage(law=cp['law'], lam=cp['lambda']))
        Z = target.camera_points(cTo)[:, 2].copy()
        out['fused'] = lambda: ps.step(uv, Z)
        twists['fused'] = out['fused']().twist
    ref = twists['staged core']
    worst = max(float(np.abs(t - ref).max() / max(np.abs(ref).max(), 1e-300))
                for t in twists.values())
    return out, worst


def main(argv=None) -> int:
    """Print the machine, the floor, every family's node step and the growth table."""
    from vs_ros.core.kinds.points.families import POINT_FAMILIES
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--rounds', type=int, default=5)
    ap.add_argument('--calls', type=int, default=300)
    ap.add_argument('--quick', action='store_true', help='2 rounds of 150 calls')
    ap.add_argument('--no-growth', action='store_true', help='skip the 16…1000-point table')
    ap.add_argument('--only', default='', help='families whose name contains this')
    a = ap.parse_args(argv)
    if a.quick:
        a.rounds, a.calls = 2, 150
    print(machine_info())
    fl = numpy_floor()
    print(floor_line(fl))
    f0 = fl['numpy call']
    print(f'us per call, median of {a.rounds} interleaved rounds x {a.calls} calls; '
          '[x floor] = median / one numpy call')
    for fam in POINT_FAMILIES:
        if a.only not in fam:
            continue
        try:
            cands, worst = build(fam)
        except Exception as exc:  # noqa: BLE001 - report, never hide
            print(f'{fam:32s} skipped: {type(exc).__name__}: {exc}')
            continue
        res = interleaved(cands, a.rounds, a.calls)
        med = {k: float(np.median(v)) * 1e6 for k, v in res.items()}
        line = '  '.join(f'{k} {v:7.1f} [{v / f0:4.0f}x]' for k, v in med.items())
        print(f'{fam:32s} {line}  (twists agree to {worst:.0e})')
    if a.no_growth:
        return 0
    print('--- growth: staged core (features + step) and node step, us, against the number of '
          'points ---')
    for fam in GROWTH_FAMILIES:
        if a.only not in fam:
            continue
        rows = []
        for n in GROWTH_POINTS:
            try:
                cands, worst = build(fam, n)
            except Exception as exc:  # noqa: BLE001
                print(f'{fam:18s} n={n:5d} skipped: {type(exc).__name__}: {exc}')
                continue
            keep = {k: cands[k] for k in ('staged core', 'node step', 'fused') if k in cands}
            calls = max(20, a.calls // max(1, n // 16))
            res = interleaved(keep, a.rounds, calls)
            med = {k: float(np.median(v)) * 1e6 for k, v in res.items()}
            rows.append((n, med))
            print(f'{fam:18s} n={n:5d} ' + '  '.join(f'{k} {v:9.1f}' for k, v in med.items())
                  + f'  [{med["staged core"] / f0:6.0f}x floor]  (twists agree to {worst:.0e})')
        if len(rows) >= 2:
            ns = np.array([r[0] for r in rows], dtype=float)
            for key in rows[0][1]:
                ys = np.array([r[1][key] for r in rows])
                slope, icpt = np.polyfit(ns, ys, 1)
                print(f'{fam:18s} {key:12s}: {slope:7.2f} us per extra point '
                      f'({slope / f0:5.1f} floors), {icpt:7.1f} us at 0 points')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
