"""
The one closed-loop engine: measure → features → law → robot, with explicit stop rules.

Every closed loop of vs_ros — ``vs-ros sim``, ``vs-ros reproduce``, the paper's
four-point experiments, the sweeps — is :func:`run_loop` over a
:class:`ClosedLoop` (the stages of a scenario, :mod:`.scenario`; or the
experiments' feature + controller, :mod:`vs_ros.core.experiments.closed_loop`).

**One iteration** ``k = 0, 1, 2, …`` is: (1) the pose rules look at the
camera pose reached after ``k`` commands (e.g. through the object plane);
(2) the loop measures the features there and computes the law's command from
them (:meth:`ClosedLoop.step`); (3) the feature rules look at that
measurement (convergence, divergence; a lost measurement stops the run);
(4) if no rule fired and ``k < max_iterations``, the command is applied for
one ``dt`` and ``k`` becomes ``k + 1``.  So **``iterations`` is the number of
commands applied**, and a run **converges at iteration k** when the
measurement taken after ``k`` commands satisfies the convergence rule (the
command computed from that last measurement is not applied).  With ViSP's
rule ``‖e‖ < 1e-6`` (:class:`~.stops.ErrorNormBelow`) this is ViSP 3.5's count
(``test/core/loop/test_loop_visp_counts.py``); a camera found through the
plane after 3 commands stopped at iteration 3.

Observers (:mod:`.observers`) hook in at the start, at each measurement and
after each move; the path metrics of :class:`Result` are always kept.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Iterable, Protocol, Sequence

import numpy as np

from .stops import StopRule
from ..control.status import ServoStatus


@dataclass
class Step:
    """What one measurement gave: the error, the law's command, why it is lost (if so)."""

    #: ‖e‖ of the features (the law's own norm: angles wrapped), NaN when lost
    error_norm: float
    #: the law's status for this measurement (CONVERGED when ‖e‖ < its tolerance)
    status: ServoStatus = ServoStatus.RUNNING
    #: the camera twist to apply (None: the loop moves by :attr:`next_pose`)
    twist: np.ndarray | None = None
    #: the next camera pose ``oTc`` (pose-update laws), None for twist laws
    next_pose: np.ndarray | None = None
    #: True when the features could not be measured (the run stops)
    lost: bool = False
    #: rank of the inverted matrix (0 = unknown)
    rank: int = 0
    #: the target point depths at this pose (None when the loop has none)
    depths: np.ndarray | None = None
    reason: str = ''


class ClosedLoop(Protocol):
    """What :func:`run_loop` iterates (see the module docstring)."""

    #: the law's name (shown in results)
    name: str

    @property
    def pose(self) -> np.ndarray:
        """Return the camera pose ``oTc`` in the target frame."""

    @property
    def desired_pose(self) -> np.ndarray:
        """Return the desired camera pose ``oTc*``."""

    def step(self, visible: bool = True) -> Step:
        """Measure at the current pose (lost when not ``visible``) and compute the command."""

    def apply(self, step: Step) -> None:
        """Apply the command of ``step`` (one ``dt``)."""

    def target_distance(self, oTc: np.ndarray) -> float:
        """Return the camera's distance to the target at ``oTc`` (≤ 0: reached it)."""

    def pose_error(self) -> tuple[float, float]:
        """Return the translation (m) and rotation (rad) error to the desired pose."""


class Observer:
    """Hooks of :func:`run_loop`; every method is optional (the defaults do nothing)."""

    def start(self, loop: ClosedLoop) -> None:
        """Before iteration 0 (e.g. replace ``s*``, change the depth estimates)."""

    def visible(self, loop: ClosedLoop) -> bool:
        """Return False to make this iteration's measurement lost (e.g. out of the image)."""
        return True

    def measured(self, k: int, loop: ClosedLoop, step: Step) -> None:
        """After the measurement of iteration ``k`` (before the stop rules)."""

    def moved(self, k: int, loop: ClosedLoop) -> None:
        """After the command of iteration ``k - 1`` was applied (``k`` commands so far)."""

    def finish(self, loop: ClosedLoop, result: 'Result') -> None:
        """After the run; may add entries to ``result.extra``."""


@dataclass
class Result:
    """Outcome of one run; distances are the loop's ``target_distance`` (see its docstring)."""

    law: str
    status: ServoStatus
    #: commands applied (the module docstring's definition of an iteration)
    iterations: int
    #: final translation error (m) and rotation error (rad) to the desired pose
    translation_error: float
    rotation_error: float
    final_error_norm: float
    reason: str = ''
    #: ‖e‖ of every measurement, the last one included
    error_norms: list = field(default_factory=list, repr=False)
    ranks: list = field(default_factory=list, repr=False)
    #: camera centres (initial one first, then after each command), (iterations + 1, 3)
    positions: np.ndarray | None = field(default=None, repr=False)
    path_length: float = 0.0
    #: distance start → end of the camera centre
    chord: float = 0.0
    #: largest |d − d*| of the target distance d from its desired value
    max_excursion: float = 0.0
    min_distance: float = math.inf
    max_distance: float = -math.inf
    #: with ``record=True``: the twist computed at, and the pose of, every measurement
    twists: list = field(default_factory=list, repr=False)
    poses: list = field(default_factory=list, repr=False)
    extra: dict = field(default_factory=dict)

    @property
    def converged(self) -> bool:
        """Return True when the convergence rule stopped the run."""
        return self.status is ServoStatus.CONVERGED

    @property
    def rotation_error_deg(self) -> float:
        """Return the final rotation error in degrees."""
        return math.degrees(self.rotation_error)

    @property
    def dof(self):
        """Return the DOF the features control (scenario runs), or None."""
        return self.extra.get('dof')

    @property
    def controlled_error(self):
        """Return the pose error (m, rad) in the controlled DOF (scenario runs), or None."""
        return self.extra.get('controlled_error')

    def summary(self) -> str:
        """One line: converged yes/no, iterations, final pose error (controlled DOF)."""
        line = summary_line(self.converged, self.iterations, self.translation_error,
                            self.rotation_error, self.status.value, self.dof,
                            self.controlled_error)
        arm = self.extra.get('arm_summary')       # robot.type arm: its joint limits
        return line if not arm else f'{line}; {arm}'


