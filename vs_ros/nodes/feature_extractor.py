"""
``feature_extractor`` node: image → tracked measurements (:mod:`core.pipeline.extraction`).

Subscribes ``camera/image_raw`` and ``camera/camera_info`` (sensor-data QoS);
publishes ``measurements`` (JointState: ``p{i}.u``/``p{i}.v`` in pixels, NaN
when lost; ``velocity`` = quality, 0 when lost) with the image's header.  A
malformed image (unknown encoding, bad ``step``, empty) is logged once per
cause and answered with a lost measurement, so the controller stops.
"""

from __future__ import annotations

import time

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState

from .runtime import (main_for, TOPIC_CAMERA_INFO, TOPIC_IMAGE, TOPIC_MEASUREMENTS,
                      WarnOnce)
from ..core.cameras.camera_info import (from_camera_info_fields, pinhole_distortion,
                                        undistort_pixels)
from ..core.pipeline.extraction import (configure_extraction, extractor_kind, lost_measurement,
                                        make_extraction)
from ..core.pipeline.measurement import Measurement
from ..core.pipeline.simulation import pose_param
from ..core.pipeline.targets import make_target
from ..core.scenarios.schema import node_schema
from ..core.vision.image_input import as_gray
from ..ros.camera_info import camera_info_from_model, model_from_camera_info  # noqa: F401
from ..ros.compressed import compressed_to_gray, StampSync
from ..ros.conversions import features_to_msg, image_to_numpy
from ..ros.params import DeclaredParameters
from ..ros.qos import LATEST_SENSOR, RELIABLE_OUT, SENSOR


#: images without any CameraInfo for this long (s) are worth a warning
NO_INFO_WARNING = 2.0


class FeatureExtractorNode(Node):
    """Thin ROS shell around :class:`ExtractionStage`."""

    def __init__(self, **kwargs):
        super().__init__('feature_extractor', **kwargs)
        self.params = DeclaredParameters(self, node_schema('feature_extractor'),
                                         on_change=self._on_params)
        self.target = make_target(self.params)
        self.kind = extractor_kind(self.params['extractor'], self.target.kind)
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

    def _on_params(self, changed: dict) -> None:
        if self.stage is not None:
            configure_extraction(self.stage, self.params)

    def _on_camera_info(self, msg: CameraInfo) -> None:
        key = (msg.width, msg.height, msg.distortion_model, tuple(msg.d), tuple(msg.k))
        if key == self._camera_info_key:
            return
        try:
            camera = from_camera_info_fields(msg.width, msg.height, msg.distortion_model,
                                             list(msg.d), list(msg.k), list(msg.p),
                                             undistort_points=True)
            dist = pinhole_distortion(msg.distortion_model, list(msg.d))
            self.stage = make_extraction(self.params, self.target, camera,
                                         pose_param(self.params['desired_pose']))
        except ValueError as exc:
            self._warn_once('ci:' + str(exc)[:40], f'rejected camera_info: {exc}')
            return
        self._distortion = None if dist is None else (list(msg.k), dist)
        self._meas_info = camera_info_from_model(camera, msg.header.frame_id)
        self._camera_info_key = key
        self.get_logger().info(f'camera_info received; {self.kind} extractor ready')

    def _lost(self) -> Measurement:
        return lost_measurement(self.kind, self.target)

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
        if self.kind != 'dots':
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
        meas = None
        if self.stage is None:
            self._warn_once('noinfo', 'no valid camera_info: publishing lost measurements')
        else:
            try:
                if isinstance(msg, CompressedImage):
                    gray = compressed_to_gray(msg)
                else:
                    gray = as_gray(image_to_numpy(msg), msg.encoding)
                meas = self._undistort(self.stage.process(gray))
            except ValueError as exc:
                self._warn_once('img:' + str(exc)[:40], f'image rejected: {exc}')
        if meas is None:
            meas = self._lost()
        out = features_to_msg(meas.labels, meas.values, velocity=meas.quality)
        out.header = msg.header
        self.pub.publish(out)
        if self._meas_info is not None:
            self._meas_info.header = msg.header
            self.pub_info.publish(self._meas_info)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros feature_extractor``."""
    return main_for(FeatureExtractorNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
