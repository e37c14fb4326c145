"""Central camera models: project, lift to the unit sphere, Jacobians, validity (thesis §1.1)."""

from .base import CameraModel, check_points, Intrinsics
from .calibration_error import THESIS_CALIBRATION_ERRORS, with_calibration_error
from .camera_info import from_camera_info_fields, to_camera_info_fields, UnsupportedDistortion
from .factory import camera_spec, make_camera, MODELS
from .fisheye import FisheyeCamera
from .mirrors import generalised_focal, mirror_parameters, mirror_shape
from .perspective import PerspectiveCamera
from .unified import UnifiedCamera

__all__ = [
    'CameraModel', 'Intrinsics', 'check_points', 'PerspectiveCamera', 'UnifiedCamera',
    'FisheyeCamera', 'mirror_parameters', 'mirror_shape', 'generalised_focal',
    'make_camera', 'camera_spec', 'MODELS', 'with_calibration_error',
    'THESIS_CALIBRATION_ERRORS', 'to_camera_info_fields', 'from_camera_info_fields',
    'UnsupportedDistortion',
]
