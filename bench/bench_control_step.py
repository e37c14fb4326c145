"""
Benchmark of one 4-point IBVS control step: vs_ros, Corke's toolbox, plain numpy.

Run: ``python bench/bench_control_step.py [--rounds R] [--calls N]`` (about a minute).

The step, for every candidate, goes from the measured pixel points ``uv`` (4 × 2) and
their depths ``Z`` to the camera twist and the condition number of the inverted
matrix, for the current, desired and mean ``L̂`` (thesis 1.15, 1.26, 1.27):

* **vs_ros** (the staged path): ``s = PointsXY.from_image(camera.pixel_to_metric(uv))``,
  ``L = PointsXY.interaction_matrix(s, Z)``, ``ServoStage.step(FeatureSample(…))``
  (exactly what the ``spherical_features`` + ``controller`` nodes run per frame,
  with all their checks); its parts are timed too.
* **vs_ros fused**: :class:`~vs_ros.core.stages.point_servo.PointServo` ``.step(uv, Z)``,
  the same computation and checks in one pass (the core's in-process fast path;
  same twist, status and condition number as the staged path).
* **toolbox**: Peter Corke's Machine Vision Toolbox for Python, the body of its
  ``IBVS.step`` (``machinevisiontoolbox/VisualServo.py``):
  ``J = CentralCamera.visjac_p(uv, Z)``, ``e = (uv − p*).flatten('F')``,
  ``v = −λ np.linalg.pinv(J) @ e`` and ``np.linalg.cond(J)`` (it records
  ``jcond`` every step).  The toolbox only has the current-``J`` law; the desired
  and mean rows replace ``J`` by ``J*`` (computed once) or ``(J + J*)/2`` in that
  same body.  Its projection of the world points and pose update are not timed.
* **numpy**: plain vectorised numpy, ``L`` filled column by column,
  ``np.linalg.pinv(L̂) @ e`` — no condition number and no checks, so it is a
  *lower* bound on a naive implementation.

All three give the same twist (checked before timing).  Calls are timed one by one,
the candidates interleaved round by round so that other processes' load is spread
evenly over them; the ratios are of medians.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from machine import interleaved, machine_info, stats  # noqa: E402, I100

from vs_ros.core.features.points import PointsXY  # noqa: E402
from vs_ros.core.kinds import make_target  # noqa: E402
from vs_ros.core.scenarios.schema import load_scenario  # noqa: E402
from vs_ros.core.stages.control_features import FeatureSample  # noqa: E402
from vs_ros.core.stages.point_servo import PointServo  # noqa: E402
from vs_ros.core.stages.servo import ServoStage  # noqa: E402
from vs_ros.core.stages.simulation import camera_from_params, pose_param  # noqa: E402

CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'
LAWS = ('current', 'desired', 'mean')


def scene():
    """Camera, pixel points and depths at the initial and desired poses of the scenario."""
    p = load_scenario(CONFIG)
    sp = p['sim_robot']
    cam = camera_from_params(sp)
    Po = make_target(p['spherical_features']).points_o

    def view(pose):
        cTo = pose_param(pose)
        P = Po @ cTo[:3, :3].T + cTo[:3, 3]
        return cam.project(P), P[:, 2].copy()

    uv, Z = view(sp['initial_pose'])
    uv_star, Z_star = view(p['spherical_features']['desired_pose'])
    return cam, uv, Z, uv_star, Z_star, p['controller']['lambda']


def vs_ros_candidates(cam, uv, Z, uv_star, Z_star, lam):
    """vs_ros step per law, plus its parts."""
    fam = PointsXY(len(uv))
    labels = fam.labels()
    s_star = fam.from_image(cam.pixel_to_metric(uv_star))
    desired = FeatureSample(labels, s_star, fam.interaction_matrix(s_star, Z_star))
    out = {}
    stages = {}
    for law in LAWS:
        st = ServoStage(law=law, lam=lam)
        st.set_desired(desired)
        stages[law] = st

        def step(st=st):
            s = fam.from_image(cam.pixel_to_metric(uv))
            L = fam.interaction_matrix(s, Z)
            return st.step(FeatureSample(labels, s, L))
        out[f'vs_ros {law}'] = step
        ps = PointServo(cam, uv_star, Z_star, law=law, lam=lam)
        out[f'vs_ros fused {law}'] = (lambda ps=ps: ps.step(uv, Z))
    s = fam.from_image(cam.pixel_to_metric(uv))
    L = fam.interaction_matrix(s, Z)
    smp = FeatureSample(labels, s, L)
    parts = {
        'part: pixel_to_metric + from_image': lambda: fam.from_image(cam.pixel_to_metric(uv)),
        'part: PointsXY.interaction_matrix': lambda: fam.interaction_matrix(s, Z),
        'part: ServoStage.step current': lambda: stages['current'].step(smp),
        'part: ServoStage.step desired': lambda: stages['desired'].step(smp),
    }
    return out, parts


def toolbox_candidates(uv, Z, uv_star, Z_star, lam, cam):
    """Build the body of machinevisiontoolbox's ``IBVS.step`` with J current, desired or mean."""
    from machinevisiontoolbox import CentralCamera
    k = cam.intrinsics
    tb = CentralCamera(f=k.fu, pp=(k.u0, k.v0), imagesize=(k.width, k.height))
    assert np.allclose(tb.K[:2, :2], np.diag([k.fu, k.fv]))
    uvt = np.ascontiguousarray(uv.T)
    p_star = np.ascontiguousarray(uv_star.T)
    J_star = tb.visjac_p(p_star, Z_star)

    def body(J):
        e = (uvt - p_star).flatten(order='F')
        v = -lam * np.linalg.pinv(J) @ e
        return v, np.linalg.cond(J)

    return {
        'toolbox current': lambda: body(tb.visjac_p(uvt, Z)),
        'toolbox desired': lambda: (tb.visjac_p(uvt, Z), body(J_star))[1],
        'toolbox mean': lambda: body(0.5 * (tb.visjac_p(uvt, Z) + J_star)),
    }, tb


