"""
``feature_extractor`` node: image → tracked measurements (:mod:`core.pipeline.extraction`).

Subscribes ``camera/image_raw`` and ``camera/camera_info`` (sensor-data QoS);
publishes ``measurements`` (JointState: ``p{i}.u``/``p{i}.v`` in pixels, NaN
when lost; ``velocity`` = quality, 0 when lost) with the image's header.  A
malformed image (unknown encoding, bad ``step``, empty) is logged once per
cause and answered with a lost measurement, so the controller stops.
"""

from __future__ import annotations

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, Image, JointState

from .runtime import main_for, TOPIC_CAMERA_INFO, TOPIC_IMAGE, TOPIC_MEASUREMENTS
from ..core.pipeline.extraction import configure_extraction, extractor_kind, make_extraction
from ..core.pipeline.families import SPHERE_LABELS
from ..core.pipeline.measurement import Measurement
from ..core.pipeline.simulation import pose_param
from ..core.pipeline.targets import make_target
from ..core.scenarios.schema import node_schema
from ..core.vision.image_input import as_gray
from ..ros.camera_info import model_from_camera_info
from ..ros.conversions import features_to_msg, image_to_numpy
from ..ros.params import DeclaredParameters
from ..ros.qos import RELIABLE, SENSOR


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
        self._warned: set[str] = set()
        self.pub = self.create_publisher(JointState, TOPIC_MEASUREMENTS, RELIABLE)
        self.create_subscription(Image, TOPIC_IMAGE, self._on_image, SENSOR)
        self.create_subscription(CameraInfo, TOPIC_CAMERA_INFO, self._on_camera_info, SENSOR)

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)

    def _on_params(self, changed: dict) -> None:
        if self.stage is not None:
            configure_extraction(self.stage, self.params)

    def _on_camera_info(self, msg: CameraInfo) -> None:
        key = (msg.width, msg.height, msg.distortion_model, tuple(msg.d), tuple(msg.k))
        if key == self._camera_info_key:
            return
        try:
            camera = model_from_camera_info(msg)
            self.stage = make_extraction(self.params, self.target, camera,
                                         pose_param(self.params['desired_pose']))
        except ValueError as exc:
            self._warn_once('ci:' + str(exc)[:40], f'rejected camera_info: {exc}')
            return
        self._camera_info_key = key
        self.get_logger().info(f'camera_info received; {self.kind} extractor ready')

    def _lost(self) -> Measurement:
        n = self.target.n_points
        lost_points = Measurement.from_points(np.full((n, 2), np.nan), np.zeros(n, dtype=bool),
                                              prefix='mark' if self.kind == 'marked_sphere'
                                              else 'p')
        if self.kind == 'dots':
            return lost_points
        sphere = Measurement(SPHERE_LABELS, np.full(5, np.nan), np.zeros(5))
        return sphere + lost_points if self.kind == 'marked_sphere' else sphere

    def _on_image(self, msg: Image) -> None:
        meas = None
        if self.stage is None:
            self._warn_once('noinfo', 'image before camera_info: publishing lost measurements')
        else:
            try:
                gray = as_gray(image_to_numpy(msg), msg.encoding)
                meas = self.stage.process(gray)
            except ValueError as exc:
                self._warn_once('img:' + str(exc)[:40], f'image rejected: {exc}')
        if meas is None:
            meas = self._lost()
        out = features_to_msg(meas.labels, meas.values, velocity=meas.quality)
        out.header = msg.header
        self.pub.publish(out)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros feature_extractor``."""
    return main_for(FeatureExtractorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
