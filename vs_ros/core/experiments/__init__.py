"""Deterministic closed-loop experiments on pure geometry (no rendering, no ROS)."""
