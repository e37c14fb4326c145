"""
All four vs_ros nodes in one process and one executor (for laptops and quick tries).

``ros2 run vs_ros compose --ros-args --params-file config/four_points_45deg.yaml``
or ``vs-ros run --single-process <config>``: the same nodes, topics and
parameters as the separate processes (each node reads its own section of the
parameter file), without the inter-process hops.
"""

from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from .controller import ControllerNode
from .feature_extractor import FeatureExtractorNode
from .runtime import make_executor
from .sim_robot import SimRobotNode
from .spherical_features import SphericalFeaturesNode
from ..core.params import ParameterError

NODE_CLASSES = (ControllerNode, SphericalFeaturesNode, FeatureExtractorNode, SimRobotNode)


def main(args=None) -> int:
    """Entry point of ``ros2 run vs_ros compose``."""
    rclpy.init(args=args if args is not None else sys.argv)
    nodes = []
    try:
        executor = make_executor()
        for cls in NODE_CLASSES:
            nodes.append(cls())
            executor.add_node(nodes[-1])
        executor.spin()
    except ParameterError as exc:
        print(f'[vs_ros] parameter error: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
