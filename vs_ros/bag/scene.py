"""
The scenario behind a recorded run, rebuilt from the bag for plotting (no ROS).

``vs-ros run --record`` stores the scenario YAML in the bag's ``custom_data``
(:data:`~vs_ros.bag.topics.SCENARIO_KEY`).  :func:`scenario_of` reloads it
with the scenario loader, and :class:`RunScene` gives the plots what they
need from the core: the target model (drawn in 3D by kind, and projected at
the desired pose for the desired image of every target kind), the camera,
the loop mode (lockstep → iteration axis), and a renderer for the initial
and final images when the bag holds no frames.

Everything here is optional: a bag without the scenario (e.g. from
``ros2 bag record``) is still plotted, from its topics alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import tempfile
from typing import Any

import numpy as np

from . import topics as T


def scenario_of(custom: dict[str, str]) -> dict | None:
    """Return the validated scenario parameters stored in a bag, or None."""
    text = custom.get(T.SCENARIO_KEY)
    if not text:
        return None
    from ..core.scenarios.schema import load_scenario
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / (custom.get(T.SCENARIO_NAME_KEY) or 'scenario.yaml')
        p.write_text(text)
        return load_scenario(p)


@dataclass
class RunScene:
    """Target, camera, desired pose and loop mode of a recorded scenario."""

    params: dict
    target: Any
    camera: Any
    cTo_desired: np.ndarray
    mode: str          # 'lockstep' | 'realtime'
    law: str

    @classmethod
    def from_custom(cls, custom: dict[str, str]) -> 'RunScene | None':
        """Build from a bag's ``custom_data``; None when it carries no scenario."""
        params = scenario_of(custom)
        if params is None:
            return None
        from ..core.stages.simulation import camera_from_params, pose_param
        from ..core.kinds import make_target
        sim = params['sim_robot']
        ctl = params['controller']
        return cls(params, make_target(ctl), camera_from_params(sim),
                   pose_param(ctl['desired_pose']), str(sim.get('mode', 'realtime')),
                   str(ctl.get('law', '')))

    def desired_shapes(self):
        """Project the target at the desired pose (:mod:`vs_ros.core.vision.target_outline`)."""
        from ..core.kinds import target_shapes
        return target_shapes(self.target, self.camera, self.cTo_desired)

    def render(self, oTc: np.ndarray) -> np.ndarray:
        """Render the simulated camera's image with the camera at ``oTc``."""
        from ..core.stages.simulation import SimulationStage
        sim = SimulationStage.from_params(self.params['sim_robot'])
        if not hasattr(sim.robot, 'reset'):
            raise ValueError('rendering at a recorded pose needs a free-flying camera')
        sim.robot.reset(np.asarray(oTc, dtype=float))
        return sim.render()


def machine_line() -> str:
    """Platform, CPU model × cores, Python and load average of this machine (one line)."""
    import os
    import platform
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo') as f:
            cpu = next((ln.split(':', 1)[1].strip() for ln in f
                        if ln.startswith('model name')), cpu)
    except OSError:
        pass
    try:
        load = ' '.join(f'{x:.2f}' for x in os.getloadavg())
    except OSError:
        load = 'n/a'
    return (f'{platform.platform()} | {cpu} x{os.cpu_count()} | python '
            f'{platform.python_version()} | load average {load}')


def run_metadata(config) -> dict[str, str]:
    """``custom_data`` entries describing a run of the scenario file ``config``."""
    p = Path(config)
    return {T.SCENARIO_NAME_KEY: p.name, T.SCENARIO_KEY: p.read_text(),
            T.MACHINE_KEY: machine_line()}
