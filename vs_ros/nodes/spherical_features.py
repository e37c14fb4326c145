"""
``spherical_features`` node: measurements → control features.

A thin shell around :mod:`vs_ros.core.stages.control_features`.

Subscribes ``measurements`` (JointState from the extractor), the camera's
``camera/camera_info`` and, for ground-truth depth, ``camera/pose``.
Publishes ``features`` (JointState: ``name`` = labels, ``position`` = s,
``effort`` = L row-major k×6) with the image's header, and the latched
``features/desired`` (s*, L*) computed from the target model and the desired
pose.  A lost or malformed measurement is forwarded as lost features (NaN
values, no L), so the controller commands zero velocity.
"""

from __future__ import annotations

from collections import OrderedDict
import time

from geometry_msgs.msg import PoseStamped
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import CameraInfo, JointState

from .runtime import (main_for, OptionalSubscription, TOPIC_CAMERA_INFO, TOPIC_DESIRED,
                      TOPIC_FEATURES, TOPIC_MEASUREMENTS, TOPIC_POSE, WarnOnce)
from ..core.features.base import FeatureError
from ..core.geometry.se3 import pose_from_tu
from ..core.kinds import make_target
from ..core.scenarios.schema import node_schema
from ..core.scenarios.typed import FeaturesConfig
from ..core.stages.control_features import ControlFeatureStage
from ..core.vision.measurement import Measurement
from ..ros.camera_info import model_from_camera_info
from ..ros.conversions import features_to_msg, msg_to_features, msg_to_pose, stamp_to_sec
from ..ros.params import DeclaredParameters
from ..ros.qos import LATCHED, LATEST, RELIABLE, RELIABLE_OUT, SENSOR


#: measurements without any camera_info (or pose) for this long (s) are worth a warning
NO_INFO_WARNING = 2.0


class SphericalFeaturesNode(Node):
    """Thin ROS shell around :class:`ControlFeatureStage`."""

    def __init__(self, **kwargs):
        super().__init__('spherical_features', **kwargs)
        self.params = DeclaredParameters(self, node_schema('spherical_features'),
                                         on_change=self._on_params)
        p = self.params
        # built as the engine builds it (core/loop/scenario.py: build_stages)
        self.stage = ControlFeatureStage.from_params(p.values, make_target(p.values))
        self.camera = None
        self._camera_info_key = None
        self._poses: OrderedDict[float, np.ndarray] = OrderedDict()
        self._warn_once = WarnOnce(self.get_logger())
        self._first_measurement = None     # monotonic time of the first measurement
        self._out = JointState()           # the features message, filled every frame
        self.pub_features = self.create_publisher(JointState, TOPIC_FEATURES, RELIABLE_OUT)
        self.pub_desired = self.create_publisher(JointState, TOPIC_DESIRED, LATCHED)
        self.create_subscription(JointState, TOPIC_MEASUREMENTS, self._on_measurement, LATEST)
        self.create_subscription(CameraInfo, TOPIC_CAMERA_INFO, self._on_camera_info, SENSOR)
        # camera/pose only while L reads it (depth.source ground truth; a real camera has none)
        self._sub_pose = OptionalSubscription(self, PoseStamped, TOPIC_POSE, self._on_pose,
                                              RELIABLE, on_drop=self._poses.clear)
        self._on_params({})
        self._publish_desired()

    def _on_params(self, changed: dict) -> None:
        # the typed part, validated by the same specs as the declared parameters
        self.stage.configure_from(FeaturesConfig.from_params(self.params.values))
        self._sub_pose.want(self.stage.uses_pose())

    def _publish_desired(self) -> None:
        d = self.stage.desired(pose_from_tu(self.params['desired_pose'][:3],
                                            self.params['desired_pose'][3:]))
        # desired: velocity = 1 for angular components (the controller wraps their error)
        msg = features_to_msg(d.labels, d.s, velocity=d.angular.astype(float), effort=d.L)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.params['frames.camera']
        self.pub_desired.publish(msg)

    def _on_camera_info(self, msg: CameraInfo) -> None:
        key = (msg.width, msg.height, msg.distortion_model, tuple(msg.d), tuple(msg.k))
        if key == self._camera_info_key:
            return
        try:
            self.camera = model_from_camera_info(msg)
        except ValueError as exc:
            self._warn_once('ci:' + str(exc)[:40], f'rejected camera_info: {exc}')
            self.camera = None
            self._camera_info_key = None   # the good CameraInfo, when it returns, is re-read
            return
        self._camera_info_key = key
        self.get_logger().info(f'camera: {self.camera!r}')

    def _on_pose(self, msg: PoseStamped) -> None:
        try:
            T = msg_to_pose(msg)
        except ValueError as exc:
            self._warn_once('pose', f'rejected pose: {exc}')
            return
        self._poses[stamp_to_sec(msg.header.stamp)] = T
        while len(self._poses) > 50:
            self._poses.popitem(last=False)

    def _pose_for(self, stamp: float):
        if stamp in self._poses:
            return self._poses[stamp]
        return next(reversed(self._poses.values())) if self._poses else None

    def _on_measurement(self, msg: JointState) -> None:
        labels, values, quality, _ = msg_to_features(msg)
        lost_labels = self.stage.labels()
        try:
            if self.camera is None:
                raise FeatureError('no camera_info received yet')
            meas = Measurement(labels, values, quality if quality is not None
                               else np.ones_like(values))
            sample = self.stage.compute(meas, self.camera,
                                        self._pose_for(stamp_to_sec(msg.header.stamp)))
        except (FeatureError, ValueError) as exc:
            # the first measurements can beat the camera_info or the first pose (other
            # publishers, discovered separately): answered as lost, worth a warning only
            # if it lasts
            now = time.monotonic()
            self._first_measurement = self._first_measurement or now
            waiting = self.camera is None or (self._sub_pose.active and not self._poses)
            if not waiting or now - self._first_measurement > NO_INFO_WARNING:
                self._warn_once('m:' + str(exc)[:30], f'features not computed: {exc}')
            out = features_to_msg(lost_labels, np.full(len(lost_labels), np.nan))
        else:
            out = features_to_msg(sample.labels, sample.s, effort=sample.L, out=self._out)
        out.header = msg.header
        self.pub_features.publish(out)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros spherical_features``."""
    return main_for(SphericalFeaturesNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
