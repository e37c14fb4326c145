"""
Serial robot arms for visual servoing (pure numpy, no ROS).

Kinematics, shipped models, the camera-twist-to-joints step, joint-limit
avoidance and a kinematic arm simulator.

Conventions as in :mod:`vs_ros.core.geometry.se3`: ``aTb`` maps frame-b
coordinates to frame a, a twist is ``(v, ω)`` translation first.  ``b`` is the
arm's base frame, ``e`` its flange (end-effector) frame, ``c`` the camera's
optical frame, ``o`` the target (object) frame.
"""
