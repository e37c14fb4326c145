"""Simulator: robots that carry a camera, scene objects, ray-casting renderer."""
