"""The node processes' thread limits: one OpenBLAS and one OpenCV thread unless the user chose."""

import os
import subprocess
import sys

import pytest

from vs_ros.nodes import apply_thread_limits, THREAD_LIMITS

_VARS = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'OPENCV_FOR_THREADS_NUM')


def test_limits_fill_only_what_the_user_left_unset():
    env = {}
    apply_thread_limits(env)
    assert env == {'OPENBLAS_NUM_THREADS': '1', 'OPENCV_FOR_THREADS_NUM': '1'}
    env = {'OMP_NUM_THREADS': '4', 'OPENCV_FOR_THREADS_NUM': '3'}
    apply_thread_limits(env)
    assert env == {'OMP_NUM_THREADS': '4', 'OPENCV_FOR_THREADS_NUM': '3'}
    env = {'OPENBLAS_NUM_THREADS': '2', 'OPENCV_FOR_THREADS_NUM': ''}
    apply_thread_limits(env)        # an empty value is not a choice
    assert env == {'OPENBLAS_NUM_THREADS': '2', 'OPENCV_FOR_THREADS_NUM': '1'}
    assert set(THREAD_LIMITS) == {'OPENBLAS_NUM_THREADS', 'OPENCV_FOR_THREADS_NUM'}


def _node_process_threads(_first: str = '', **user) -> tuple[int, str]:
    """Return the thread count of OpenCV and OPENBLAS_NUM_THREADS in a node module's process."""
    env = {k: v for k, v in os.environ.items() if k not in _VARS}
    env.update(user)
    code = (_first + 'import vs_ros.nodes.feature_extractor, cv2, os; '
            'print(cv2.getNumThreads(), os.environ.get("OPENBLAS_NUM_THREADS", "-"))')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                         text=True, timeout=120, check=True).stdout.split()
    return int(out[0]), out[1]


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason='OpenCV has one thread on one core')
def test_a_node_process_runs_one_opencv_thread_unless_the_user_sets_more():
    # the extractor's second OpenCV thread spent ~1.3 ms of CPU per VGA frame, for nothing
    assert _node_process_threads() == (1, '1')
    assert _node_process_threads(OPENCV_FOR_THREADS_NUM='2', OMP_NUM_THREADS='2') == (2, '-')
    # cv2 imported before the nodes: the limit still applies
    assert _node_process_threads(_first='import cv2; ') == (1, '1')
