"""
All four vs_ros nodes in one process and one executor (for laptops and quick tries).

``ros2 run vs_ros compose --ros-args --params-file config/four_points_45deg.yaml``
or ``vs-ros run --single-process <config>``: the same nodes, topics and
parameters as the separate processes (each node reads its own section of the
parameter file), without the inter-process hops.
"""

from __future__ import annotations

from .controller import ControllerNode
from .feature_extractor import FeatureExtractorNode
from .runtime import main_for
from .sim_robot import SimRobotNode
from .spherical_features import SphericalFeaturesNode

NODE_CLASSES = (ControllerNode, SphericalFeaturesNode, FeatureExtractorNode, SimRobotNode)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros compose``."""
    return main_for(*NODE_CLASSES, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
