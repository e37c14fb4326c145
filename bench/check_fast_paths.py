"""
Check that the control-step fast paths give the results of a reference checkout.

Run: ``python bench/check_fast_paths.py [--ref REV] [--samples N]``.

The reference is ``git archive REV vs_ros`` (default ``HEAD``) unpacked in a
temporary directory.  The same random samples go through both trees in two
processes: ``CameraModel.pixel_to_metric``/``metric_to_pixel``,
``PointsXY.from_image``/``interaction_matrix`` and ``ServoStage.step`` for every
law, with NaN/inf, wrong labels and shapes, rank-deficient and ill-conditioned
``L``, limits, stop-on-convergence and DOF subsets.  It prints the largest
differences; status, reason and rank must be identical, and so must the
exceptions raised.  (``cond`` is compared with ``cond_norm='2'`` only, the
reference's norm.)
"""

from __future__ import annotations

import argparse
from pathlib import Path
import pickle
import subprocess
import sys
import tempfile

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _samples(n: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        k = int(rng.choice([4, 8, 8, 8, 12]))
        s_star = rng.normal(0, 0.3, k)
        L_star = rng.normal(0, 1, (k, 6))
        s = s_star + rng.normal(0, 10.0 ** rng.uniform(-7, 0), k)
        L = L_star + rng.normal(0, 0.3, (k, 6))
        kind = i % 10
        if kind == 1:
            L[rng.integers(k), rng.integers(6)] = rng.choice([np.nan, np.inf, -np.inf])
        elif kind == 2:
            s[rng.integers(k)] = rng.choice([np.nan, np.inf])
        elif kind == 3:             # rank deficient / ill-conditioned current L
            L[:, 5] = L[:, 4] * (1.0 + 10.0 ** rng.uniform(-16, -2))
        elif kind == 4:
            L *= 10.0 ** rng.uniform(-200, 200)
        out.append((k, s, L, s_star, L_star, kind))
    return out


def _run(root: str, n: int) -> list:
    sys.path.insert(0, root)
    from vs_ros.core.cameras.base import Intrinsics
    from vs_ros.core.cameras.perspective import PerspectiveCamera
    from vs_ros.core.features.points import PointsXY
    from vs_ros.core.stages.control_features import FeatureSample
    from vs_ros.core.stages.servo import ServoStage

    def guard(f):
        try:
            return f()
        except Exception as exc:  # noqa: BLE001 - the exception is the result
            return ('raised', type(exc).__name__, str(exc))

    res = []
    rng = np.random.default_rng(2)
    cam = PerspectiveCamera(Intrinsics(500.0, 480.0, 320.5, 239.5))
    for shape in ((4, 2), (2,), (3, 2, 2), (5, 3), (4, 1), ()):
        uv = rng.uniform(0, 640, shape)
        res.append(guard(lambda: cam.pixel_to_metric(uv)))
        res.append(guard(lambda: cam.metric_to_pixel(uv)))
    for npts in (1, 4, 8, 9, 20):
        fam = PointsXY(npts)
        for bad in (None, np.nan, np.inf, 1e300, 0.0):
            m = rng.normal(0, 0.5, (npts, 2))
            Z = rng.uniform(0.5, 3.0, npts)
            if bad is not None:
                m[0, 0] = bad
            res.append(guard(lambda: fam.from_image(m)))
            for z in (Z, 2.0, np.array(1.5), Z[:1], np.r_[Z[:-1], -1.0], np.r_[Z[:-1], np.nan]):
                res.append(guard(lambda: fam.interaction_matrix(m.reshape(-1), z)))
    laws = ('current', 'desired', 'mean', 'blend')
    for k, s, L, s_star, L_star, kind in _samples(n):
        labels = tuple(f'c{i}' for i in range(k))
        for law in laws:
            for opts in ({}, {'max_linear': 0.1, 'max_angular': 0.2},
                         {'stop_on_convergence': True, 'convergence_tolerance': 1e-3},
                         {'sv_threshold': 1e-2}, {'dof': (0, 1, 2, 5)}):
                st = guard(lambda: ServoStage(law=law, lam=0.5, blend_k=0.3, **opts))
                if isinstance(st, tuple):
                    res.append(st)
                    continue
                st.set_desired(FeatureSample(labels, s_star, L_star))
                smp = FeatureSample(labels if kind != 5 else labels[::-1], s, L)
                if kind == 6:
                    smp = FeatureSample(labels, s[:-1], L[:-1])
                o = st.step(smp)
                res.append((o.twist, o.status.value, o.reason, o.rank, o.error_norm,
                            'cond2', o.cond if 'fro' not in repr(st._opts.get('cond_norm'))
                            else None))
                if 'cond_norm' in st._opts:    # new tree: the 2-norm twin must agree too
                    st.configure(cond_norm='2')
                    o2 = st.step(smp)
                    res[-1] = res[-1][:6] + (o2.cond,)
                    res.append(('fro', o.cond, o2.cond, o.rank))
    return res


def _tag(x):
    """Return the string tag of a result tuple (``'raised'``, ``'fro'``), else ``None``."""
    return x[0] if isinstance(x, tuple) and x and isinstance(x[0], str) else None


def _compare(a, b) -> tuple[float, int, list]:
    worst, n, bad = 0.0, 0, []
    fro = [x for x in b if _tag(x) == 'fro']
    b = [x for x in b if _tag(x) != 'fro']
    a = [x for x in a if _tag(x) != 'fro']   # a reference with κ_F has these records too
    assert len(a) == len(b), (len(a), len(b))
    for i, (x, y) in enumerate(zip(a, b)):
        n += 1
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if not (isinstance(x, np.ndarray) and isinstance(y, np.ndarray)
                    and x.shape == y.shape and np.array_equal(x, y, equal_nan=True)):
                bad.append((i, x, y))
            continue
        if _tag(x) == 'raised' or _tag(y) == 'raised':
            if x != y:
                bad.append((i, x, y))
            continue
        tx, ty = x[0], y[0]
        if x[1:4] != y[1:4]:
            bad.append((i, x[1:4], y[1:4]))
            continue
        scale = max(float(np.abs(tx).max()), 1e-300)
        d = float(np.abs(tx - ty).max()) / scale if np.isfinite(scale) else 0.0
        for p, q in ((x[4], y[4]), (x[6], y[6])):
            if p != q and not (np.isnan(p) and np.isnan(q)) and not (
                    np.isfinite(p) and abs(p - q) <= 1e-9 * abs(p)):
                d = max(d, abs(p - q) / abs(p) if np.isfinite(p) and p else np.inf)
        worst = max(worst, d)
    # κ_F against κ₂: κ₂ ≤ κ_F ≤ 3(κ₂ + 1/κ₂) for 6 columns
    viol = [f for f in fro if np.isfinite(f[2]) and f[3] == 6
            and not (f[2] * (1 - 1e-9) <= f[1] <= 3 * (f[2] + 1 / f[2]) * (1 + 1e-9))]
    return worst, n, bad + [('kappa_F bound', v) for v in viol]


def main(argv=None) -> int:
    """Run both trees on the same samples and print the differences."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--ref', default='HEAD', help='git revision of the reference tree')
    ap.add_argument('--samples', type=int, default=2000)
    ap.add_argument('--_worker', nargs=2, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a._worker:
        with open(a._worker[1], 'wb') as f:
            pickle.dump(_run(a._worker[0], a.samples), f)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        ref = Path(tmp) / 'ref'
        ref.mkdir()
        arc = subprocess.run(['git', '-C', str(ROOT), 'archive', a.ref, 'vs_ros'],
                             check=True, capture_output=True).stdout
        subprocess.run(['tar', '-x', '-C', str(ref)], input=arc, check=True)
        outs = []
        for root in (ref, ROOT):
            out = Path(tmp) / f'{root.name}.pkl'
            subprocess.run([sys.executable, __file__, '--samples', str(a.samples),
                            '--_worker', str(root), str(out)], check=True)
            with open(out, 'rb') as f:
                outs.append(pickle.load(f))
    worst, n, bad = _compare(*outs)
    print(f'{n} results compared with {a.ref}: {len(bad)} mismatches, '
          f'largest relative twist/err/cond2 difference {worst:.1e}')
    for b in bad[:10]:
        print('  mismatch:', b)
    return 1 if bad else 0


if __name__ == '__main__':
    raise SystemExit(main())
