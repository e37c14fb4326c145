"""
Feature loss seen by the real extraction chain: the test node is the camera.

feature_extractor → spherical_features → controller run as processes; the
test publishes the rendered image of the 45° scenario, then faulty versions
of it — the target out of the field of view, half the image occluded, one
dot erased, two dots merged, dots cut by the border — and the nominal image
again.  The command answering a faulty frame (same stamp: within one control
period) must be a zero twist with a ``features_lost`` status and a reason;
the first nominal frame after it must move the robot again.  With no frame
at all the watchdog must command zero within ``feature_timeout``.
"""

import time

import numpy as np
import pytest

from rel_support import is_zero, record_case, stamp_key, status_at, status_of
from test_rel_malformed_input import CameraRig

from vs_ros.core.vision.dots import detect_dots
from vs_ros.ros.conversions import numpy_to_image

pytestmark = pytest.mark.dds


@pytest.fixture(scope='module')
def rig(tmp_path_factory):
    from diagnostic_msgs.msg import DiagnosticArray
    from vs_ros.ros.qos import RELIABLE
    r = CameraRig(tmp_path_factory.mktemp('loss'), feature_timeout=0.5)
    r.probe.subscribe(DiagnosticArray, 'status', RELIABLE)
    # subscribed after the controller started: hear its status before any test relies on it
    assert r.probe.wait_heard('status'), r.nodes.log('controller')[-2000:]
    for _ in range(20):
        r.frame()
        if r.probe.wait_for(lambda p: p.messages('status'), 2.0):
            break
    else:
        raise AssertionError('no controller status heard: ' + r.nodes.log('controller')[-2000:])
    yield r
    r.close()


def _gray(rig):
    img = rig.image
    return np.frombuffer(bytes(img.data), np.uint8).reshape(img.height, img.width).copy()


def _dots(gray):
    det = detect_dots(gray)
    order = np.argsort(det.areas)          # smallest first: index -1 is the mark
    return det.centroids[order]


def _erase(gray, c, r=9):
    u, v = int(round(c[0])), int(round(c[1]))
    gray[max(v - r, 0):v + r + 1, max(u - r, 0):u + r + 1] = 0


def faults(gray):
    """Return {fault name: faulty mono8 image}."""
    dots = _dots(gray)
    out = {'out of the field of view': np.zeros_like(gray)}
    occ = gray.copy()
    occ[:, : gray.shape[1] // 2] = 0
    out['half occluded'] = occ
    one = gray.copy()
    _erase(one, dots[0])
    out['one dot disappears'] = one
    merged = gray.copy()
    a, b = dots[0], dots[1]
    patch = gray[int(a[1]) - 6:int(a[1]) + 7, int(a[0]) - 6:int(a[0]) + 7].copy()
    _erase(merged, a)
    ub, vb = int(b[0]) + 4, int(b[1]) + 3    # dot a pasted overlapping dot b
    region = merged[vb - 6:vb + 7, ub - 6:ub + 7]
    np.maximum(region, patch, out=region)
    out['two dots merge'] = merged
    shifted = np.zeros_like(gray)
    shift = int(gray.shape[1] - min(d[0] for d in dots) - 3)  # leftmost dot at the border
    shifted[:, shift:] = gray[:, : gray.shape[1] - shift]
    out['dots cut by the image border'] = shifted
    return out


def _status(rig, stamp):
    return status_at(rig.probe, stamp)


def test_lost_features_stop_within_one_control_period_and_resume(rig):
    gray = _gray(rig)
    for _ in range(20):        # until the latched desired features reached the controller
        stamp, meas, twist = rig.frame()
        if not is_zero(twist):
            break
    assert not is_zero(twist), 'the nominal frame does not move the robot'
    rows = []
    for name, img in faults(gray).items():
        msg = numpy_to_image(img, 'mono8')
        t_pub = time.monotonic()
        stamp, meas, twist = rig.frame(image=msg)
        latency = next(t for t, m in rig.probe.messages('cmd_twist')
                       if stamp_key(m.header.stamp) == stamp_key(stamp)) - t_pub
        assert is_zero(twist), f'{name}: a twist was computed from lost features'
        assert rig.probe.wait_for(lambda p: _status(rig, stamp), 5.0)
        st = _status(rig, stamp)
        assert st['status'] == 'features_lost' and st['message'] and st['level'] == 1, st
        # resume: the nominal image again (the tracker re-acquires the dots)
        for _ in range(5):
            stamp2, _, twist2 = rig.frame()
            if not is_zero(twist2):
                break
        assert not is_zero(twist2), f'{name}: the loop does not resume'
        assert rig.probe.wait_for(lambda p: _status(rig, stamp2), 5.0)
        assert _status(rig, stamp2)['status'] in ('running', 'converged')
        rows.append(f'{name}: zero twist {latency * 1e3:.0f} ms after the frame '
                    f'("{st["message"]}"), resumes')
    record_case('feature loss (out of view, occlusion, dot disappears, merge, border)',
                'zero twist for the faulty frame (one control period), status reason, resume',
                '; '.join(rows))


def test_no_frames_at_all_gives_zero_within_the_timeout(rig):
    stamp, _, twist = rig.frame()
    assert not is_zero(twist)
    t_last = time.monotonic()
    assert rig.probe.wait_for(lambda p: any(t > t_last and is_zero(m) for t, m in
                                            p.messages('cmd_twist')), 10.0)
    dt = next(t for t, m in rig.probe.messages('cmd_twist') if t > t_last and is_zero(m)) \
        - t_last
    assert dt <= 0.5 + 1.5, dt

    def stale(p):
        return [status_of(m) for t, m in p.messages('status') if t > t_last and m.status
                and 'no valid features' in m.status[0].message]
    assert rig.probe.wait_for(stale, 5.0), 'no status saying why'
    st = stale(rig.probe)[0]
    record_case('feature stream stops (no frame)', 'watchdog zero twist after feature_timeout',
                f'zero twist {dt:.2f} s after the last frame ("{st["message"]}")')
