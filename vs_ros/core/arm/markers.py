"""
RViz marker specs of an arm (pure: :class:`~..sim.markers.MarkerSpec`, no ROS).

One LINE_STRIP through the joint origins (base, each link frame, flange),
the joints as spheres — a joint sitting on a limit drawn red — and, for
eye-to-hand, the fixed camera's pose.  World frame: the target frame ``o`` of
the simulator (``oTb`` places the base).
"""

from __future__ import annotations

import numpy as np

from ..sim.markers import MarkerSpec

__all__ = ['arm_markers', 'LINK_RGBA', 'JOINT_RGBA', 'AT_LIMIT_RGBA']

LINK_RGBA = (0.85, 0.55, 0.1, 1.0)
JOINT_RGBA = (0.3, 0.3, 0.3, 1.0)
AT_LIMIT_RGBA = (1.0, 0.0, 0.0, 1.0)


def arm_markers(sim, link_width: float = 0.03) -> list[MarkerSpec]:
    """Return the link strip and the joint spheres of a :class:`~.simulated.SimulatedArm`."""
    F = sim.arm.frames(sim.q)
    oTb = sim.base_pose
    pts = (oTb[:3, :3] @ F[:, :3, 3].T).T + oTb[:3, 3]
    links = MarkerSpec('LINE_STRIP', 'arm_links', 0, np.eye(4), (link_width, 1.0, 1.0),
                       LINK_RGBA, pts)
    at = sim.at_limit
    joints_at = pts[1:-1] if sim.arm.convention == 'modified' else pts[:-2]
    colours = np.array([AT_LIMIT_RGBA if a else JOINT_RGBA for a in at])
    joints = MarkerSpec('SPHERE_LIST', 'arm_joints', 0, np.eye(4),
                        (1.6 * link_width,) * 3, JOINT_RGBA, joints_at, colours)
    return [links, joints]
