"""
``feature_extractor`` node: image → tracked measurements (:mod:`core.stages.extraction`).

Subscribes ``camera/image_raw`` and ``camera/camera_info`` (sensor-data QoS);
publishes ``measurements`` (JointState: ``p{i}.u``/``p{i}.v`` in pixels, NaN
when lost; ``velocity`` = quality, 0 when lost) with the image's header.  A
malformed image (unknown encoding, bad ``step``, empty) is logged once per
cause and answered with a lost measurement, so the controller stops.

With ``tracker.command_dt`` ≠ 0 it also subscribes ``cmd_twist``: the command
stamped with the previous image's stamp (the one the camera applied between
the two frames; the newest one for plain ``Twist``) centres each dot's
tracking gate on its predicted position (issue 15, docs/LARGE_ROTATION.md).

``~/overlay`` (rgb8, :mod:`vs_ros.ros.overlay`): the image with the
detections, the target projected at ``desired_pose``, trails and the
controller's ``status``, at most ``overlay.rate_hz`` per second of image
time while subscribed; off (nothing drawn, ``status`` not subscribed) at 0.
"""

from __future__ import annotations

from collections import OrderedDict
import time

from geometry_msgs.msg import Twist, TwistStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState

from .runtime import (main_for, OptionalSubscription, TOPIC_CAMERA_INFO, TOPIC_CMD, TOPIC_IMAGE,
                      TOPIC_MEASUREMENTS, WarnOnce)
from ..core.cameras.camera_info import (from_camera_info_fields, pinhole_distortion,
                                        undistort_pixels)
from ..core.kinds import make_target, target_shapes
from ..core.scenarios.schema import node_schema
from ..core.scenarios.typed import ExtractionConfig, TargetConfig
from ..core.stages.extraction import (configure_extraction, extractor_kind, lost_measurement,
                                      make_extraction)
from ..core.stages.simulation import pose_param
from ..core.vision import assignment
from ..core.vision.image_input import as_gray
from ..core.vision.measurement import Measurement
from ..core.vision.target_outline import distorted
from ..ros.camera_info import camera_info_from_model, model_from_camera_info  # noqa: F401
from ..ros.compressed import compressed_to_gray, StampSync
from ..ros.conversions import features_to_msg, image_to_numpy, msg_to_twist, stamp_to_sec
from ..ros.overlay import colour_view, OverlayPublisher
from ..ros.params import DeclaredParameters
from ..ros.qos import LATEST_SENSOR, RELIABLE, RELIABLE_OUT, SENSOR


#: images without any CameraInfo for this long (s) are worth a warning
NO_INFO_WARNING = 2.0


