# A starting point for a real robot (docs/REAL_ROBOT.md): copy it, set the target, the desired
# pose or a taught s*, and the camera topics; the speed limits are deliberately low.
# Run the three perception/control nodes with it, not sim_robot (the camera driver replaces it):
#   ros2 run vs_ros feature_extractor --ros-args --params-file my_robot.yaml -r __ns:=/arm1
#   ros2 run vs_ros spherical_features --ros-args --params-file my_robot.yaml -r __ns:=/arm1
#   ros2 run vs_ros controller --ros-args --params-file my_robot.yaml -r __ns:=/arm1
# With a namespace, name the sections /arm1/controller etc. (or /**/controller): rcl matches a
# plain `controller:` section only against a node called /controller.
# Before the first run: export ROS_DOMAIN_ID=<a number no other robot on the network uses>,
# and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST when every node runs on this one computer.
/**:
  ros__parameters:
    target.type: square
    target.side: 0.1
    desired_pose: [0.0, 0.0, 0.4, 0.0, 0.0, 0.0]
    frames.camera: camera_optical_frame
    frames.world: world

feature_extractor:
  ros__parameters:
    image.transport: raw
    image.sync_tolerance: 0.0
    tracker.initial: marked

spherical_features:
  ros__parameters:
    feature: point_xy
    depth.source: desired          # no ground truth on a real robot

controller:
  ros__parameters:
    law: mean
    lambda: 0.3
    max_linear: 0.02               # m/s: 2 cm/s until the loop is known to behave
    max_angular: 0.1               # rad/s: about 6 deg/s
    feature_timeout: 0.2           # s of stale features before a zero twist
    stop_on_convergence: true
    dry_run: true                  # twists go to cmd_twist_dry_run: check them, then set false
    desired.source: model          # or taught (vs-ros teach), or file
    cmd_type: twist_stamped
    allow_multiple_publishers: false
