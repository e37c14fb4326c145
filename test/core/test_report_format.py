"""Report figures (issue 29): 3 significant digits, dust below the floor, exact counts."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from vs_ros.core.report_format import (DIGITS, figure, figure_interval, figures_in, FLOOR,
                                       same_figures)


@pytest.mark.parametrize('x, text', [
    (0.0, '< 1e-09'), (-0.0, '< 1e-09'), (1.68e-15, '< 1e-09'), (-3.29e-14, '< 1e-09'),
    (4.79e-12, '< 1e-09'), (1e-9, '1.00e-09'), (2.5e-9, '2.50e-09'), (4.62e-09, '4.62e-09'),
    (2.5712e-03, '2.57e-03'), (0.009996, '0.0100'), (0.01, '0.0100'), (0.0257, '0.0257'),
    (0.042, '0.0420'), (3.0, '3.00'), (2.99999999999, '3.00'), (5.757, '5.76'),
    (-5.757, '-5.76'), (13.663, '13.7'), (123.45, '123'), (999.4, '999'), (999.6, '1.00e+03'),
    (1234.5, '1.23e+03'), (-1.5e7, '-1.50e+07'), (math.nan, 'nan'), (math.inf, 'inf'),
    (-math.inf, '-inf'), (np.float64(0.0257), '0.0257'), (np.float32(3.0), '3.00'),
])
def test_floats_have_three_significant_digits_and_dust_is_below_the_floor(x, text):
    assert figure(x) == text


def test_bools_integers_and_other_values_are_printed_exactly():
    assert figure(True) == 'yes' and figure(False) == 'no'
    assert figure(50) == '50' and figure(np.int64(-7)) == '-7'
    assert figure(10 ** 17) == str(10 ** 17)
    assert figure('converged') == 'converged' and figure(None) == 'None'


def test_the_floor_and_digits_are_parameters():
    assert figure(5e-11, floor=1e-12) == '5.00e-11' and figure(5e-13, floor=1e-12) == '< 1e-12'
    assert figure(3.14159, digits=5) == '3.1416' and figure(DIGITS) == '3' and FLOOR == 1e-9


@settings(max_examples=300, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e12, max_value=1e12))
def test_a_printed_figure_is_within_half_a_unit_of_its_last_digit(x):
    lo, hi = figure_interval(figure(x))
    if abs(x) < FLOOR:
        assert (lo, hi) in ((-FLOOR, FLOOR), (0.0, 0.0))
        return
    slack = 4e-16 * abs(x)          # the interval's ends are themselves rounded (2 ulps)
    assert lo - slack <= x <= hi + slack
    # three significant digits: the half-unit is 5e-4 to 5e-3 of the value
    assert 4.9e-4 * abs(x) <= (hi - lo) / 2 <= 5.1e-3 * abs(x)


def test_figure_interval_reads_every_form_and_rejects_words():
    assert figure_interval('0.0257') == pytest.approx((0.02565, 0.02575), rel=1e-12)
    assert figure_interval('< 1e-09') == (-1e-9, 1e-9)
    assert figure_interval('0') == (0.0, 0.0)
    assert figure_interval('-2.57e-03') == pytest.approx((-2.575e-3, -2.565e-3), rel=1e-12)
    assert figure_interval('inf') == (math.inf, math.inf)
    assert all(math.isnan(v) for v in figure_interval('nan'))
    with pytest.raises(ValueError):
        figure_interval('converged')


def test_figures_in_text_skip_numbers_inside_words():
    row = '| C1 CA k=2 d02 | converged | 274 | < 1e-09 | 5.52e-05 | -0.410 | nan | rank 6 |'
    assert figures_in(row) == ['2', '274', '< 1e-09', '5.52e-05', '-0.410', 'nan', '6']


def test_same_figures_allows_one_unit_in_the_last_digit_and_nothing_else():
    # the row (t err 1.68e-15 here, 1.95e-15 with AVX-512; excursion 4.44e-16 and 0)
    row = '| 180° cylindrical J_i+ | converged | 50 | %s | 2.57e-03 | 3.00 | %s | x 0.0420 |'
    assert figure(1.68e-15) == figure(1.95e-15) and figure(4.44e-16) == figure(0.0)
    row = row % (figure(1.68e-15), figure(4.44e-16))
    assert same_figures(row, row)
    assert same_figures(row, row.replace('3.00 | < 1e-09', '3.00 | 0'))    # '0': inside
    assert same_figures(row, row.replace('2.57e-03', '2.58e-03'))           # adjacent roundings
    assert same_figures(row, row.replace('3.00', '2.99'))
    assert same_figures(row, row.replace('0.0420', '0.0421'))
    assert not same_figures(row, row.replace('2.57e-03', '2.59e-03'))       # two units
    assert not same_figures(row, row.replace('3.00', '3.02'))
    assert not same_figures(row, row.replace('| 50 |', '| 51 |'))           # counts are exact
    assert not same_figures(row, row.replace('converged', 'diverged'))      # words are exact
    assert not same_figures(row, row.replace('3.00 | < 1e-09', '3.00 | 2.00e-09'))   # above
    assert not same_figures(row, row.replace('180°', '181°'))
    assert not same_figures(row, row + ' 1 |')                             # one figure more
    assert not same_figures('a nan', 'a 1.00') and same_figures('a nan', 'a nan')
    assert not same_figures('a inf', 'a -inf') and same_figures('a -inf', 'a -inf')
    assert same_figures('a 3.00', 'a 3.03', noise=1e-2) and not same_figures('a 3.00', 'a 3.03')
