"""
The closed loop's stages, in data-flow order (each node wraps one).

* :mod:`.simulation` — stage 0: the simulated robot and rendering camera
  (``sim_robot``);
* :mod:`.extraction` — stage 1: image → :class:`~.measurement.Measurement`,
  through the target kind's extractor (``feature_extractor``);
* :mod:`.control_features` — stage 2: measurements → ``s``, ``L``
  (:class:`~.control_features.FeatureSample`), through the kind's feature
  family (``spherical_features``);
* :mod:`.servo` — stage 3: ``s``, ``L`` → camera twist (``controller``);
  :mod:`.point_servo` is its fused image-point fast path;
* :mod:`.teach` (taught ``s*``) and :mod:`.learned` (J⊕ for a scenario)
  serve the controller.

What is specific to a target kind lives in :mod:`vs_ros.core.kinds`.
"""
