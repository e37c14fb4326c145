"""
Benchmark the simulator's renderer: ms per 640×480 frame per camera model and scene.

Run: ``python bench/bench_render.py [--frames N] [--simulator]``.  Prints machine info,
then median / p99 / min / max milliseconds per rendered frame (noise-free mono8)
for four dots, a sphere and a CC sphere, through every camera model found.
``--simulator`` instead times the simulator's frame (``SimulationStage.render``) of the
shipped scenarios of dots, on its uint8 path and on the float path it replaces, with a
floor measured in the same run (one whole-image uint8 fill and one float64 fill).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from vs_ros.core.cameras.base import Intrinsics  # noqa: E402
from vs_ros.core.cameras.perspective import PerspectiveCamera  # noqa: E402
from vs_ros.core.geometry.se3 import inv, pose_from_tu  # noqa: E402
from vs_ros.core.sim.render import Renderer  # noqa: E402
from vs_ros.core.sim.scene import CCSphere, PointSet, Sphere  # noqa: E402


def cameras():
    """Every available camera model at 640×480."""
    out = [('perspective f=500', PerspectiveCamera.from_focal(500.0))]
    try:
        from vs_ros.core.cameras.unified import UnifiedCamera
        out.append(('unified xi=0.8', UnifiedCamera(Intrinsics(400, 400, 319.5, 239.5), 0.8)))
        out.append(('paracatadioptric', UnifiedCamera(Intrinsics(250, 250, 319.5, 239.5), 1.0,
                                                      dead_zone_px=20)))
    except ImportError:
        pass
    try:
        from vs_ros.core.cameras.fisheye import FisheyeCamera
        out.append(('fisheye equidistant', FisheyeCamera.equidistant(
            Intrinsics(200, 200, 319.5, 239.5), max_angle=1.5)))
    except ImportError:
        pass
    return out


def scenes():
    """Return the benchmark scenes and the camera pose each is seen from."""
    return [
        ('4 dots (image_disc)', PointSet.square(0.4), pose_from_tu([0.05, -0.03, 1.2],
                                                                   [0.1, -0.1, 0.3])),
        ('4 dots (sphere mode)', PointSet.square(0.4), pose_from_tu([0.05, -0.03, 1.2],
                                                                    [0.1, -0.1, 0.3])),
        ('sphere R=0.1 at 0.5 m', Sphere([0, 0, 0], 0.1), pose_from_tu([0.03, 0.02, 0.5],
                                                                       [0, 0, 0])),
        ('CC sphere R=0.1 at 0.5 m', CCSphere(0.1), pose_from_tu([0.03, 0.02, 0.5],
                                                                 [np.pi - 0.3, 0.2, 0])),
    ]


#: shipped scenarios whose scene is dots only (the simulator's uint8 path)
DOT_SCENARIOS = ('four_points_45deg.yaml', 'camera_fisheye.yaml', 'camera_paracatadioptric.yaml',
                 'unicycle_point.yaml')


def simulator(frames: int) -> None:
    """Time ``SimulationStage.render`` on its uint8 path and on the float path, interleaved."""
    from machine import interleaved, machine_info

    from vs_ros.core.scenarios.schema import load_scenario
    from vs_ros.core.stages.simulation import SimulationStage

    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'config')
    print(machine_info())
    stages = {n: SimulationStage.from_params(dict(load_scenario(os.path.join(root, n))
                                                  ['sim_robot'])) for n in DOT_SCENARIOS}
    H, W = next(iter(stages.values())).render().shape
    floors = interleaved({'uint8 fill': lambda: np.full((H, W), 0, np.uint8),
                          'float64 fill': lambda: np.full((H, W), 0.0)}, 3, frames)
    print(f'floor (this run, {W}x{H}): ' + ' | '.join(
        f'{k} {1e3 * np.median(v):.3f} ms' for k, v in floors.items()))
    for name, st in stages.items():
        def slow(st=st):
            st._dots_only = False
            try:
                return st.render()
            finally:
                st._dots_only = True
        assert np.array_equal(st.render(), slow()), name      # the same image
        t = interleaved({'uint8 path': st.render, 'float path': slow}, 3, frames)
        fast, ref = (1e3 * np.median(t[k]) for k in ('uint8 path', 'float path'))
        print(f'{name:30s} uint8 path {fast:6.3f} ms  float path {ref:6.3f} ms  '
              f'({ref / fast:4.2f}x; uint8 path = '
              f'{fast / (1e3 * np.median(floors["uint8 fill"])):5.1f}x the uint8 fill)')


def main() -> None:
    """Print machine info and the timing table."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--frames', type=int, default=60)
    ap.add_argument('--simulator', action='store_true',
                    help="the simulator's frames of the shipped dot scenarios instead")
    args = ap.parse_args()
    if args.simulator:
        simulator(args.frames)
        return
    print(f'python {platform.python_version()}  numpy {np.__version__}  '
          f'{platform.machine()}  {platform.processor() or "?"}  cpus={os.cpu_count()}')
    print(f'{"camera":22s} {"scene":26s} {"median":>8s} {"p99":>8s} {"min":>8s} {"max":>8s}'
          '  (ms/frame)')
    for cname, cam in cameras():
        t0 = time.perf_counter()
        base = Renderer(cam, [])
        print(f'{cname:22s} {"(ray cache build)":26s} {1e3 * (time.perf_counter() - t0):8.1f}')
        for sname, obj, cTo in scenes():
            mode = 'sphere' if 'sphere mode' in sname else 'image_disc'
            r = Renderer(cam, obj, dot_mode=mode, rays=base.rays)
            oTc = inv(cTo)
            r.render(oTc)
            ts = []
            for _ in range(args.frames):
                t = time.perf_counter()
                r.render(oTc)
                ts.append(1e3 * (time.perf_counter() - t))
            ts = np.array(ts)
            print(f'{cname:22s} {sname:26s} {np.median(ts):8.2f} {np.percentile(ts, 99):8.2f} '
                  f'{ts.min():8.2f} {ts.max():8.2f}')


if __name__ == '__main__':
    main()
