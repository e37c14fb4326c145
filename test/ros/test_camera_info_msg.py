"""Round trip through a real ``sensor_msgs/CameraInfo`` message (no DDS needed)."""

import numpy as np
import pytest

pytest.importorskip('sensor_msgs')

from vs_ros.core.cameras.base import Intrinsics  # noqa: E402
from vs_ros.core.cameras.fisheye import FisheyeCamera  # noqa: E402
from vs_ros.core.cameras.perspective import PerspectiveCamera  # noqa: E402
from vs_ros.core.cameras.unified import UnifiedCamera  # noqa: E402
from vs_ros.ros.camera_info import camera_info_from_model, model_from_camera_info  # noqa: E402

INTR = Intrinsics(410.0, 380.0, 321.5, 243.0, 640, 480)
CAMS = [PerspectiveCamera(INTR), UnifiedCamera(INTR, 0.8, 1.6, 20.0),
        UnifiedCamera(INTR, 1.0), FisheyeCamera(INTR, (1.0, -0.03, 0.001)),
        FisheyeCamera(INTR, (0.7,), max_angle=1.7)]


@pytest.mark.parametrize('cam', CAMS, ids=lambda c: type(c).__name__)
def test_message_round_trip(cam):
    from sensor_msgs.msg import CameraInfo
    msg = camera_info_from_model(cam, frame_id='camera_optical')
    assert isinstance(msg, CameraInfo)
    assert msg.header.frame_id == 'camera_optical'
    assert (msg.width, msg.height) == (640, 480)
    again = model_from_camera_info(msg)
    assert type(again) is type(cam)
    P = np.array([[0.1, -0.2, 1.0], [0.5, 0.3, 0.8], [-0.4, 0.1, 2.0]])
    np.testing.assert_allclose(again.project(P), cam.project(P), rtol=1e-12)


def test_distorted_pinhole_message_is_rejected():
    from sensor_msgs.msg import CameraInfo
    msg = camera_info_from_model(PerspectiveCamera(INTR))
    msg.d = [0.1, 0.0, 0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match='use_projection'):
        model_from_camera_info(msg)
    assert isinstance(model_from_camera_info(msg, use_projection=True), PerspectiveCamera)
    assert isinstance(CameraInfo(), CameraInfo)
