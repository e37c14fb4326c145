"""
Minimum-cost one-to-one assignment (the Hungarian problem), SciPy imported on first use.

:func:`linear_sum_assignment` is :func:`scipy.optimize.linear_sum_assignment`
(Crouse's shortest augmenting path, exact).  ``scipy.optimize`` costs
~0.9 s to import, so it is imported when an assignment is first solved, not
when a node, the CLI or a test imports the target kinds that may need one.
"""

from __future__ import annotations

import numpy as np

__all__ = ['linear_sum_assignment']

_solver = None


def linear_sum_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(rows, cols)`` of the minimum-cost assignment of the ``cost`` matrix."""
    global _solver
    if _solver is None:
        from scipy.optimize import linear_sum_assignment as solver
        _solver = solver
    return _solver(cost)
