"""
``geometry.vectors``: the fast cross product and row norms are numpy's, bit for bit.

Exact by construction on any IEEE-754 CPU (issue 29): ``cross`` does np.cross's
products and differences (each correctly rounded, no fused multiply-add between
separate ufunc or Python float operations), ``row_norms`` calls the very
``sqrt(add.reduce(P * P, axis=-1))`` of ``np.linalg.norm(P, axis=-1)`` on the same layout.
"""

from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
import numpy as np
import pytest

from vs_ros.core.geometry.vectors import cross, row_norms

_floats = st.floats(-1e6, 1e6, allow_nan=False, width=64)


@settings(max_examples=200, deadline=None)
@given(a=arrays(np.float64, 3, elements=_floats), b=arrays(np.float64, 3, elements=_floats))
def test_cross_of_two_vectors_is_numpys_bit_for_bit(a, b):
    c = cross(a, b)
    assert c.dtype == np.float64 and c.shape == (3,)
    assert np.array_equal(c, np.cross(a, b))


@settings(max_examples=100, deadline=None)
@given(n=st.integers(1, 6), data=st.data())
def test_cross_broadcasts_like_numpy(n, data):
    a = data.draw(arrays(np.float64, (n, 3), elements=_floats))
    b = data.draw(arrays(np.float64, 3, elements=_floats))
    assert np.array_equal(cross(a, b), np.cross(a, b))
    assert np.array_equal(cross(b, a), np.cross(b, a))
    a2 = data.draw(arrays(np.float64, (2, n, 3), elements=_floats))
    assert np.array_equal(cross(a2, a), np.cross(a2, a))


def test_cross_takes_lists_and_integers_and_orients_right_handed():
    assert np.array_equal(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0])
    assert np.array_equal(cross([0, 1, 0], [1, 0, 0]), np.cross([0, 1, 0], [1, 0, 0]))
    assert cross([0, 1, 0], [1, 0, 0]).dtype == np.cross([0, 1, 0], [1, 0, 0]).dtype


def test_cross_rejects_vectors_that_are_not_3d():
    with pytest.raises(ValueError, match='length 3'):
        cross(np.ones(2), np.ones(2))
    with pytest.raises(ValueError, match='length 3'):
        cross(np.ones((4, 2)), np.ones(3))


@settings(max_examples=100, deadline=None)
@given(n=st.integers(1, 40), k=st.integers(1, 4), data=st.data())
def test_row_norms_are_numpys_bit_for_bit(n, k, data):
    P = data.draw(arrays(np.float64, (n, k), elements=_floats))
    assert np.array_equal(row_norms(P), np.linalg.norm(P, axis=1))
    assert row_norms(P[0]) == np.linalg.norm(P[0:1], axis=1)[0]
    assert np.array_equal(row_norms(P[None]), np.linalg.norm(P[None], axis=-1))
