"""
A synthetic servo run: the values of message ``i`` of each vs_ros topic (pure numpy).

Both the DDS tests (which publish them) and the offline tests (which write
them with rosbags) build their messages from these functions and compare
what comes back out of the bag against them.
"""

import numpy as np

NS_PER_S = 1_000_000_000
BASE_STAMP = 1_700_000_000 * NS_PER_S + 123_456_789
PERIOD_NS = 33_333_333
IMAGE_W, IMAGE_H = 64, 48
K = np.array([[500.0, 0.0, 32.0], [0.0, 480.0, 24.0], [0.0, 0.0, 1.0]])
D = np.array([0.01, -0.002, 0.0, 0.0, 0.0])
LABELS = tuple(f'{c}{j}' for j in range(4) for c in 'xy')
DESIRED = np.array([-0.05, -0.04, 0.05, -0.04, 0.05, 0.04, -0.05, 0.04])
OFFSET = np.array([0.02, 0.01, -0.01, 0.03, 0.015, -0.02, 0.01, 0.005])
MEAS_NAMES = tuple(f'p{j}.{c}' for j in range(4) for c in 'uv')
TARGET = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]


def stamp_ns(i: int) -> int:
    """Header stamp of iteration ``i``."""
    return BASE_STAMP + i * PERIOD_NS


def split(ns: int) -> tuple[int, int]:
    """Nanoseconds → (sec, nanosec)."""
    return ns // NS_PER_S, ns % NS_PER_S


def image(i: int) -> np.ndarray:
    """Return the mono8 frame of iteration ``i``."""
    return ((np.arange(IMAGE_W * IMAGE_H) * 7 + 3 * i) % 256).astype(np.uint8).reshape(
        IMAGE_H, IMAGE_W)


def features(i: int) -> np.ndarray:
    """Feature vector of iteration ``i``: converges to DESIRED."""
    return DESIRED + 0.9 ** i * OFFSET


def interaction(i: int) -> np.ndarray:
    """Return an (8, 6) matrix that differs per iteration."""
    return np.arange(48, dtype=float).reshape(8, 6) * 0.01 + i


def measurements(i: int) -> tuple[np.ndarray, np.ndarray]:
    """(values, quality) of iteration ``i``; point p3 is lost every 10th iteration (+5)."""
    s = features(i)
    uv = np.empty(8)
    uv[0::2] = K[0, 0] * s[0::2] + K[0, 2]
    uv[1::2] = K[1, 1] * s[1::2] + K[1, 2]
    q = np.ones(8)
    if i % 10 == 5:
        uv[6:] = np.nan
        q[6:] = 0.0
    return uv, q


def twist(i: int) -> np.ndarray:
    """Camera velocity of iteration ``i``."""
    return 0.001 * (i + 1) * np.array([1.0, -2.0, 3.0, -0.4, 0.5, -0.6])


def pose(i: int) -> tuple[np.ndarray, np.ndarray]:
    """(position, quaternion xyzw) of iteration ``i``."""
    a = 0.01 * i
    return (np.array([0.1 - 0.002 * i, -0.05 + 0.001 * i, -1.0 + 0.005 * i]),
            np.array([0.0, 0.0, np.sin(a / 2), np.cos(a / 2)]))


def status_values(i: int) -> dict[str, str]:
    """Return the status key/values of iteration ``i`` (as the controller publishes them)."""
    e = float(np.linalg.norm(features(i) - DESIRED))
    return {'status': 'running', 'converged': 'False', 'error_norm': repr(e),
            'condition_number': repr(10.0 + 0.5 * i), 'rank': '6', 'law': 'ibvs',
            'lambda': repr(0.5)}
