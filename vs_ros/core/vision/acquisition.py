"""
A target's N dots found among other blobs, with no start given: candidate sets scored by its model.

The target model is the layout of its points in some image of it
(``reference_uv``, e.g. the desired image): a planar target is seen up to a
homography, which an affine map approximates over a small target.  The search
(a hypothesise-and-verify scheme in the spirit of RANSAC, Fischler & Bolles
1981, made exhaustive because the candidates are few):

1. a *basis*: the three reference points spanning the largest triangle;
   every other reference point ``n`` has fixed barycentric coordinates
   ``c_n`` in it;
2. every ordered triple of candidate blobs of compatible sizes whose
   triangle keeps the basis' orientation (no mirror image) predicts every
   reference point at ``Σ_b c_nb x_b`` (the affine map the triple fixes);
   each prediction takes the nearest blob within ``gate`` × the RMS radius
   of the triple (room for perspective, whose departure from an affine map
   grows with the target's size);
3. every hypothesis that gives all N points distinct blobs is scored
   (lower is better): the RMS residual of the least-squares affine fit over
   the N points, relative to the set's size (for N ≥ 5: of the homography,
   plus half the affine one, since a few points constrain a homography
   weakly), plus the spread of the blobs' log areas and log contrasts, the
   spread of the log ratio of each dot's dark to bright level (the dots of
   one target lie on the same backing, and a shadow or a light gradient
   scales both levels, not their ratio), and their departure from an
   ellipse (``1 − ellipticity``); given the image, also how far the grey
   levels between neighbouring dots are from the dots' own background (the
   dots of a target sit on one backing; blobs of a textured background do
   not).

The sets (not the orders) are ranked.  When the runner-up set scores within
``tie`` of the best, the frame is **ambiguous** and nothing is acquired
(``status='ambiguous_set'``): several blob sets fit equally well, and
guessing could lock onto the wrong one.  Within the chosen set, the
identities are the order of lowest residual; a symmetric layout (a square)
fits several orders equally: the one closest to the reference's rotation is
taken (or, with ``prior_uv``, the one closest to those positions) and
``identity_ambiguous`` is set.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools

import numpy as np

from .dots import _oriented, DotDetections
from .local_dots import _as_uint8
from .threshold import check_gray
from .tracking import angular_order

__all__ = ['Acquisition', 'acquire', 'basis_triangle']

#: candidates considered, at least (the best by contrast × ellipticity when there are
#: more); 3 N for an N-point target if that is more
MAX_CANDIDATES = 24

#: sets whose backing is checked in the image (the best by the other terms)
BACKING_SETS = 48

#: weight of the backing term, and its largest accepted value (measured: 0.01-0.11 on
#: the real clips' targets, 0.03-0.2 on background blob sets, docs/DOTS.md)
BACKING_WEIGHT = 2.0
MAX_BACKING = 0.2


@dataclass(frozen=True)
class Acquisition:
    """
    Outcome of :func:`acquire`.

    ``assign`` (N,) blob index per target point, or None; ``status``
    ``'ok'``, ``'ambiguous_set'`` (two different sets fit equally well),
    ``'too_few'`` (fewer usable blobs than points) or ``'no_fit'``;
    ``score`` of the chosen set and ``runner_up`` of the next distinct set
    (inf if none); ``identity_ambiguous``: the chosen set fits several
    orders equally (a symmetric layout).
    """

    assign: np.ndarray | None
    status: str
    score: float = np.inf
    runner_up: float = np.inf
    identity_ambiguous: bool = False
    n_sets: int = 0


def basis_triangle(ref: np.ndarray) -> tuple[int, int, int]:
    """Return the 3 reference points spanning the largest triangle (counter-clockwise)."""
    n = ref.shape[0]
    best, tri = -1.0, (0, 1, 2)
    for i, j, k in itertools.combinations(range(n), 3):
        a = _cross(ref[j] - ref[i], ref[k] - ref[i])
        if abs(a) > best:
            best, tri = abs(a), ((i, j, k) if a > 0 else (i, k, j))
    if best <= 1e-9 * max(np.ptp(ref, axis=0).max(), 1.0) ** 2:
        raise ValueError('the reference points are collinear: no layout to search for')
    return tri


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _barycentric(ref: np.ndarray, tri) -> np.ndarray:
    """(N, 3) barycentric coordinates of every reference point in the basis triangle."""
    M = np.vstack([ref[list(tri)].T, np.ones(3)])          # 3×3: columns = basis points
    rhs = np.vstack([ref.T, np.ones(ref.shape[0])])
    return np.linalg.solve(M, rhs).T


def _fit_residual(ref: np.ndarray, obs: np.ndarray) -> float:
    """RMS residual of the least-squares affine (N = 4) or homography (N ≥ 5) ref → obs (px)."""
    n = ref.shape[0]
    X = np.hstack([ref, np.ones((n, 1))])
    if n <= 4:
        A, *_ = np.linalg.lstsq(X, obs, rcond=None)
        r = X @ A - obs
        return float(np.sqrt(np.mean(np.sum(r * r, axis=1))))
    # DLT homography (normalised), then the reprojection residual
    rows = []
    for (x, y), (u, v) in zip(ref, obs):
        rows.append([x, y, 1, 0, 0, 0, -u * x, -u * y, -u])
        rows.append([0, 0, 0, x, y, 1, -v * x, -v * y, -v])
    _, _, vt = np.linalg.svd(np.asarray(rows, float))
    Hm = vt[-1].reshape(3, 3)
    p = X @ Hm.T
    if np.any(np.abs(p[:, 2]) < 1e-12):
        return np.inf
    r = p[:, :2] / p[:, 2:3] - obs
    return float(np.sqrt(np.mean(np.sum(r * r, axis=1))))


def _normalised(ref: np.ndarray) -> np.ndarray:
    c = ref - ref.mean(axis=0)
    s = np.sqrt(np.mean(np.sum(c * c, axis=1)))
    return c / s


def _rotation_angle(ref: np.ndarray, obs: np.ndarray) -> float:
    """Angle of the least-squares similarity ref → obs (rad)."""
    a = ref - ref.mean(axis=0)
    b = obs - obs.mean(axis=0)
    za, zb = a[:, 0] + 1j * a[:, 1], b[:, 0] + 1j * b[:, 1]
    return float(np.angle(np.vdot(za, zb)))


def _backing_terms(g8: np.ndarray, cycle_xy: np.ndarray, bg: np.ndarray,
                   con: np.ndarray) -> np.ndarray:
    """
    Return how far the grey levels between neighbouring dots are from the dots' backing.

    ``cycle_xy`` (S, N, 2): each set's dots in the layout's cyclic order;
    ``bg``, ``con`` (S, N).  Samples the middle half of every segment joining
    consecutive dots; per set ``(|median − median(bg)| + MAD) / mean(contrast)``
    of its samples (0 on a uniform backing, large on a textured background).
    """
    H, W = g8.shape
    a = cycle_xy
    b = np.roll(cycle_xy, -1, axis=1)
    t = np.linspace(0.25, 0.75, 9)
    pts = a[:, :, None, :] + t[None, None, :, None] * (b - a)[:, :, None, :]
    u = np.clip(np.rint(pts[..., 0]).astype(int), 0, W - 1)
    v = np.clip(np.rint(pts[..., 1]).astype(int), 0, H - 1)
    smp = g8[v, u].astype(float).reshape(a.shape[0], -1)
    med = np.median(smp, axis=1)
    mad = np.median(np.abs(smp - med[:, None]), axis=1)
    return (np.abs(med - np.median(bg, axis=1)) + mad) / np.maximum(con.mean(axis=1), 1e-9)


def acquire(det: DotDetections, reference_uv: np.ndarray, gate: float = 0.5,
            tie: float = 0.02, max_area_ratio: float = 4.0,
            prior_uv: np.ndarray | None = None, rel_tie: float = 0.05,
            polarity: str = 'bright', image: np.ndarray | None = None) -> Acquisition:
    """
    Pick the blobs of ``det`` that form the target ``reference_uv`` (N, 2) (module doc).

    ``gate`` bounds a point's distance to its affine prediction (fraction of
    the basis triple's RMS radius); ``tie`` is the score margin under which two sets
    are a tie; ``max_area_ratio`` the largest area ratio inside a set;
    ``prior_uv`` (N, 2), optional, last known positions that decide among
    the equally fitting orders of a symmetric layout; ``rel_tie`` the
    relative residual difference under which two orders are equal.
    """
    ref = np.asarray(reference_uv, dtype=float).reshape(-1, 2)
    n = ref.shape[0]
    if n < 3:
        raise ValueError('acquisition needs a target of at least 3 points')
    usable = np.flatnonzero(det.valid) if len(det) else np.zeros(0, dtype=np.int64)
    if usable.size < n:
        return Acquisition(None, 'too_few')
    ell = det.ellipticity[usable] if det.ellipticity is not None else np.ones(usable.size)
    cap = max(MAX_CANDIDATES, 3 * n)
    if usable.size > cap:
        q = np.log1p(np.maximum(det.contrast[usable], 0)) * ell
        keep = np.sort(np.argsort(-q, kind='stable')[:cap])
        usable, ell = usable[keep], ell[keep]
    xy = det.centroids[usable]
    area = det.areas[usable].astype(float)
    la = np.log(np.maximum(area, 1.0))
    lc = np.log(np.maximum(det.contrast[usable], 1e-9))
    bg, con = det.background[usable], det.contrast[usable]
    # the ratio of the darker to the brighter level (dot and its backing), in the
    # original grey levels: a shadow or a light gradient scales both, not the ratio
    if polarity == 'dark':
        lo, hi = 255.0 - (bg + con), 255.0 - bg
    else:
        lo, hi = bg, bg + con
    lr = np.log(np.maximum(lo, 1.0) / np.maximum(hi, 1.0))
    K = usable.size
    tri = basis_triangle(ref)
    bary = _barycentric(ref, tri)                           # (N, 3)
    # spacing of the reference points, in basis-relative units (for the gate)
    triples = np.array(list(itertools.permutations(range(K), 3)), dtype=np.int64)
    a, b, c = xy[triples[:, 0]], xy[triples[:, 1]], xy[triples[:, 2]]
    orient = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    lat = la[triples]
    ok = (orient > 0) & (lat.max(axis=1) - lat.min(axis=1) <= np.log(max_area_ratio))
    triples = triples[ok]
    if triples.size == 0:
        return Acquisition(None, 'no_fit')
    X = np.hstack([ref, np.ones((n, 1))])
    Q = np.eye(n) - X @ np.linalg.pinv(X)                # residual projector of the affine LS
    # verify point by point (the farthest from the basis first), pruning as we go
    rest = [k for k in np.argsort(-np.abs(bary).sum(axis=1)) if k not in tri]
    nearest = np.full((triples.shape[0], n), -1, dtype=np.int64)
    nearest[:, list(tri)] = triples
    for k in rest:
        P = bary[k] @ xy[triples]                           # (T, 2) predicted point k
        # the gate: a fraction of the basis triangle's size (a perspective defect scales so)
        Pb = xy[triples]
        sp = np.sqrt(np.mean(np.sum((Pb - Pb.mean(axis=1, keepdims=True)) ** 2, axis=2), axis=1))
        d = np.linalg.norm(P[:, None, :] - xy[None, :, :], axis=2)     # (T, K)
        j = d.argmin(axis=1)
        keep = d[np.arange(j.size), j] <= gate * sp
        keep &= ~(nearest[:, :] == j[:, None]).any(axis=1)
        triples, nearest = triples[keep], nearest[keep]
        nearest[:, k] = j[keep]
        if triples.shape[0] == 0:
            return Acquisition(None, 'no_fit')
    hyps = np.unique(nearest, axis=0)
    obs = xy[hyps]                                           # (H, N, 2)
    cen = obs - obs.mean(axis=1, keepdims=True)
    size = np.sqrt(np.mean(np.sum(cen * cen, axis=2), axis=1))
    r = np.einsum('mn,hnd->hmd', Q, obs)
    geo = np.sqrt(np.mean(np.sum(r * r, axis=2), axis=1)) / np.maximum(size, 1e-9)
    if n >= 5:           # the homography residual for the best few (perspective is not affine)
        top = np.argsort(geo)[:64]
        hyps, geo, size = hyps[top], geo[top], size[top]
        # plus half the affine residual: 5 or 6 points constrain a homography weakly, and
        # a small target seen from a reasonable distance is nearly affine
        geo = (np.array([_fit_residual(ref, xy[h]) for h in hyps]) / np.maximum(size, 1e-9)
               + 0.5 * geo)
    g8 = None
    if image is not None:
        g8, _ = _as_uint8(_oriented(check_gray(image), polarity))
    ref_cycle = angular_order(ref)
    # one entry per set (sorted members): its best order and that order's residual
    keys = np.sort(hyps, axis=1)
    order = np.lexsort((geo,) + tuple(keys.T[::-1]))
    keys, hyps, geo = keys[order], hyps[order], geo[order]
    first = np.ones(len(keys), dtype=bool)
    first[1:] = (keys[1:] != keys[:-1]).any(axis=1)
    set_id = np.cumsum(first) - 1
    members, best_h, best_g = keys[first], hyps[first], geo[first]
    s_all = (best_g + 0.5 * la[members].std(axis=1) + 0.25 * lc[members].std(axis=1)
             + 0.5 * lr[members].std(axis=1) + (1.0 - ell[members]).mean(axis=1))
    if g8 is not None:
        # the backing term for the best few sets only (it reads the image)
        top = np.argsort(s_all, kind='stable')[:BACKING_SETS]
        back = _backing_terms(g8, xy[best_h[top]][:, ref_cycle], bg[best_h[top]],
                              con[best_h[top]])
        s_top = np.where(back <= MAX_BACKING, s_all[top] + BACKING_WEIGHT * back, np.inf)
        s_all = np.full(s_all.shape, np.inf)
        s_all[top] = s_top
    ranked = np.argsort(s_all, kind='stable')
    ranked = ranked[np.isfinite(s_all[ranked])]
    if ranked.size == 0:
        return Acquisition(None, 'no_fit')
    scored = []
    for i in ranked[:2]:
        orders = [(float(g), h) for g, h in zip(geo[set_id == i], hyps[set_id == i])]
        scored.append((float(s_all[i]), float(best_g[i]), tuple(members[i]), orders))
    n_sets = int(ranked.size)
    best = scored[0]
    runner = scored[1][0] if len(scored) > 1 else np.inf
    if runner - best[0] < tie:
        return Acquisition(None, 'ambiguous_set', best[0], runner, n_sets=n_sets)
    geo, orders = best[1], best[3]
    equal = [h for g, h in orders if g <= geo + rel_tie * max(geo, 1e-3) + 1e-3]
    if len(equal) > 1:
        if prior_uv is not None and np.isfinite(prior_uv).any():
            pr = np.asarray(prior_uv, float)
            f = np.isfinite(pr).all(axis=1)
            cost = [float(np.mean(np.linalg.norm(xy[h][f] - pr[f], axis=1))) for h in equal]
        else:
            nr = _normalised(ref)
            cost = [abs(_rotation_angle(nr, _normalised(xy[h]))) for h in equal]
        h = equal[int(np.argmin(cost))]
    else:
        h = min(orders, key=lambda o: o[0])[1]
    return Acquisition(usable[h], 'ok', best[0], runner, len(equal) > 1, n_sets)
