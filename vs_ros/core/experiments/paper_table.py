"""
The paper's four-point experiment as a table: scenario × law × feature family.

``python -m vs_ros.core.experiments.paper_table`` prints a Markdown table.  Laws:
``J_i⁺`` (current), ``J⁺`` (desired), mean (thesis 1.27), the paper's J⊕ in both
parameterisations, and our designs (multi-scale J⊕, J⊕ then ``J_i⁺``).
"""

from __future__ import annotations

import argparse
from typing import Iterable

import numpy as np

from .closed_loop import InteractionLaw, LearnedParamsLaw, LearnedTwistLaw, run_controller
from .designed_laws import MultiScaleParamsLaw, MultiScaleTwistLaw, SwitchingLaw
from .four_points import (camera_points, desired_pose, FEATURES, initial_params, PAPER_GAIN,
                          SCENARIOS, square_points)
from ..control.monitor import MonitorConfig
from ..learning.jplus import learn_pose_inverse
from ..learning.multiscale import learn_multiscale
from ..learning.pose_params import pose_from_params
from ..loop.engine import Result
from ..report_format import figure as _fmt   # 3 significant digits, dust below a floor


def build_laws(feature, n_samples: int = 1000, seed: int = 0, gain: float = PAPER_GAIN,
               convention: str = 'paper') -> list:
    """All the compared controllers for one feature family (J⊕ learned here)."""
    oP = square_points()
    cTs = desired_pose()
    s_star = feature.value(camera_points(cTs, oP))
    Z_star = np.full(len(oP), cTs[2, 3])

    def fn(cTo):
        return feature.value(camera_points(cTo, oP))

    common = {'difference': feature.error, 'n_samples': n_samples, 'seed': seed,
              'convention': convention}
    j_twist = learn_pose_inverse(fn, cTs, parameterisation='twist', **common)
    j_params = learn_pose_inverse(fn, cTs, parameterisation='pose_params', **common)
    b_twist = learn_multiscale(fn, cTs, parameterisation='twist', **common)
    b_params = learn_multiscale(fn, cTs, parameterisation='pose_params', **common)
    switch = 0.1 * float(np.linalg.norm(s_star))
    return [
        InteractionLaw(feature, s_star, Z_star, 'current', gain),
        InteractionLaw(feature, s_star, Z_star, 'desired', gain),
        InteractionLaw(feature, s_star, Z_star, 'mean', gain),
        LearnedTwistLaw(j_twist, gain),
        LearnedParamsLaw(j_params, gain, convention),
        MultiScaleTwistLaw(b_twist, gain),
        MultiScaleParamsLaw(b_params, gain, convention),
        SwitchingLaw(LearnedTwistLaw(j_twist, gain),
                     InteractionLaw(feature, s_star, Z_star, 'current', gain), switch,
                     name='J+learned (twist) -> J_i+'),
    ]


def run_table(features: Iterable[str] = ('pixel', 'cylindrical'),
              scenarios: Iterable[str] = tuple(SCENARIOS), n_samples: int = 1000,
              max_iterations: int = 25000, seed: int = 0,
              convention: str = 'paper') -> list[tuple[str, str, Result]]:
    """Run every law from every scenario; returns ``(feature, scenario, result)`` rows."""
    monitor = MonitorConfig(tolerance=1e-4, max_iterations=max_iterations,
                            divergence_factor=1e3, min_depth=1e-3, max_depth=1e3)
    oP = square_points()
    cTs = desired_pose()
    rows = []
    for fname in features:
        feature = FEATURES[fname]()
        laws = build_laws(feature, n_samples, seed, convention=convention)
        for sc in scenarios:
            c0 = pose_from_params(initial_params(sc), convention)
            for law in laws:
                rows.append((fname, sc, run_controller(law, feature, oP, cTs, c0, monitor)))
    return rows


def format_table(rows) -> str:
    """Markdown table of :func:`run_table` rows."""
    head = ('| features | start | law | outcome | iterations | final t err (m) | '
            'final R err (°) | path (m) | max depth excursion (m) | min plane dist (m) |')
    lines = [head, '|' + '---|' * 10]
    for fname, sc, r in rows:
        lines.append(f'| {fname} | {sc} | {r.law} | {r.status.value} | {r.iterations} | '
                     f'{_fmt(r.translation_error)} | {_fmt(r.rotation_error_deg)} | '
                     f'{_fmt(r.path_length)} | {_fmt(r.max_excursion)} | '
                     f'{_fmt(r.min_distance)} |')
    return '\n'.join(lines)


def main(argv=None) -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument('--samples', type=int, default=1000)
    ap.add_argument('--max-iterations', type=int, default=25000)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--convention', default='paper', choices=('paper', 'digest'))
    a = ap.parse_args(argv)
    print(format_table(run_table(n_samples=a.samples, max_iterations=a.max_iterations,
                                 seed=a.seed, convention=a.convention)))


if __name__ == '__main__':
    main()
