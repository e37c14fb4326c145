"""
Launch the four vs_ros nodes with one scenario file (ROS 2 installs with ros2launch).

    ros2 launch vs_ros servo.launch.py config:=/path/to/scenario.yaml

It takes these launch arguments (``name:=value``).

* ``config`` -- the scenario parameter file (default: the package's
  ``config/four_points_45deg.yaml``); every node reads its own section and
  the ``/**`` one.  A path that is not a file stops the launch at once with
  the path (no run on defaults); a parameter a node does not declare stops
  that node (exit code 2, the key and the closest name).
* ``namespace`` -- puts every node and topic under it (e.g. ``run1``: two
  loops side by side); the file's node sections are rewritten under it.
* ``overlay_rate`` -- the extractor's ``~/overlay`` rate (Hz, ``0`` = off);
  default: the file's ``overlay.rate_hz``.
* ``fastdds_profile`` -- ``auto`` (default): the shared-memory profile
  ``vs-ros run`` uses (``config/fastdds_shm.xml`` via
  ``FASTRTPS_DEFAULT_PROFILES_FILE``: images reach best-effort viewers such as
  RViz whole) unless ``FASTRTPS_DEFAULT_PROFILES_FILE`` or
  ``FASTDDS_DEFAULT_PROFILES_FILE`` is set already; ``none``: Fast DDS's
  defaults; or the path of another profile.
* ``single_process`` -- ``true`` runs the four nodes in one process (``compose``).
"""

import os
import tempfile

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable,
                            Shutdown)
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from vs_ros.launcher import launch_plan

ARGUMENTS = {
    'config': 'scenario parameter file',
    'namespace': 'ROS namespace of every node and topic ("" = none)',
    'overlay_rate': 'feature_extractor overlay.rate_hz ("" = the config file\'s)',
    'fastdds_profile': 'auto = config/fastdds_shm.xml unless FASTRTPS_DEFAULT_PROFILES_FILE '
                       'is set; none = Fast DDS defaults; or a profile file',
    'single_process': 'run the four nodes in one process (compose)',
}


def _node_exited(context):
    """End the launch when a node exits: with an error (exit code 1) if it failed."""
    event = context.locals.event
    if event.returncode not in (0, -2, -15, 130, 143):      # not a clean stop or Ctrl-C
        raise RuntimeError(f'{event.action.process_details["name"]} exited with code '
                           f'{event.returncode}')
    return [Shutdown(reason=f'{event.action.process_details["name"]} exited')]


def _nodes(context):
    """Check the arguments (an error stops the launch, naming them), then return the nodes."""
    arg = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    single = arg['single_process'].strip().lower() in ('true', '1', 'yes', 'on')
    plan = launch_plan(arg['config'], tempfile.mkdtemp(prefix='vs_ros_launch_'),
                       namespace=arg['namespace'], overlay_rate=arg['overlay_rate'],
                       profile=arg['fastdds_profile'], single_process=single)
    actions = [SetEnvironmentVariable(k, v) for k, v in plan.env.items()]
    params = [str(plan.params_file)]
    # the loop needs all four: one that stops (e.g. a refused parameter) ends the launch
    stop = [OpaqueFunction(function=_node_exited)]
    if single:
        # no name=: it would rename all four nodes, so none would read its own section
        actions.append(Node(package='vs_ros', executable='compose', output='screen',
                            namespace=plan.namespace, parameters=params, on_exit=stop))
    else:
        for n in plan.executables:
            actions.append(Node(package='vs_ros', executable=n, name=n, output='screen',
                                namespace=plan.namespace, parameters=params, on_exit=stop))
    return actions


def generate_launch_description():
    """Return the arguments and the function that checks them and starts the nodes."""
    default = os.path.join(get_package_share_directory('vs_ros'), 'config',
                           'four_points_45deg.yaml')
    defaults = {'config': default, 'namespace': '', 'overlay_rate': '',
                'fastdds_profile': 'auto', 'single_process': 'false'}
    return LaunchDescription(
        [DeclareLaunchArgument(n, default_value=defaults[n], description=d)
         for n, d in ARGUMENTS.items()] + [OpaqueFunction(function=_nodes)])