def numpy_candidates(cam, uv, Z, uv_star, Z_star, lam):
    """Plain numpy: vectorised L, ``np.linalg.pinv``, no checks, no condition number."""
    k = cam.intrinsics
    c = np.array([k.u0, k.v0])
    f = np.array([k.fu, k.fv])

    def features(uv, Z):
        m = (uv - c) / f
        x, y = m[:, 0], m[:, 1]
        iz = 1.0 / Z
        L = np.empty((len(x), 2, 6))
        L[:, 0, 0] = -iz
        L[:, 0, 1] = 0.0
        L[:, 0, 2] = x * iz
        L[:, 0, 3] = x * y
        L[:, 0, 4] = -(1.0 + x * x)
        L[:, 0, 5] = y
        L[:, 1, 0] = 0.0
        L[:, 1, 1] = -iz
        L[:, 1, 2] = y * iz
        L[:, 1, 3] = 1.0 + y * y
        L[:, 1, 4] = -x * y
        L[:, 1, 5] = -x
        return m.reshape(-1), L.reshape(-1, 6)

    s_star, L_star = features(uv_star, Z_star)

    def current():
        s, L = features(uv, Z)
        return -lam * (np.linalg.pinv(L) @ (s - s_star))

    def desired():
        s, L = features(uv, Z)
        return -lam * (np.linalg.pinv(L_star) @ (s - s_star))

    def mean():
        s, L = features(uv, Z)
        return -lam * (np.linalg.pinv(0.5 * (L + L_star)) @ (s - s_star))

    return {'numpy current': current, 'numpy desired': desired, 'numpy mean': mean}


def check_same_twist(vs, tb, npc) -> float:
    """Largest relative difference between the three implementations' twists."""
    worst = 0.0
    for law in LAWS:
        a = vs[f'vs_ros {law}']().twist
        b = tb[f'toolbox {law}']()[0]
        c = npc[f'numpy {law}']()
        f = vs[f'vs_ros fused {law}']().twist
        for other in (b, c, f):
            worst = max(worst, float(np.abs(a - other).max() / np.abs(a).max()))
    return worst


def main(argv=None) -> int:
    """Print the machine, the per-step timings and the ratios."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rounds', type=int, default=15, help='interleaved rounds')
    ap.add_argument('--calls', type=int, default=2000, help='timed calls per round')
    a = ap.parse_args(argv)
    cam, uv, Z, uv_star, Z_star, lam = scene()
    vs, parts = vs_ros_candidates(cam, uv, Z, uv_star, Z_star, lam)
    tb, tbcam = toolbox_candidates(uv, Z, uv_star, Z_star, lam, cam)
    npc = numpy_candidates(cam, uv, Z, uv_star, Z_star, lam)
    import machinevisiontoolbox
    print(machine_info([f'machinevisiontoolbox {machinevisiontoolbox.__version__}',
                        f'pid {os.getpid()}']))
    k = cam.intrinsics
    print(f'4-point IBVS step, {k.width}x{k.height}, f = {k.fu:g} px, '
          f'initial pose of {CONFIG.name}; {a.rounds} rounds x {a.calls} calls, per call')
    print(f'max relative twist difference vs_ros/toolbox/numpy/fused: '
          f'{check_same_twist(vs, tb, npc):.1e}')
    res = interleaved({**vs, **tb, **npc, **parts}, a.rounds, a.calls)
    for name, t in res.items():
        print(f'{name:38s} {stats(t, "us", 1e6)}')
    med = {n: float(np.median(t)) for n, t in res.items()}
    print('--- ratios of medians (how many times faster vs_ros is) ---')
    for law in LAWS:
        for which in ('vs_ros', 'vs_ros fused'):
            v = med[f'{which} {law}']
            print(f'{law:8s} {which:13s} toolbox/vs_ros {med[f"toolbox {law}"] / v:6.1f}x   '
                  f'numpy-pinv/vs_ros {med[f"numpy {law}"] / v:6.1f}x   '
                  f'median {v * 1e6:6.2f} us (target <= 20 us, >= 8x toolbox)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
