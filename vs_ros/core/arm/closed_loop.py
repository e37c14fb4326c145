"""
A point-feature servo of a simulated arm in one process (the arm's core runs).

``s`` the metric image points ``(x, y)`` of the target's corners (thesis eq.
2.1), ``v_c = −λ L̂⁺ (s − s*)`` (thesis 1.15) with ``L̂`` at the current features
and true depths, then ``q̇`` from :class:`.twist_to_joints.TwistToJoints` and
one step of :class:`.simulated.SimulatedArm`.  The nodes run the same chain
over DDS; this is the reference their iteration counts are compared with.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .simulated import SimulatedArm
from .twist_to_joints import TwistToJoints
from ..features.points import PointsXY
from ..geometry.se3 import inv

__all__ = ['ArmRun', 'run_point_servo', 'square_corners']


def square_corners(side: float) -> np.ndarray:
    """Corners (4, 3) of a square of ``side`` m in the target plane ``Z_o = 0``."""
    h = side / 2.0
    return np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])


@dataclass
class ArmRun:
    """What a run did: its iterations, error norms, joints and limit events."""

    converged: bool
    iterations: int
    errors: list = field(default_factory=list)          #: ‖s − s*‖ per iteration
    q: list = field(default_factory=list)               #: joint positions per iteration
    damping: list = field(default_factory=list)         #: μ per iteration
    limit_hits: list = field(default_factory=list)      #: (step, joint, side)
    min_margin: tuple = (-1, np.nan, np.nan)            #: (joint, rad, fraction) closest
    reason: str = ''


def run_point_servo(sim: SimulatedArm, step: TwistToJoints, points_o: np.ndarray,
                    cTo_star: np.ndarray, lam: float = 0.2, dt: float = 1.0,
                    tolerance: float = 1e-5, max_iterations: int = 500) -> ArmRun:
    """
    Servo until ``‖s − s*‖ < tolerance`` (converged) or ``max_iterations``.

    Stops early, not converged, when a point leaves the front of the camera.
    """
    feat = PointsXY(len(points_o))
    P_h = np.c_[points_o, np.ones(len(points_o))]

    def measure(cTo):
        cP = (cTo @ P_h.T).T[:, :3]
        return feat.from_geometry(cP), cP[:, 2]

    s_star, _ = measure(cTo_star)
    run = ArmRun(False, 0)
    for k in range(max_iterations):
        cTo = inv(sim.pose)
        if np.any((cTo @ P_h.T)[2] <= 0):
            run.reason = 'a point went behind the camera'
            break
        s, Z = measure(cTo)
        e = s - s_star
        run.errors.append(float(np.linalg.norm(e)))
        run.q.append(sim.q)
        if run.errors[-1] < tolerance:
            run.converged, run.iterations = True, k
            break
        L = feat.interaction_matrix(s, Z)
        v = -lam * np.linalg.pinv(L) @ e
        cmd = step.command(sim.q, v)
        if not cmd.ok:
            run.reason = cmd.error
            break
        run.damping.append(cmd.damping)
        sim.step(cmd.qdot, dt)
    else:
        run.iterations = max_iterations
        run.reason = 'max_iterations'
    if not run.converged and not run.iterations:
        run.iterations = len(run.errors)
    run.limit_hits = list(sim.limit_hits)
    run.min_margin = sim.min_margin
    return run
