"""RViz marker specs of a simulated arm."""

import numpy as np

from vs_ros.core.arm.markers import arm_markers, AT_LIMIT_RGBA, JOINT_RGBA
from vs_ros.core.arm.models import panda, ur5e
from vs_ros.core.arm.scenarios import HAND_EYE
from vs_ros.core.arm.simulated import SimulatedArm
from vs_ros.core.geometry.se3 import make_pose, rotx


def test_links_run_from_the_base_to_the_flange_in_the_world_frame():
    """Check: the strip starts at oTb's origin and ends at the flange, through every frame."""
    arm = ur5e()
    oTb = make_pose(rotx(0.4), [0.1, -0.2, 0.3])
    q = np.array([0.2, -1.5, 1.4, -1.2, -1.6, 0.3])
    sim = SimulatedArm(arm, q, eTc=HAND_EYE, oTb=oTb)
    links, joints = arm_markers(sim)
    assert links.type == 'LINE_STRIP' and len(links.points) == arm.n + 2
    assert np.allclose(links.points[0], oTb[:3, 3])
    assert np.allclose(links.points[-1], (oTb @ arm.fk(q))[:3, 3])
    assert joints.type == 'SPHERE_LIST' and len(joints.points) == arm.n


def test_a_joint_on_its_limit_is_drawn_red():
    """Check: the Panda's joint 4 driven onto its limit gets the at-limit colour."""
    arm = panda()
    sim = SimulatedArm(arm, (arm.q_min + arm.q_max) / 2, eTc=HAND_EYE)
    qd = np.zeros(7)
    qd[3] = 2.0
    sim.step(qd, 2.0)
    _, joints = arm_markers(sim)
    assert tuple(joints.colours[3]) == AT_LIMIT_RGBA
    assert all(tuple(c) == JOINT_RGBA for i, c in enumerate(joints.colours) if i != 3)