def summary_line(converged: bool, iterations, translation_error: float,
                 rotation_error: float, reason: str, dof=None, controlled_error=None) -> str:
    """
    Return the one-line result of a run (``vs-ros sim`` and ``vs-ros run`` print it).

    Errors in m and rad; with a :class:`~..scenarios.controlled_dof.ControlledDof` that is
    not full and ``controlled_error`` ``(m, rad)``, the error in the controlled DOF first.
    """
    if dof is None or dof.full or controlled_error is None:
        err = (f'final pose error: {translation_error * 1e3:.3f} mm, '
               f'{math.degrees(rotation_error):.4f} deg')
    else:
        tc, rc = controlled_error
        err = (f'pose error in the controlled DOF: {tc * 1e3:.3f} mm, '
               f'{math.degrees(rc):.4f} deg ({dof.describe()}; full pose error '
               f'{translation_error * 1e3:.1f} mm, '
               f'{math.degrees(rotation_error):.2f} deg, not controlled)')
    return (f'converged: {"yes" if converged else "no"}, iterations: {iterations}, '
            f'{err} ({reason})')


def run_loop(loop: ClosedLoop, stops: Sequence[StopRule], observers: Iterable[Observer] = (),
             max_iterations: int = 1000, record: bool = False) -> Result:
    """
    Run ``loop`` until a stop rule fires or ``max_iterations`` commands were applied.

    ``stops`` are checked in order, the first that fires wins: pose rules before the
    measurement, feature rules after it (:mod:`.stops`).  See the module docstring for
    what one iteration is.
    """
    if int(max_iterations) < 0:
        raise ValueError(f'max_iterations must be >= 0, got {max_iterations}')
    observers = list(observers)
    pose_rules = [r for r in stops if r.phase == 'pose']
    feature_rules = [r for r in stops if r.phase != 'pose']
    for r in stops:
        r.reset(loop)
    for o in observers:
        o.start(loop)
    oTc_star = loop.desired_pose
    d_star = loop.target_distance(oTc_star)
    oTc = loop.pose
    positions = [oTc[:3, 3].copy()]
    d = loop.target_distance(oTc)
    min_d = max_d = d
    exc = abs(d - d_star)
    errors, ranks, twists, poses = [], [], [], []
    k = 0
    status, reason, e_norm = ServoStatus.RUNNING, '', math.nan
    while True:
        fired = _first(pose_rules, k, loop, None)
        if fired is not None:
            status, reason = fired
            break
        visible = all(o.visible(loop) for o in observers)
        step = loop.step(visible)
        for o in observers:
            o.measured(k, loop, step)
        if not step.lost:
            e_norm = step.error_norm
            errors.append(e_norm)
            ranks.append(step.rank)
            if record:
                poses.append(loop.pose.copy())
                twists.append(None if step.twist is None else step.twist.copy())
        fired = _first(feature_rules, k, loop, step)
        if fired is not None:
            status, reason = fired
            break
        if step.lost:
            status, reason = ServoStatus.FEATURES_LOST, step.reason or 'features lost'
            break
        if k >= max_iterations:
            status, reason = ServoStatus.ITERATION_LIMIT, f'{k} iterations without converging'
            break
        loop.apply(step)
        k += 1
        oTc = loop.pose
        positions.append(oTc[:3, 3].copy())
        d = loop.target_distance(oTc)
        if math.isfinite(d):
            min_d, max_d = min(min_d, d), max(max_d, d)
            exc = max(exc, abs(d - d_star))
        else:
            min_d, exc = min(min_d, d), math.inf
        for o in observers:
            o.moved(k, loop)
    t_err, r_err = loop.pose_error()
    pos = np.array(positions)
    res = Result(loop.name, status, k, float(t_err), float(r_err), float(e_norm), reason,
                 errors, ranks, pos,
                 float(np.linalg.norm(np.diff(pos, axis=0), axis=1).sum()),
                 float(np.linalg.norm(pos[-1] - pos[0])), float(exc), float(min_d),
                 float(max_d), twists, poses)
    for o in observers:
        o.finish(loop, res)
    return res


def _first(rules, k: int, loop, step) -> tuple[ServoStatus, str] | None:
    for r in rules:
        st = r.check(k, loop, step)
        if st is not None:
            return st, r.reason
    return None


__all__ = ['ClosedLoop', 'Observer', 'Result', 'run_loop', 'Step']
