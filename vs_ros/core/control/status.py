"""
Outcome of a visual-servoing loop, moveit_servo style (one enum, pure data).

A servo step or a whole run ends in exactly one :class:`ServoStatus`.  ``RUNNING``
(and a node's ``WAITING`` for its first features) is non-terminal; the others say
why the loop should stop.  The
failure cases are the ones the thesis and the paper discuss: the camera reaching
the object plane (paper §3.3, sim. 3), the target leaving the field of view
(thesis §3.4.4, Table 3.3), a loss of rank of ``L̂`` (digest §6.9), divergence
(paper §4, 180° roll).
"""

from __future__ import annotations

from enum import Enum


class ServoStatus(str, Enum):
    """Why a servo loop is running or why it stopped."""

    RUNNING = 'running'
    CONVERGED = 'converged'
    DIVERGED = 'diverged'
    STALLED = 'stalled'
    CAMERA_THROUGH_PLANE = 'camera_through_plane'
    OUT_OF_VIEW = 'out_of_view'
    FEATURES_LOST = 'features_lost'
    SINGULAR = 'singular'
    ITERATION_LIMIT = 'iteration_limit'
    TIME_LIMIT = 'time_limit'
    NUMERICAL_ERROR = 'numerical_error'
    #: more than one publisher on an input: the node refuses to move (issue 17)
    CONFLICT = 'conflict'
    #: a controller node before its first valid features: nothing commanded yet, nothing lost
    WAITING = 'waiting'

    @property
    def terminal(self) -> bool:
        """Return True for every status except ``RUNNING`` and ``WAITING``."""
        return self not in (ServoStatus.RUNNING, ServoStatus.WAITING)

    @property
    def success(self) -> bool:
        """Return True only for ``CONVERGED``."""
        return self is ServoStatus.CONVERGED
