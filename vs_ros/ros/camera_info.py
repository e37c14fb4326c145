"""
``sensor_msgs/CameraInfo`` ↔ camera models (ROS side of ``core.cameras.camera_info``).

Only message construction lives here; the encoding rules (distortion-model
strings, ``d`` layouts) are documented in :mod:`vs_ros.core.cameras.camera_info`.
"""

from __future__ import annotations

from sensor_msgs.msg import CameraInfo

from ..core.cameras.base import CameraModel
from ..core.cameras.camera_info import from_camera_info_fields, to_camera_info_fields


def camera_info_from_model(model: CameraModel, frame_id: str = '', stamp=None) -> CameraInfo:
    """Fill a ``CameraInfo`` message for ``model`` (header stamp optional)."""
    fields = to_camera_info_fields(model)
    msg = CameraInfo()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.width = fields['width']
    msg.height = fields['height']
    msg.distortion_model = fields['distortion_model']
    msg.d = fields['d']
    msg.k = fields['k']
    msg.r = fields['r']
    msg.p = fields['p']
    return msg


def model_from_camera_info(msg: CameraInfo, use_projection: bool = False) -> CameraModel:
    """Camera model of a ``CameraInfo`` message (see ``from_camera_info_fields``)."""
    return from_camera_info_fields(msg.width, msg.height, msg.distortion_model,
                                   list(msg.d), list(msg.k), list(msg.p),
                                   use_projection=use_projection)
