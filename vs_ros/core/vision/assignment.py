"""
Minimum-cost one-to-one assignment (the Hungarian problem), SciPy imported on first use.

:func:`linear_sum_assignment` is :func:`scipy.optimize.linear_sum_assignment`
(Crouse's shortest augmenting path, exact).  ``scipy.optimize`` costs
~0.9 s to import, so it is imported when an assignment is first solved, not
when a node, the CLI or a test imports the target kinds that may need one;
the feature_extractor node calls :func:`warm_up` at start, so that its first
tracked frame is not 0.9 s late.
"""

from __future__ import annotations

import numpy as np

__all__ = ['linear_sum_assignment']

_solver = None


def warm_up() -> None:
    """Import the solver now (a node that will track calls it at start, not at a frame)."""
    global _solver
    if _solver is None:
        from scipy.optimize import linear_sum_assignment as solver
        _solver = solver


def linear_sum_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(rows, cols)`` of the minimum-cost assignment of the ``cost`` matrix."""
    if _solver is None:
        warm_up()
    return _solver(cost)
