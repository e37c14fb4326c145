"""
Figures for reports at the precision that carries meaning (issue 29).

A closed-loop run computes its metrics through ~10³ iterations of floating-point
maps; two IEEE-754 machines (say, with and without AVX-512 paths in numpy, whose
SIMD ``sin``/``atan2``/``norm`` differ from libm by a few ulps) agree on them to
~1e-12 absolute, not to the last digit.  A report printed from them is the same
on every machine when it shows

* three significant digits (a relative step of 1e-3, far above the relative noise
  of the quantities printed), and
* nothing below :data:`FLOOR`: a magnitude under it is rounding dust (quantities that
  are 0 by construction reach 5e-12 in docs/REPRODUCTION.md: the path of a camera
  that only rotates), printed ``< 1e-09`` with no sign, and so is an exact zero (the
  dust of one CPU is an exact 0 on another: 4.4e-16 against 0 in issue 29).

No dependencies (the standard library only), so any report module can use it.
"""

from __future__ import annotations

import math
import re

__all__ = ['FLOOR', 'DIGITS', 'figure', 'figure_interval', 'figures_in', 'same_figures']

FLOOR = 1e-9
DIGITS = 3
_BELOW = f'< {FLOOR:.0e}'
_NUMBER = re.compile(r'[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?')
_INTEGER = re.compile(r'[-+]?\d+')
# a figure in running text: '< 1e-09', or a number / nan / inf not inside a word ('d02')
_FIGURE = re.compile(r'(<\s*\d(?:\.\d*)?[eE][-+]?\d+|(?<![\w.])(?:[-+]?(?:\d+\.?\d*|\.\d+)'
                     r'(?:[eE][-+]?\d+)?|-?inf|nan)(?![\w.]))')


def figure(x, floor: float = FLOOR, digits: int = DIGITS) -> str:
    """
    Return ``x`` as printed in a report.

    ``bool`` → ``yes``/``no``; integers exactly; a float with ``digits``
    significant digits (fixed point from 0.01 to 999, else ``1.23e-05``),
    ``< 1e-09`` when ``|x| < floor`` (zero included), ``nan``/``inf``/``-inf``;
    anything else with ``str``.
    """
    if isinstance(x, bool):
        return 'yes' if x else 'no'
    if isinstance(x, int) or (hasattr(x, 'dtype') and getattr(x.dtype, 'kind', '') in 'iu'):
        return str(int(x))
    if isinstance(x, float) or (hasattr(x, 'dtype') and getattr(x.dtype, 'kind', '') == 'f'):
        x = float(x)
        if math.isnan(x):
            return 'nan'
        if math.isinf(x):
            return 'inf' if x > 0 else '-inf'
        if abs(x) < floor:          # zero too: dust on another CPU may be an exact 0 here
            return _BELOW if floor == FLOOR else f'< {floor:.0e}'
        e = int(f'{x:.{digits - 1}e}'.split('e')[1])     # the exponent after rounding
        if -2 <= e < digits:
            return f'{x:.{digits - 1 - e}f}'
        return f'{x:.{digits - 1}e}'
    return str(x)


def figure_interval(text: str) -> tuple[float, float]:
    """
    Return the closed interval of values that :func:`figure` prints as ``text``.

    ``'0.0257'`` → [0.02565, 0.02575]; ``'< 1e-09'`` → [-1e-9, 1e-9];
    ``'0'`` → [0, 0]; ``'nan'`` → (nan, nan).  Raises ``ValueError`` for other text.
    """
    text = text.strip()
    if text.startswith('<'):
        f = float(text[1:])
        return -f, f
    if text in ('nan', 'inf', '-inf'):
        v = float(text)
        return v, v
    if not _NUMBER.fullmatch(text):
        raise ValueError(f'not a figure: {text!r}')
    v = float(text)
    if v == 0.0:
        return 0.0, 0.0
    mant = text.lower().split('e')[0]
    decimals = len(mant.split('.')[1]) if '.' in mant else 0
    exp = int(text.lower().split('e')[1]) if 'e' in text.lower() else 0
    half = 0.5 * 10.0 ** (exp - decimals)
    return v - half, v + half


def same_figures(a: str, b: str, noise: float = 0.0) -> bool:
    """
    Return whether two printed texts differ only where their numbers are within rounding.

    The texts are split into figures (numbers, ``nan``, ``inf``, ``< 1e-09``) and
    the text between them; the text must be equal, and each pair of figures
    printable from values no more than ``noise`` (relative) apart: their
    intervals (:func:`figure_interval`), each widened by ``noise`` times its
    magnitude, overlap.  So two roundings of values closer than their last digit
    may differ by one unit in it, and ``< 1e-09`` matches ``0`` or a number inside
    the floor, never one outside.  Integers (no point, no exponent) must be equal:
    counts are exact, so is a label's number (a float of 100 to 999, printed
    without decimals, is held to the same).
    """
    ta, fa = _split(a)
    tb, fb = _split(b)
    if ta != tb:
        return False
    for x, y in zip(fa, fb):
        if (_INTEGER.fullmatch(x) or _INTEGER.fullmatch(y)) and '<' not in x + y:
            if x.lstrip('+') != y.lstrip('+'):
                return False
        elif not _overlap(figure_interval(x), figure_interval(y), noise):
            return False
    return True


def figures_in(text: str) -> list[str]:
    """Return the figures of a printed text (numbers not inside words, ``nan``, ``< 1e-09`` …)."""
    return _split(text)[1]


def _split(s: str) -> tuple[list, list]:
    parts = _FIGURE.split(s)
    return [p.strip() for p in parts[::2]], parts[1::2]


def _overlap(ia: tuple, ib: tuple, noise: float) -> bool:
    if any(math.isnan(v) for v in ia + ib):
        return all(math.isnan(v) for v in ia + ib)
    if any(math.isinf(v) for v in ia + ib):
        return ia == ib
    (ca, ha), (cb, hb) = ((0.5 * (i[0] + i[1]), 0.5 * (i[1] - i[0])) for i in (ia, ib))
    reach = (ha + hb) * (1 + 1e-9) + noise * (abs(ca) + ha + abs(cb) + hb)   # 1e-9: the
    return abs(ca - cb) <= reach                     # half-units' own rounding (touching ends)
