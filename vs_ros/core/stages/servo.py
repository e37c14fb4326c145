"""
Stage 3: control features → camera twist (what the ``controller`` node wraps).

``v_c = −λ L̂⁺ (s − s*)`` (thesis 1.15–1.16) with ``L̂`` current, desired,
mean or blend (1.26–1.28), norm-preserving saturation, and a status.  Any
problem with the input (lost features, wrong size, NaN, labels that differ
from the desired ones) yields a **zero twist** and a status saying why; the
stage never raises on bad data and never keeps state from a bad sample.

Cost (``bench/bench_control_step.py``, docs/PERFORMANCE.md): one matrix
product ``G = [e L̂]ᵀ[e L̂]`` into preallocated work arrays gives ``‖e‖²``,
``L̂ᵀe`` and ``L̂ᵀL̂``, and the finiteness checks; the desired law's
pseudo-inverse is computed once per ``s*``/threshold; the current, mean and
blend laws solve the normal equations with one LAPACK ``dposv`` call
(:class:`~..control.laws.NormalEquations`) when ``L̂`` is provably far from the
SVD truncation threshold, and otherwise make one SVD call
(:func:`~..control.laws.pinv_solve`).  Results are those of the SVD (same
status, reason and rank; twist to ~1e-13 relative).  The work arrays make a
stage **not re-entrant**: one step at a time per stage (as in the nodes).

``ServoOutput.cond`` is the **Frobenius-norm condition number**
``κ_F = ‖L̂‖_F ‖L̂⁺‖_F`` of the inverted matrix by default (option
``cond_norm='fro'``; exact, from the solve; ``κ₂ ≤ κ_F ≤ 3(κ₂ + 1/κ₂)`` for 6
columns), or the 2-norm ``κ₂ = σ_max/σ_min`` with ``cond_norm='2'`` (then
every step makes the SVD call).  Both are ``inf`` when ``L̂`` is rank
deficient.  The ``jplus`` law reports the condition of ``J⊕`` as before.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .control_features import FeatureSample
from ..control.laws import (cond_from_singular_values, damped_pinv, InteractionChoice,
                            NormalEquations, pinv_solve, row_space_solve)
from ..control.partitioned import accepts_labels, PartitionedLaw, VARIANTS
from ..control.saturation import saturate_twist
from ..control.status import ServoStatus
from ..scenarios.typed import LawConfig

ZERO = np.zeros(6)
#: the law that applies a learned inverse Jacobian J⊕ as a twist, v = −λ J⊕ e (paper eq. 3)
JPLUS = 'jplus'
#: J⊕ chosen from a multi-scale bank by ‖e‖ (our design; docs/REPRODUCTION.md)
JPLUS_BANK = 'jplus_bank'
#: the partitioned law on point (x, y) features, θ unwrapped with memory (Corke & Hutchinson
#: 2001; :mod:`..control.partitioned`, docs/LARGE_ROTATION.md)
PARTITIONED = 'partitioned'
_OWN_LAWS = (JPLUS, JPLUS_BANK, PARTITIONED)
_isfinite = math.isfinite
_PI, _TAU = math.pi, 2.0 * math.pi
#: laws whose L̂ is built in the step's work array (normal-equations fast path)
_GRAM_LAWS = frozenset({InteractionChoice.CURRENT, InteractionChoice.MEAN,
                        InteractionChoice.BLEND})


def _all_finite(a: np.ndarray, zeros: np.ndarray) -> bool:
    """
    ``np.isfinite(a).all()`` for a float array in one BLAS dot (``zeros``: ``a.size`` zeros).

    ``0·x`` is ``±0`` for every finite ``x`` and NaN for NaN and ±inf, so
    ``a·0`` is NaN exactly when ``a`` has a non-finite entry (no overflow is
    possible: every product is zero).
    """
    return not math.isnan(float(a.reshape(-1) @ zeros))


class ServoOutput(NamedTuple):
    """One control step: the twist to send and why (immutable; a named tuple is cheap to make)."""

    twist: np.ndarray
    status: ServoStatus
    error_norm: float
    cond: float
    rank: int
    reason: str = ''


_tuple_new = tuple.__new__
_CONVERGED, _RUNNING = ServoStatus.CONVERGED, ServoStatus.RUNNING
_CONVERGED_S, _RUNNING_S = _CONVERGED.value, _RUNNING.value     # the reasons (plain str)


def _fast_output(twist, status, error_norm, cond, rank, reason) -> ServoOutput:
    """``ServoOutput(...)`` without the generated ``__new__``'s Python frame."""
    return _tuple_new(ServoOutput, (twist, status, error_norm, cond, rank, reason))


