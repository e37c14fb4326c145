"""
The start set of the large-rotation study (issue 15): rolls about the axis and random starts.

Every start is an initial ``cTo`` given relative to the desired one ``cTo*``
(the target ``t*`` ahead, fronto-parallel):

* **roll** starts — ``cTo = (t*, R_z(γ))``: the target rolled by ``γ`` about the
  optical axis, ``γ`` = 0°, 10°, …, 180° plus 165°, 175°, 179°, 181°; and around
  180° (γ = 179.5°, 179.75°, 180°, 180.25°, 180.5°) once with a 1 mm lateral
  offset and once with a 0.2° tilt — the band where a tie rule at ``θ = π`` decides;
* **random** starts — ``cTo = (t* + δ, R_z(γ) R_u(β))``: roll ``γ ∈ [0°, 180°]``,
  a tilt ``β ≤ 25°`` of the target about an axis ``u`` in its plane through its
  centre (a line parallel to the image plane), an offset ``δ`` uniform in a
  ±0.3 m cube; drawn until every point is imaged at least ``margin_px`` inside
  the image (a numpy ``default_rng(seed)``, so the set is fixed by its seed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.se3 import exp_so3, log_so3, make_pose, rotz

#: the issue's random-start ranges
MAX_TILT = np.deg2rad(25.0)
MAX_OFFSET = 0.3
NEAR_180 = (179.5, 179.75, 180.0, 180.25, 180.5)


@dataclass(frozen=True)
class Start:
    """One start: a name, the roll (deg) it is plotted against and the initial pose vector."""

    name: str
    roll_deg: float
    pose: tuple        # [tx, ty, tz, θux, θuy, θuz] of cTo (m, rad), as ``initial_pose``
    kind: str          # 'roll' or 'random'


def pose_vector(cTo: np.ndarray) -> tuple:
    """``[tx, ty, tz, θu]`` of a pose (the scenario's ``initial_pose`` format)."""
    return tuple(float(x) for x in np.concatenate([cTo[:3, 3], log_so3(cTo[:3, :3])]))


def start_pose(cTo_star: np.ndarray, roll: float, tilt: float = 0.0, tilt_axis: float = 0.0,
               offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    """``cTo = (t* + δ, R* R_z(γ) R_u(β))``, ``u = (cos α, sin α, 0)`` in the target plane."""
    u = np.array([np.cos(tilt_axis), np.sin(tilt_axis), 0.0])
    R = cTo_star[:3, :3] @ rotz(roll) @ exp_so3(tilt * u)
    return make_pose(R, cTo_star[:3, 3] + np.asarray(offset, dtype=float))


def roll_starts(cTo_star: np.ndarray, step_deg: float = 10.0) -> list[Start]:
    """Return the roll set of the module docstring."""
    rolls = sorted(set(np.arange(0.0, 180.0 + 1e-9, step_deg).round(6).tolist())
                   | {165.0, 175.0, 179.0, 181.0})
    out = [Start(f'roll {r:g}', r, pose_vector(start_pose(cTo_star, np.deg2rad(r))), 'roll')
           for r in rolls]
    for r in NEAR_180:
        out.append(Start(f'roll {r:g} +1mm', r, pose_vector(
            start_pose(cTo_star, np.deg2rad(r), offset=(1e-3, 0.0, 0.0))), 'roll'))
        out.append(Start(f'roll {r:g} tilt 0.2', r, pose_vector(
            start_pose(cTo_star, np.deg2rad(r), tilt=np.deg2rad(0.2))), 'roll'))
    return out


def random_starts(cTo_star: np.ndarray, points_o: np.ndarray, camera, n: int, seed: int = 0,
                  margin_px: float = 10.0, max_draws: int = 100000) -> list[Start]:
    """Return ``n`` random starts (module docstring), all points ``margin_px`` inside the image."""
    rng = np.random.default_rng(seed)
    W, H = camera.intrinsics.width, camera.intrinsics.height
    P_o = np.c_[np.asarray(points_o, dtype=float), np.ones(len(points_o))]
    out: list[Start] = []
    for _ in range(max_draws):
        if len(out) >= n:
            break
        roll = rng.uniform(0.0, np.pi)
        tilt = MAX_TILT * np.sqrt(rng.uniform())      # uniform over the tilt disc
        axis = rng.uniform(0.0, 2 * np.pi)
        offset = rng.uniform(-MAX_OFFSET, MAX_OFFSET, 3)
        cTo = start_pose(cTo_star, roll, tilt, axis, offset)
        P = (cTo @ P_o.T).T[:, :3]
        if not np.all(camera.sees(P)):
            continue
        uv = camera.project(P)
        if not (np.isfinite(uv).all() and (uv[:, 0] >= margin_px).all()
                and (uv[:, 0] <= W - 1 - margin_px).all() and (uv[:, 1] >= margin_px).all()
                and (uv[:, 1] <= H - 1 - margin_px).all()):
            continue
        out.append(Start(f'random {len(out)} (roll {np.rad2deg(roll):.1f}, tilt '
                         f'{np.rad2deg(tilt):.1f})', float(np.rad2deg(roll)), pose_vector(cTo),
                         'random'))
    if len(out) < n:
        raise ValueError(f'only {len(out)} of {n} random starts keep the target in view')
    return out
