"""
``video_camera`` node: a recorded video or a folder of frames played as the camera.

A thin shell around :class:`vs_ros.core.stages.playback.Playback` (what ROS's
``image_publisher`` does).  Publishes ``camera/image_raw`` (``mono8`` for
grey frames and grey videos, ``mono16`` for 16-bit grey frames, ``bgr8`` for
colour; ``encoding`` forces one) and ``camera/camera_info`` (from
``camera_info_file``, a ``camera_calibration`` YAML, else the stated
default pinhole: ``fu = fv =`` the image width, principal point at the
centre), both with sensor-data QoS, one stamp (the node's clock when the
frame is sent) and ``frames.camera`` as frame id, at ``rate_hz`` (0: the
video's own rate; a folder: 10 Hz).  With ``loop`` the recording starts
again after its last frame; without, the node logs how many frames it sent
and exits (status 0).  A frame that cannot be read (another size, a
corrupt file) stops it with one error line (status 1).  ``rate_hz`` and
``loop`` can be changed while it runs.

With ``wait_for_subscribers`` = n > 0 no frame is sent until both topics
have n matched subscriptions (the extractor then sees the first frame).

Run it instead of ``sim_robot``, with ``feature_extractor``,
``spherical_features`` and a ``controller`` in ``dry_run``, to try the
tracking, the overlay and the servo on real footage before a robot moves
(``vs-ros camera VIDEO`` starts it from the command line).
"""

from __future__ import annotations

from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image

from .runtime import main_for, TOPIC_CAMERA_INFO, TOPIC_IMAGE
from ..core.params import ParameterError
from ..core.scenarios.schema import node_schema
from ..core.stages.playback import Playback
from ..ros.conversions import numpy_to_image
from ..ros.params import DeclaredParameters
from ..ros.qos import SENSOR


def camera_info_msg(fields: dict, frame_id: str) -> CameraInfo:
    """Return a ``CameraInfo`` of ``fields`` (width, height, distortion_model, d, k, r, p)."""
    msg = CameraInfo()
    msg.header.frame_id = frame_id
    msg.width, msg.height = int(fields['width']), int(fields['height'])
    msg.distortion_model = str(fields['distortion_model'])
    msg.d = [float(v) for v in fields['d']]
    msg.k = [float(v) for v in fields['k']]
    msg.r = [float(v) for v in fields['r']]
    msg.p = [float(v) for v in fields['p']]
    return msg


class VideoCameraNode(Node):
    """Publishes the frames of a recording as ``camera/image_raw`` + ``camera/camera_info``."""

    def __init__(self, **kwargs):
        super().__init__('video_camera', **kwargs)
        self.params = DeclaredParameters(self, node_schema('video_camera'),
                                         on_change=self._on_params)
        p = self.params
        if not p['source']:
            raise ParameterError('video_camera: set source (a video file, a folder of frames, '
                                 'a glob or a numbered pattern)')
        try:
            self.playback = Playback(p['source'], rate_hz=p['rate_hz'], loop=p['loop'],
                                     camera_info_file=p['camera_info_file'],
                                     encoding=p['encoding'])
        except ValueError as exc:          # FrameSourceError, CalibrationFileError, size
            raise ParameterError(f'video_camera: {exc}') from None
        self.frame_id = p['frames.camera']
        self.camera_info = camera_info_msg(self.playback.camera_info, self.frame_id)
        self.pub_image = self.create_publisher(Image, TOPIC_IMAGE, SENSOR)
        self.pub_info = self.create_publisher(CameraInfo, TOPIC_CAMERA_INFO, SENSOR)
        #: None while running; then 0 (end of the recording) or 1 (a frame could not be read)
        self.exit_status: int | None = None
        self.frames = 0
        self._timer = self.create_timer(1.0 / self.playback.rate_hz, self._on_timer)
        self.get_logger().info(f'video_camera ready: {self.playback.describe()}')

    def _on_params(self, changed: dict) -> None:
        if 'loop' in changed:
            self.playback.loop = bool(changed['loop'])
        if 'rate_hz' in changed:
            self.playback.set_rate(changed['rate_hz'])
            self._timer.cancel()
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / self.playback.rate_hz, self._on_timer)
            self.get_logger().info(f'publishing at {self.playback.rate_hz:g} Hz')

    def _listened_to(self) -> bool:
        need = self.params['wait_for_subscribers']
        if self.frames or need <= 0:
            return True
        return (self.pub_image.get_subscription_count() >= need
                and self.pub_info.get_subscription_count() >= need)

    def _on_timer(self) -> None:
        if self.exit_status is not None or not self._listened_to():
            return
        try:
            nxt = self.playback.next_frame()
        except ValueError as exc:
            self.get_logger().error(f'video_camera: {exc}; stopping')
            self._finish(1)
            return
        if nxt is None:
            self.get_logger().info(f'end of {self.playback.source.description}: '
                                   f'{self.frames} frames published')
            self._finish(0)
            return
        _, pixels = nxt
        msg = numpy_to_image(pixels, self.playback.encoding)
        stamp = self.get_clock().now().to_msg()
        msg.header.stamp = stamp
        msg.header.frame_id = self.frame_id
        self.camera_info.header.stamp = stamp
        # the image first: the extractor pairs it with the camera_info of its stamp
        self.pub_image.publish(msg)
        self.pub_info.publish(self.camera_info)
        self.frames += 1

    def _finish(self, status: int) -> None:
        """Stop publishing and end the spin (the process exits with ``status``)."""
        self.exit_status = status
        self._timer.cancel()
        self.playback.close()
        self.context.try_shutdown()

    def on_shutdown(self) -> None:
        """Release the recording (called by :func:`~vs_ros.nodes.runtime.main_for`)."""
        self.playback.close()


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros video_camera``: 0 at the end, 1 on a bad frame."""
    made: list[VideoCameraNode] = []

    def factory() -> VideoCameraNode:
        made.append(VideoCameraNode())
        return made[-1]
    rc = main_for(factory, args=args)
    if rc == 0 and made and made[0].exit_status:
        return made[0].exit_status
    return rc


if __name__ == '__main__':
    raise SystemExit(main())