def servo_options(law: LawConfig) -> dict:
    """Return the :class:`ServoStage` options of the typed law part (node and engine)."""
    return {'law': law.law, 'lam': law.gain, 'blend_k': law.blend_k,
            'sv_threshold': law.sv_threshold, 'max_linear': law.max_linear,
            'max_angular': law.max_angular, 'convergence_tolerance': law.convergence_tolerance,
            'stop_on_convergence': law.stop_on_convergence, 'dof': law.dof,
            'partitioned_variant': law.partitioned_variant, 'partial': law.partial_features}


class ServoStage:
    """A visual-servoing task on stacked features (ViSP ``vpServo`` in spirit)."""

    def __init__(self, law: str = 'current', lam: float = 0.2, blend_k: float = 0.5,
                 sv_threshold: float = 1e-6, max_linear: float = 0.0, max_angular: float = 0.0,
                 convergence_tolerance: float = 1e-5, stop_on_convergence: bool = False,
                 dof=(0, 1, 2, 3, 4, 5), partitioned_variant: str = 'rotated',
                 partial: bool = False):
        """Configure the law (see :meth:`configure`); no desired features yet."""
        self.desired: FeatureSample | None = None
        self._k = 0                     # number of features of the desired sample
        self._desired_inv = None        # (sv_threshold, L*⁺, rank, cond) of self.desired
        self._learned = None            # (J⊕ (6 × k), labels, rank, cond) for law 'jplus'
        self._bank = None               # (error scales, [(J⊕, rank, cond)], labels)
        self._partitioned: PartitionedLaw | None = None     # law 'partitioned' (has memory)
        self.configure(law=law, lam=lam, blend_k=blend_k, sv_threshold=sv_threshold,
                       max_linear=max_linear, max_angular=max_angular,
                       convergence_tolerance=convergence_tolerance,
                       stop_on_convergence=stop_on_convergence, dof=dof,
                       partitioned_variant=partitioned_variant, partial=partial)

    def configure(self, **kw) -> None:
        """Validate and apply options (all or nothing)."""
        cur = dict(getattr(self, '_opts', {}))
        cur.update(kw)
        law = cur['law'] if cur['law'] in _OWN_LAWS else InteractionChoice(cur['law'])
        for name in ('lam', 'convergence_tolerance', 'sv_threshold'):
            if not (np.isfinite(cur[name]) and cur[name] > 0):
                raise ValueError(f'{name} must be > 0, got {cur[name]}')
        if not 0.0 < cur['blend_k'] <= 1.0 and law is InteractionChoice.BLEND:
            raise ValueError(f'blend_k must be in (0, 1], got {cur["blend_k"]}')
        for name in ('max_linear', 'max_angular'):
            if not (np.isfinite(cur[name]) and cur[name] >= 0):
                raise ValueError(f'{name} must be >= 0, got {cur[name]}')
        cur['law'] = law
        cur['partial'] = bool(cur.get('partial', False))
        cur.setdefault('partitioned_variant', 'rotated')
        if cur['partitioned_variant'] not in VARIANTS:
            raise ValueError(f'partitioned_variant must be one of {VARIANTS}, got '
                             f'{cur["partitioned_variant"]!r}')
        cur.setdefault('cond_norm', 'fro')
        if cur['cond_norm'] not in ('fro', '2'):
            raise ValueError(f"cond_norm must be 'fro' or '2', got {cur['cond_norm']!r}")
        self._opts = cur
        self._limited = bool(cur['max_linear'] or cur['max_angular'])
        dof = sorted({int(i) for i in cur.get('dof', range(6))})
        if not dof or dof[0] < 0 or dof[-1] > 5:
            raise ValueError(f'dof must be a non-empty subset of 0..5, got {cur.get("dof")}')
        self._dof = None if dof == list(range(6)) else dof
        self._gram_law = self._dof is None and law in _GRAM_LAWS
        self._select_fast_solves()
        self._version = getattr(self, '_version', 0) + 1
        cur['dof'] = dof
        self._desired_inv = None
        self._select_desired()
        self._blend_star = None         # (1 − k) L* of the blend law, per desired/k
        if getattr(self, '_law_in_force', law) != law:
            self._partitioned = None    # another law was in charge: forget the memory
        self._law_in_force = law
        #: the law that computes the commands now (status ``active_law``): the law's name;
        #: for ``jplus_bank`` the bank entry the last step chose (``jplus_bank |e|<=0.4``)
        self.active_law = str(getattr(law, 'value', law))

    def _select_fast_solves(self) -> None:
        """Choose the Cholesky solves for the options and the ``k`` desired features (κ_F only)."""
        fro = self._opts['cond_norm'] == 'fro'
        self._normal_fast = fro and self._k >= 6          # normal equations (k ≥ 6)
        self._row_fast = fro and 0 < self._k < 6          # the row space (a pair)

    def reset_memory(self) -> None:
        """Forget the state a law keeps between steps (the partitioned law's unwrapped θ)."""
        if self._partitioned is not None:
            self._partitioned.reset()

    def set_desired(self, sample: FeatureSample) -> None:
        """Set ``s*`` (and ``L*``), validated; the desired law's ``L*⁺`` is computed here."""
        s = np.asarray(sample.s, dtype=float)
        L = np.asarray(sample.L, dtype=float)
        if s.ndim != 1 or s.size == 0 or L.shape != (s.size, 6):
            raise ValueError(f'desired features of shape {s.shape} with L {L.shape}')
        if not (np.isfinite(s).all() and np.isfinite(L).all()):
            raise ValueError('desired features contain NaN or inf')
        mask = None
        if sample.angular is not None:
            mask = np.asarray(sample.angular, dtype=bool).reshape(-1)
            if mask.shape != s.shape:
                raise ValueError(f'angular mask of shape {mask.shape} for {s.shape} features')
            mask = mask if mask.any() else None
        self.desired = FeatureSample(tuple(sample.labels), s.copy(), L.copy(), mask)
        self._angular_rows = [] if mask is None else np.flatnonzero(mask).tolist()
        self._label_rows = {lbl: i for i, lbl in enumerate(self.desired.labels)}
        self._zeros_L = np.zeros(L.size)
        # work arrays of the step: [e | L̂] (k × 7) and the dposv right-hand side [L̂ᵀe | I]
        self._k = s.size
        self._select_fast_solves()
        self._gram_buf = np.zeros((s.size, 7))
        self._gram_views = (self._gram_buf[:, 1:], self._gram_buf[:, 0])     # L̂, e
        self._normal = NormalEquations(self._gram_buf)
        self._desired_inv = None
        self._blend_star = None
        self._partitioned = None
        self._version += 1
        self._select_desired()
        self._desired_inverse()

    def set_learned_inverse(self, matrix: np.ndarray, labels=()) -> None:
        """Set the J⊕ used by the ``jplus`` law (6 × k, twist space; paper §2.2)."""
        A = np.array(matrix, dtype=float)
        if A.ndim != 2 or A.shape[0] != 6 or A.shape[1] == 0:
            raise ValueError(f'J⊕ must be 6 × k (twist from features), got {A.shape}')
        if not np.isfinite(A).all():
            raise ValueError('J⊕ contains NaN or inf')
        sv = np.linalg.svd(A, compute_uv=False)
        rank = int((sv > 1e-10 * sv[0]).sum())
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float('inf')
        self._learned = (A, tuple(labels), rank, cond)

    def set_learned_bank(self, matrices, error_scales, labels=()) -> None:
        """Set the J⊕ bank of the ``jplus_bank`` law: one 6 × k matrix per error scale."""
        scales = np.asarray(error_scales, dtype=float)
        if len(matrices) == 0 or len(matrices) != scales.size:
            raise ValueError('the bank needs one error scale per J⊕')
        if not (np.isfinite(scales).all() and (scales > 0).all()):
            raise ValueError('bank error scales must be finite and > 0')
        order = np.argsort(scales)
        entries = []
        for i in order:
            self.set_learned_inverse(matrices[i], labels)     # validates, gives rank/cond
            A, _, rank, cond = self._learned
            entries.append((A, rank, cond))
        shapes = {a.shape for a, _, _ in entries}
        if len(shapes) != 1:
            raise ValueError('all J⊕ of a bank must have the same shape')
        self._bank = (scales[order], entries, tuple(labels))

    def _select_desired(self) -> None:
        """Cache ``L*`` restricted to the controlled DOF."""
        d = getattr(self, 'desired', None)
        self._desired_L_sel = None if d is None or self._dof is None else d.L[:, self._dof]

    def _desired_inverse(self):
        """``(L*⁺, rank, cond)`` for the current threshold, computed once."""
        thr = (self._opts['sv_threshold'], self._opts['cond_norm'])
        c = self._desired_inv
        if c is None or c[0] != thr:
            p = damped_pinv(self.desired.L if self._dof is None else self._desired_L_sel, thr[0])
            c = self._desired_inv = (thr, p.pinv, p.rank,
                                     cond_from_singular_values(p.singular_values, thr[1]))
        return c[1], c[2], c[3]

    def _partitioned_step(self, L: np.ndarray, e: np.ndarray, err: float):
        """``(−u/λ, rank, cond)`` of the partitioned law, or a zero output saying why not."""
        d = self.desired
        if self._dof is not None:
            return self._zero(ServoStatus.FEATURES_LOST, 'the partitioned law controls all 6 '
                              'DOF (dof must be 0..5)', err)
        if not accepts_labels(d.labels):
            return self._zero(ServoStatus.FEATURES_LOST, 'the partitioned law needs point_xy '
                              'features (x0, y0, x1, y1, …)', err)
        o = self._opts
        law = self._partitioned
        if (law is None or law.lam != o['lam'] or law.variant != o['partitioned_variant']
                or law.sv_threshold != o['sv_threshold']):
            keep = None if law is None else law.theta     # live changes keep the memory
            self._partitioned = PartitionedLaw(d.s, o['lam'], o['partitioned_variant'],
                                               sv_threshold=o['sv_threshold'])
            self._partitioned.theta = keep
        try:
            v, rank, info = self._partitioned.twist(e + d.s, L)
        except ValueError as exc:
            self.reset_memory()
            return self._zero(ServoStatus.SINGULAR, f'partitioned law: {exc}', err)
        self.last_partition = info
        # the common tail multiplies by −λ: hand back −v/λ (the law already includes λ)
        return v / -o['lam'], rank, float('nan')

    def _zero(self, status: ServoStatus, reason: str, err: float = float('nan')) -> ServoOutput:
        return ServoOutput(ZERO.copy(), status, err, float('nan'), 0, reason)

    def step(self, sample: FeatureSample | None) -> ServoOutput:
        """Twist for the current features (zero twist with a reason on any problem)."""
        d = self.desired
        if d is None:
            return self._zero(ServoStatus.FEATURES_LOST, 'no desired features yet')
        if sample is None:
            self.reset_memory()
            return self._zero(ServoStatus.FEATURES_LOST, 'features lost')
        s = np.asarray(sample.s, dtype=float)
        L = np.asarray(sample.L, dtype=float)
        labels = sample.labels
        if (labels if type(labels) is tuple else tuple(labels)) != d.labels:
            if self._opts['partial']:
                return self._step_partial(tuple(labels), s, L)
            return self._zero(ServoStatus.FEATURES_LOST,
                              'feature labels differ from the desired features')
        if s.shape != d.s.shape or L.shape != d.L.shape:
            return self._zero(ServoStatus.FEATURES_LOST,
                              f'features of shape {s.shape}/{L.shape}, expected {d.s.shape}')
        Wl, e = self._gram_views
        Wl[...] = L
        np.subtract(s, d.s, out=e)
        return self.step_work()

    def _step_partial(self, labels: tuple, s: np.ndarray, L: np.ndarray) -> ServoOutput:
        """
        Twist from a subset of the desired features (option ``partial``: a board's visible tags).

        The rows of ``s*`` and ``L*`` with the sample's labels are selected, and
        the law (current, desired, mean, blend) is applied to them with one SVD;
        the twist is zero (FEATURES_LOST) when the selected ``L̂`` has less than
        the rank of the controlled DOF — too few features left for the task —
        or for the laws that need every feature (J⊕, partitioned).  Slower
        than :meth:`step`'s full-set path; used only while features are missing.
        """
        d = self.desired
        o = self._opts
        index = self._label_rows
        rows = [index.get(lbl, -1) for lbl in labels]
        if not rows or min(rows) < 0:
            missing = next((lbl for lbl in labels if lbl not in index), None)
            return self._zero(ServoStatus.FEATURES_LOST, f'feature {missing!r} is not one of '
                              'the desired features' if missing else 'no features')
        if len(set(rows)) != len(rows):
            return self._zero(ServoStatus.FEATURES_LOST, 'repeated feature labels')
        k = len(rows)
        if s.shape != (k,) or L.shape != (k, 6):
            return self._zero(ServoStatus.FEATURES_LOST,
                              f'features of shape {s.shape}/{L.shape} for {k} labels')
        if not (np.isfinite(s).all() and np.isfinite(L).all()):
            return self._zero(ServoStatus.FEATURES_LOST, 'features contain NaN or inf')
        law = o['law']
        if law in _OWN_LAWS:
            return self._zero(ServoStatus.FEATURES_LOST,
                              f'the {law} law needs every feature ({k} of {d.s.size} seen)')
        r = np.asarray(rows)
        e = s - d.s[r]
        if d.angular is not None:
            m = d.angular[r]
            e[m] = np.mod(e[m] + math.pi, 2.0 * math.pi) - math.pi
        err = float(np.linalg.norm(e))
        sel = self._dof
        Lc = L if sel is None else L[:, sel]
        dL = d.L[r] if sel is None else d.L[r][:, sel]
        if law is InteractionChoice.CURRENT:
            A = Lc
        elif law is InteractionChoice.DESIRED:
            A = dL
        elif law is InteractionChoice.MEAN:
            A = 0.5 * (Lc + dL)
        else:
            A = o['blend_k'] * Lc + (1.0 - o['blend_k']) * dL
        u, rank, cond = pinv_solve(A, e, o['sv_threshold'], o['cond_norm'])
        need = A.shape[1]
        if rank < need:
            return self._zero(ServoStatus.FEATURES_LOST, f'{k} of {d.s.size} features seen: '
                              f'rank {rank} < {need} controlled DOF', err)
        u = -o['lam'] * np.asarray(u, dtype=float)
        if sel is None:
            v = u
        else:
            v = np.zeros(6)
            v[sel] = u
        if not np.isfinite(v).all():
            return self._zero(ServoStatus.NUMERICAL_ERROR, 'non-finite twist', err)
        if self._limited:
            v = saturate_twist(v, o['max_linear'] or None, o['max_angular'] or None)
        if err < o['convergence_tolerance'] and o['stop_on_convergence']:
            return ServoOutput(ZERO.copy(), ServoStatus.CONVERGED, err, float('nan'), 0,
                               'converged')
        status = _CONVERGED if err < o['convergence_tolerance'] else _RUNNING
        return ServoOutput(v, status, err, cond, rank,
                           f'{status.value} on {k} of {d.s.size} features')

    def work_array(self) -> np.ndarray:
        """
        Return the step's ``k × 7`` work array ``[s − s* | L]``, for fused producers.

        A producer that computes ``s`` and ``L`` itself (e.g.
        :class:`~.point_servo.PointServo`) writes ``s − s*`` into column 0 and
        ``L`` into columns 1–6 of this array, in the order of the desired
        labels, then calls :meth:`step_work`: the result is exactly
        :meth:`step`'s for the same ``s`` and ``L``.  Valid until the next
        :meth:`set_desired`.
        """
        if self.desired is None:
            raise ValueError('no desired features yet')
        return self._gram_buf

    @property
    def version(self) -> int:
        """Return a counter that changes whenever the options or desired features change."""
        return self._version

    def gram_composition(self) -> tuple[float, np.ndarray | None]:
        """
        Return ``(a, B)`` with ``L̂ = a L + B``: the law's ``L̂`` built in the work array.

        Current law ``(1, None)``; mean ``(½, ½ L*)`` (thesis 1.27); blend
        ``(k, (1 − k) L*)`` (1.28).  Other laws (and DOF subsets) use the raw
        ``L``: ``(1, None)``.  A producer that writes ``a L + B`` itself calls
        :meth:`step_work` with ``composed=True``.
        """
        law, d = self._opts['law'], self.desired
        if not self._gram_law or d is None or law is InteractionChoice.CURRENT:
            return 1.0, None
        if law is InteractionChoice.MEAN:
            return 0.5, 0.5 * d.L
        k = self._opts['blend_k']
        return k, (1.0 - k) * d.L

    def step_work(self, composed: bool = False) -> ServoOutput:
        """
        Twist for the features in :meth:`work_array` (see :meth:`step`).

        ``composed``: columns 1–6 already hold ``L̂`` of :meth:`gram_composition`.
        """
        o = self._opts
        d = self.desired
        if d is None:
            return self._zero(ServoStatus.FEATURES_LOST, 'no desired features yet')
        # One product G = [e L̂]ᵀ[e L̂] gives ‖e‖², L̂ᵀe and L̂ᵀL̂ (the normal equations of the
        # fast path).  L is checked through tr(L̂ᵀL̂) and s through ‖e‖: with s*, L* finite, a
        # NaN/inf in L or s makes them non-finite (the exact checks then decide, so an
        # overflow is not mistaken for one).
        Wl, e = self._gram_views       # L, then L̂ for the current, mean and blend laws
        L = Wl
        gram_law = self._gram_law
        if composed:
            pass
        elif gram_law and o['law'] is InteractionChoice.MEAN:
            Wl += d.L                  # L̂ in place (with L* finite, L̂ is finite iff L is,
            Wl *= 0.5                  # short of an overflow near 1e308)
        elif gram_law and o['law'] is InteractionChoice.BLEND:
            k = o['blend_k']
            if self._blend_star is None or self._blend_star[0] != k:
                self._blend_star = (k, (1.0 - k) * d.L)
            Wl *= k
            Wl += self._blend_star[1]
        wrap = self._angular_rows
        if wrap:                       # angle errors wrapped to (−π, π] (digest §6.3)
            ev = e.tolist()            # Python's float % is np.mod's (fmod, then the sign)
            for i in wrap:
                e[i] = (ev[i] + _PI) % _TAU - _PI
        G = self._normal.gram()
        dg = G.diagonal().tolist()     # ‖e‖², then the diagonal of L̂ᵀL̂
        tr_A = sum(dg[1:])
        if not _isfinite(tr_A) and not _all_finite(L, self._zeros_L):
            return self._zero(ServoStatus.FEATURES_LOST, 'features contain NaN or inf')
        err = math.sqrt(dg[0])
        if not _isfinite(err) and not np.isfinite(e).all():
            return self._zero(ServoStatus.FEATURES_LOST, 'features contain NaN or inf')
        if err < o['convergence_tolerance'] and o['stop_on_convergence']:
            return ServoOutput(ZERO.copy(), ServoStatus.CONVERGED, err, float('nan'), 0,
                               'converged')
        if gram_law and self._normal_fast:   # L̂ in the work array, L̂ᵀL̂ and L̂ᵀe in G
            r = self._normal.solve(o['sv_threshold'], trace_A=tr_A, scale=-o['lam'])
            if r is not None:          # full rank, κ_F bounded: the SVD's result, done
                v, cond = r
                if not all(map(_isfinite, v.tolist())):
                    return self._zero(ServoStatus.NUMERICAL_ERROR, 'non-finite twist', err)
                if self._limited:
                    v = saturate_twist(v, o['max_linear'] or None, o['max_angular'] or None)
                if err < o['convergence_tolerance']:
                    return _tuple_new(ServoOutput, (v, _CONVERGED, err, cond, 6, _CONVERGED_S))
                return _tuple_new(ServoOutput, (v, _RUNNING, err, cond, 6, _RUNNING_S))
        law = o['law']
        sel = self._dof
        dL = d.L
        if sel is not None:            # a subset of the DOF (thesis 3.1–3.2): L's columns
            L = L[:, sel]
            dL = self._desired_L_sel
        r = None
        if gram_law and self._row_fast:  # k < 6 features (a pair): L⁺ = Lᵀ(LLᵀ)⁻¹
            r = row_space_solve(Wl, e, o['sv_threshold'])
        if r is not None:
            u, cond = r
            rank = self._k
        elif gram_law:                 # ill-conditioned, rank-deficient or exact κ₂ asked: SVD
            u, rank, cond = pinv_solve(Wl, e, o['sv_threshold'], o['cond_norm'])
        elif law == JPLUS_BANK:
            if self._bank is None:
                return self._zero(ServoStatus.FEATURES_LOST, 'no learned J⊕ bank loaded', err)
            scales, entries, labels = self._bank
            i = min(int(np.searchsorted(scales, err)), len(entries) - 1)
            A, rank, cond = entries[i]
            self.active_law = f'{JPLUS_BANK} |e|<={scales[i]:.3g}'
            if A.shape[1] != e.size or (labels and tuple(labels) != d.labels):
                return self._zero(ServoStatus.FEATURES_LOST,
                                  'the learned J⊕ bank does not match the features', err)
            u = A @ e if sel is None else A[sel] @ e
        elif law == PARTITIONED:
            r = self._partitioned_step(L, e, err)
            if isinstance(r, ServoOutput):
                return r
            u, rank, cond = r
        elif law == JPLUS:
            if self._learned is None:
                return self._zero(ServoStatus.FEATURES_LOST, 'no learned J⊕ loaded', err)
            A, labels, rank, cond = self._learned
            if A.shape[1] != e.size or (labels and tuple(labels) != d.labels):
                return self._zero(ServoStatus.FEATURES_LOST,
                                  'the learned J⊕ does not match the features', err)
            u = A @ e if sel is None else A[sel] @ e
        elif law is InteractionChoice.DESIRED:
            C, rank, cond = self._desired_inverse()
            u = C @ e
        elif law is InteractionChoice.CURRENT:
            u, rank, cond = pinv_solve(L, e, o['sv_threshold'], o['cond_norm'])
        elif law is InteractionChoice.MEAN:
            u, rank, cond = pinv_solve(0.5 * (L + dL), e, o['sv_threshold'], o['cond_norm'])
        else:
            k = o['blend_k']
            if self._blend_star is None or self._blend_star[0] != k:
                self._blend_star = (k, (1.0 - k) * dL)
            u, rank, cond = pinv_solve(k * L + self._blend_star[1], e, o['sv_threshold'],
                                       o['cond_norm'])
        u *= -o['lam']              # u is a fresh array in every branch
        if sel is None:
            v = u
        else:
            v = np.zeros(6)
            v[sel] = u
        if not all(map(_isfinite, v.tolist())):
            return self._zero(ServoStatus.NUMERICAL_ERROR, 'non-finite twist', err)
        if self._limited:
            v = saturate_twist(v, o['max_linear'] or None, o['max_angular'] or None)
        status = _CONVERGED if err < o['convergence_tolerance'] else _RUNNING
        if rank < min(L.shape):
            status = ServoStatus.SINGULAR if status is _RUNNING else status
        return _fast_output(v, status, err, cond, rank, status.value)