class FeatureExtractorNode(Node):
    """Thin ROS shell around :class:`ExtractionStage`."""

    def __init__(self, **kwargs):
        super().__init__('feature_extractor', **kwargs)
        self.params = DeclaredParameters(self, node_schema('feature_extractor'),
                                         on_change=self._on_params)
        # the typed parts of stage 1 (validated once; live updates re-parse them)
        self.target = make_target(TargetConfig.from_params(self.params.values))
        self.extraction = ExtractionConfig.from_params(self.params.values)
        self.kind = extractor_kind(self.extraction.extractor, self.target.kind)
        assignment.warm_up()    # the trackers' Hungarian solver: at start, not at a frame
        self.stage = None
        self._camera_info_key = None
        self._warn_once = WarnOnce(self.get_logger())
        self.pub = self.create_publisher(JointState, TOPIC_MEASUREMENTS, RELIABLE_OUT)
        # real cameras (docs/REAL_ROBOT.md): compressed transport, CameraInfo paired by stamp,
        # plumb_bob distortion removed from the measurements (not the image), and the
        # CameraInfo of the measurements (d = 0) on measurements/camera_info
        self.sync = StampSync(self.params['image.sync_tolerance'])
        self._info_seen = False
        self._last_stamp = None           # (sec, nanosec) of the last image answered
        self._pending = None              # the newest image that came before any CameraInfo
        self._first_unpaired = None       # monotonic time of the first image without one
        self._distortion = None           # (K, d) of a distorted pinhole
        self._meas_info = None
        self.pub_info = self.create_publisher(CameraInfo, TOPIC_MEASUREMENTS + '/camera_info',
                                              SENSOR)
        if self.params['image.transport'] == 'compressed':
            self.create_subscription(CompressedImage, TOPIC_IMAGE + '/compressed',
                                     self._receive, LATEST_SENSOR)
        else:
            self.create_subscription(Image, TOPIC_IMAGE, self._receive, LATEST_SENSOR)
        self.create_subscription(CameraInfo, TOPIC_CAMERA_INFO, self._on_info_msg, SENSOR)
        # ~/overlay: what the servo sees (off while overlay.rate_hz = 0)
        self.overlay = OverlayPublisher(self, self.params['overlay.rate_hz'],
                                        self.params['overlay.trail_length'])
        self._camera = None
        # the controller's commands, by stamp, for the tracker's motion prediction
        self._cmds: OrderedDict = OrderedDict()
        self._prev_stamp = None
        self._cmd_logged = False
        # cmd_twist only while the gates follow it (tracker.command_dt ≠ 0)
        self._sub_cmd = OptionalSubscription(
            self, TwistStamped if self.params['cmd_type'] == 'twist_stamped' else Twist,
            TOPIC_CMD, self._on_cmd, RELIABLE, on_drop=self._cmds.clear)
        self._sub_cmd.want(self.params['tracker.command_dt'] != 0)

    def _on_cmd(self, msg) -> None:
        tw = msg_to_twist(msg)
        if not np.isfinite(tw).all():
            return
        key = stamp_to_sec(msg.header.stamp) if isinstance(msg, TwistStamped) else None
        self._cmds[key] = tw
        self._cmds.move_to_end(key)
        while len(self._cmds) > 20:
            self._cmds.popitem(last=False)

    def _command_for(self, stamp: float):
        """Feed the stage the command applied since the previous image (if known)."""
        cdt = self.params['tracker.command_dt']
        prev, self._prev_stamp = self._prev_stamp, stamp
        if cdt == 0 or prev is None or not hasattr(self.stage, 'command'):
            return
        tw = self._cmds.get(prev, self._cmds.get(None))
        self._cmds.pop(None, None)
        if tw is None:
            return
        dt = cdt if cdt > 0 else stamp - prev
        if dt > 0:
            self.stage.command(tw, dt)
            if not self._cmd_logged:
                self._cmd_logged = True
                self.get_logger().info('tracking gates follow the commands on cmd_twist '
                                       f'(each held {dt:g} s)')

    def _on_params(self, changed: dict) -> None:
        if {'overlay.rate_hz', 'overlay.trail_length'} & set(changed):
            self.overlay.configure(self.params['overlay.rate_hz'],
                                   self.params['overlay.trail_length'])
        if 'tracker.command_dt' in changed:
            self._sub_cmd.want(self.params['tracker.command_dt'] != 0)
        if 'overlay.goal' in changed:
            self.overlay.feed.set_desired(self._desired_shapes(self._camera))
        self.extraction = ExtractionConfig.from_params(self.params.values)
        if self.stage is not None:
            configure_extraction(self.stage, self.target, self.extraction)

    def _on_camera_info(self, msg: CameraInfo) -> None:
        key = (msg.width, msg.height, msg.distortion_model, tuple(msg.d), tuple(msg.k))
        if key == self._camera_info_key:
            return
        try:
            camera = from_camera_info_fields(msg.width, msg.height, msg.distortion_model,
                                             list(msg.d), list(msg.k), list(msg.p),
                                             undistort_points=True)
            dist = pinhole_distortion(msg.distortion_model, list(msg.d))
            self.stage = make_extraction(self.extraction, self.target, camera,
                                         pose_param(self.params['desired_pose']))
        except ValueError as exc:
            self._warn_once('ci:' + str(exc)[:40], f'rejected camera_info: {exc}')
            return
        self._distortion = None if dist is None else (list(msg.k), dist)
        self._camera = camera
        self.overlay.feed.set_desired(self._desired_shapes(camera))
        self._meas_info = camera_info_from_model(camera, msg.header.frame_id)
        self._camera_info_key = key
        self.get_logger().info(f'camera_info received; {self.kind} extractor ready')

    def _desired_shapes(self, camera):
        """Return the goal drawn on the overlay: the target projected at the desired pose."""
        if camera is None or self.params['overlay.goal'] == 'none':
            return None
        try:
            shapes = target_shapes(self.target, camera, pose_param(self.params['desired_pose']))
        except ValueError as exc:
            self._warn_once('ov:' + str(exc)[:40], f'overlay: no goal drawn: {exc}')
            return None
        return shapes if self._distortion is None else distorted(shapes, *self._distortion)

    def _lost(self) -> Measurement:
        return lost_measurement(self.target)

    def _on_info_msg(self, msg: CameraInfo) -> None:
        self._info_seen = True
        pairs = self.sync.add_info(msg)
        pending, self._pending = self._pending, None
        if pending is not None and self.sync.tolerance < 0:
            pairs.append((pending, msg))   # no stamp pairing: the first info serves it
        for image, info in pairs:
            self._on_camera_info(info)
            self._on_image(image)

    def _receive(self, msg) -> None:
        """Image or CompressedImage: processed once the CameraInfo of its stamp is known."""
        pairs = self.sync.add_image(msg)
        if not self._info_seen:
            # a camera driver publishes the image just before its CameraInfo: keep it (the
            # sync keeps stamped ones) and answer it when the info comes; say so only when
            # no CameraInfo arrives at all
            self._pending = msg
            now = time.monotonic()
            self._first_unpaired = self._first_unpaired or now
            if now - self._first_unpaired > NO_INFO_WARNING:
                self._warn_once('noinfo', f'images but no camera_info for '
                                f'{NO_INFO_WARNING:g} s: no measurements published')
            return
        for image, info in pairs:
            self._on_camera_info(info)
            self._on_image(image)

    def _undistort(self, meas: Measurement) -> Measurement:
        """Distorted-pinhole pixels of the ``*.u``/``*.v`` entries → ideal pixels of K."""
        if self._distortion is None:
            return meas
        labels = list(meas.labels)
        iu = [i for i, lbl in enumerate(labels) if lbl.endswith('.u')
              and lbl[:-2] + '.v' in labels]
        if self.kind not in ('dots', 'tags'):
            self._warn_once('dist:kind', f'{self.kind}: only point marks are undistorted')
        if not iu:
            return meas
        iv = [labels.index(labels[i][:-2] + '.v') for i in iu]
        values = np.array(meas.values, dtype=float)
        uv = undistort_pixels(np.stack([values[iu], values[iv]], axis=1), *self._distortion)
        values[iu], values[iv] = uv[:, 0], uv[:, 1]
        return Measurement(meas.labels, values, meas.quality)

    def _on_image(self, msg) -> None:
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if key == self._last_stamp:
            return      # the same frame re-sent (a lockstep simulator): already answered
        self._last_stamp = key
        meas = raw = gray = view = None
        if self.stage is None:
            self._warn_once('noinfo', 'no valid camera_info: publishing lost measurements')
        else:
            try:
                if isinstance(msg, CompressedImage):
                    gray = compressed_to_gray(msg)
                else:
                    arr = image_to_numpy(msg)
                    gray = as_gray(arr, msg.encoding)
                    view = colour_view(arr, msg.encoding)
                self._command_for(stamp_to_sec(msg.header.stamp))
                raw = self.stage.process(gray)
                meas = self._undistort(raw)
            except ValueError as exc:
                self._warn_once('img:' + str(exc)[:40], f'image rejected: {exc}')
        if meas is None:
            meas = self._lost()
        out = features_to_msg(meas.labels, meas.values, velocity=meas.quality)
        out.header = msg.header
        self.pub.publish(out)
        # best-effort and volatile: nobody misses a message that nobody is subscribed to, so
        # the CameraInfo is built into a message only for a subscriber (a recorder, a real
        # camera's consumers); it is one more message per frame otherwise (issue 18)
        if self._meas_info is not None and self.pub_info.get_subscription_count():
            self._meas_info.header = msg.header
            self.pub_info.publish(self._meas_info)
        if gray is not None and self.overlay.active:
            self.overlay.frame(msg.header, gray if view is None else view, raw)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros feature_extractor``."""
    return main_for(FeatureExtractorNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
