"""
Observer of an arm's joints in a scenario run (``robot.type: arm``).

Records the closest approach of any joint to its limit (relative to its
range), the limits reached, the damping and the joint positions of every
iteration; the run's summary names the closest approach
(:func:`~..arm.simulated.limits_summary`).
"""

from __future__ import annotations

from .engine import Observer
from ..arm.simulated import limits_summary

__all__ = ['ArmJointLimits']


class ArmJointLimits(Observer):
    """Add ``arm_joints``, ``arm_min_margin``, ``arm_limit_hits``, ``arm_summary`` to extra."""

    def start(self, loop) -> None:
        """Start the joint record at the initial joints."""
        self.q = [loop.sim.robot.q]
        self.damping = []

    def moved(self, k: int, loop) -> None:
        """Record the joints after a command, and the command's damping."""
        self.q.append(loop.sim.robot.q)
        if loop.arm_command is not None:
            self.damping.append(loop.arm_command.damping)

    def finish(self, loop, result) -> None:
        """Put the record and the summary text in ``result.extra``."""
        robot = loop.sim.robot
        result.extra['arm_joints'] = self.q
        result.extra['arm_damping'] = self.damping
        result.extra['arm_min_margin'] = robot.min_margin
        result.extra['arm_limit_hits'] = list(robot.limit_hits)
        result.extra['arm_summary'] = limits_summary(robot.arm, robot.min_margin,
                                                     robot.limit_hits)
