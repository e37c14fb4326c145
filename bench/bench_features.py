"""
Benchmark of every feature family in ``vs_ros.core.features``: value and ``L``, µs per call.

Run: ``python bench/bench_features.py [--rounds R] [--calls N]`` (about a minute).

For each family a typical configuration (4 points, a pair, two points of a line, a
sphere of radius 0.1 m at 0.8 m, a 12 cm circle, a cloud of 8 points, a marked
sphere), the value ``s`` (``from_geometry``, and ``from_image`` where the family
has one) and the interaction matrix at ``s`` with the estimates it needs.  PointsXY
is also timed at 16 and 64 points.  A family that cannot be set up is reported as
skipped with the reason (the benchmark never hides a failure).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from machine import floor_line, machine_info, numpy_floor, stats, time_calls  # noqa: E402, I100

from vs_ros.core.geometry.se3 import exp_so3, make_pose  # noqa: E402


def _points(n: int, seed: int = 0) -> np.ndarray:
    """``n`` points in front of the camera (Z in [0.8, 1.6] m, within ~30°)."""
    rng = np.random.default_rng(seed)
    P = np.column_stack([rng.uniform(-0.4, 0.4, n), rng.uniform(-0.3, 0.3, n),
                         rng.uniform(0.8, 1.6, n)])
    return P


def _unit(P):
    return P / np.linalg.norm(P, axis=1, keepdims=True)


def cases():
    """``(name, builder)``; a builder returns ``{label: callable}`` to time."""
    from vs_ros.core.cameras.base import Intrinsics
    from vs_ros.core.cameras.perspective import PerspectiveCamera
    cam = PerspectiveCamera(Intrinsics(500.0, 500.0, 319.5, 239.5, 640, 480))

    def points_xy(n):
        def build():
            from vs_ros.core.features.points import PointsXY
            f, P = PointsXY(n), _points(n)
            s = f.from_geometry(P)
            m = P[:, :2] / P[:, 2:]
            return {'from_geometry': lambda: f.from_geometry(P),
                    'from_image': lambda: f.from_image(m),
                    'interaction_matrix': lambda: f.interaction_matrix(s, P[:, 2])}
        return build

    def spherical(cls_name, **kw):
        def build():
            from vs_ros.core.features import points
            f = getattr(points, cls_name)(4, **kw)
            P = _points(4)
            s = f.from_geometry(P)
            est = P[:, 2] if cls_name == 'PointsCylindrical' else np.linalg.norm(P, axis=1)
            m = cam.pixel_to_metric(cam.project(P))
            out = {'from_geometry': lambda: f.from_geometry(P),
                   'interaction_matrix': lambda: f.interaction_matrix(s, est)}
            out['from_image'] = lambda: f.from_image(m, cam)
            return out
        return build

    def pair(cls_name, est_kind):
        def build():
            from vs_ros.core.features import point_pairs
            f = getattr(point_pairs, cls_name)()
            P = _points(2)
            if hasattr(f, 'set_desired'):
                f.set_desired(_points(2, seed=1))
            s = f.from_geometry(P)
            est = P[:, 2] if est_kind == 'Z' else P
            return {'from_geometry': lambda: f.from_geometry(P),
                    'interaction_matrix': lambda: f.interaction_matrix(s, est)}
        return build

    def cloud():
        from vs_ros.core.features.point_cloud import PointCloudDecoupled
        f = PointCloudDecoupled()
        P = _points(4)
        f.set_desired(_points(4, seed=1))
        s = f.from_geometry(P)
        return {'from_geometry': lambda: f.from_geometry(P),
                'interaction_matrix': lambda: f.interaction_matrix(s, P)}

    def line(cls_name):
        def build():
            from vs_ros.core.features import lines
            f = getattr(lines, cls_name)()
            P = np.array([[-0.3, 0.1, 1.0], [0.35, 0.15, 1.2]])
            s = f.from_geometry(P)
            m = cam.pixel_to_metric(cam.project(P))
            return {'from_geometry': lambda: f.from_geometry(P),
                    'from_image': lambda: f.from_image(m, cam),
                    'interaction_matrix': lambda: f.interaction_matrix(s, P)}
        return build

    cO, R = np.array([0.05, -0.03, 0.8]), 0.1

    def sphere_s1():
        from vs_ros.core.features.spheres import (EllipseMomentEstimates, SphereEllipseMoments,
                                                  sphere_ellipse_moments)
        f = SphereEllipseMoments()
        s = f.from_geometry((cO, R))
        est = EllipseMomentEstimates.for_sphere(sphere_ellipse_moments(cO, R), R)
        return {'from_geometry': lambda: f.from_geometry((cO, R)),
                'interaction_matrix': lambda: f.interaction_matrix(s, est)}

    def sphere_r(cls_name):
        def build():
            from vs_ros.core.features import spheres
            f = getattr(spheres, cls_name)()
            geo = spheres.Sphere(cO, R) if cls_name == 'SphereCentre' else (cO, R)
            s = f.from_geometry(geo)
            return {'from_geometry': lambda: f.from_geometry(geo),
                    'interaction_matrix': lambda: f.interaction_matrix(s, R)}
        return build

    def circle_s1():
        from vs_ros.core.features.circles import Circle3D, CircleEllipseMoments, circle_plane
        c = Circle3D([0.05, -0.02, 0.8], [0.1, 0.05, 1.0], 0.12)
        f = CircleEllipseMoments()
        s = f.from_geometry(c)
        return {'from_geometry': lambda: f.from_geometry(c),
                'interaction_matrix': lambda: f.interaction_matrix(s, circle_plane(c))}

    def circle_sph():
        from vs_ros.core.features.circles import (Circle3D, CircleSphericalMoments,
                                                  circle_plane, circle_spherical_moments)
        c = Circle3D([0.05, -0.02, 0.8], [0.1, 0.05, 1.0], 0.12)
        f = CircleSphericalMoments('xy')
        s = f.from_geometry(c)
        est = (circle_spherical_moments(c, 4), circle_plane(c))
        return {'from_geometry': lambda: f.from_geometry(c),
                'interaction_matrix': lambda: f.interaction_matrix(s, est)}

    def invariants():
        from vs_ros.core.features.moments import (SphericalMomentInvariants,
                                                  point_cloud_moments_interaction,
                                                  spherical_moments)
        f = SphericalMomentInvariants('cloud')
        P = _points(8, seed=3)
        ps = _unit(P)
        s = f.from_geometry((ps, None))

        def L():
            m = spherical_moments(ps, None, 2)
            Lm = point_cloud_moments_interaction(ps, 1 / np.linalg.norm(P, axis=1), 2)
            return f.interaction_matrix(s, (m, Lm))
        return {'from_geometry': lambda: f.from_geometry((ps, None)),
                'interaction_matrix (+ moments and their L)': L}

    def polygon(name):
        def make():
            # the kind's family on the default pentagon: value and L from the geometry
            # (the region's moments by exact polygon quadrature), as with ground truth
            from vs_ros.core.geometry.se3 import pose_from_tu
            from vs_ros.core.kinds import make_family, make_target
            from vs_ros.core.scenarios.schema import load_scenario
            from vs_ros.core.stages.simulation import pose_param
            p = load_scenario(ROOT / 'config' / 'polygon_perspective.yaml')
            fp = p['spherical_features']
            fam = make_family(name, make_target(fp))
            fam.set_desired(pose_param(fp['desired_pose']))
            cTo = pose_from_tu([0.03, -0.02, 0.55], [0.1, -0.05, 0.2])
            out = {'from_geometry': lambda: fam.from_truth(cTo),
                   'value + interaction_matrix': lambda: fam.compute_truth(cTo)}
            if name == 'polygon_spherical_moments':
                out['value + L, loop-based reference'] = _polygon_reference(fam, cTo)
            return out
        return make

    def marked(cls_name):
        def build():
            from vs_ros.core.features import marked_spheres as ms
            Rm = 0.095
            obj = ms.MarkedSphere.cc(Rm, 0.06)
            cTo_star = make_pose(exp_so3([0.1, -0.2, 0.3]), [0.02, -0.01, 0.6])
            cTo = make_pose(exp_so3([0.2, -0.1, 0.35]), [0.05, 0.02, 0.65])
            f = getattr(ms, cls_name).from_desired(obj.view(cTo_star))
            view = obj.view(cTo)
            img = view.image()
            s = f.from_geometry(view)
            out = {'from_geometry': lambda: f.from_geometry(view),
                   'interaction_matrix': lambda: f.interaction_matrix(s, Rm)}
            if cls_name != 'MarkedSphereCowan':
                out['from_image'] = lambda: f.from_image(img)
            return out
        return build

    return [
        ('PointsXY, 4 points', points_xy(4)),
        ('PointsXY, 16 points', points_xy(16)),
        ('PointsXY, 64 points', points_xy(64)),
        ('PointsSphere, 4 points', spherical('PointsSphere')),
        ('PointsSphericalCartesian, 4 points', spherical('PointsSphericalCartesian')),
        ('PointsSpherical, 4 points', spherical('PointsSpherical')),
        ('PointsCatadioptric xi=0, 4 points', spherical('PointsCatadioptric', xi=0.0)),
        ('PointsCylindrical, 4 points', spherical('PointsCylindrical')),
        ('PointPairXY', pair('PointPairXY', 'Z')),
        ('PointPairSegment', pair('PointPairSegment', 'Z')),
        ('PointPairSegmentNormalised', pair('PointPairSegmentNormalised', 'Z')),
        ('PointPairDistance', pair('PointPairDistance', 'P')),
        ('PointPairOrientation', pair('PointPairOrientation', 'P')),
        ('PointCloudDecoupled, 4 points', cloud),
        ('LineRhoTheta', line('LineRhoTheta')),
        ('LineK3K4', line('LineK3K4')),
        ('LineSpherical', line('LineSpherical')),
        ('LineSphericalCartesian', line('LineSphericalCartesian')),
        ('SphereEllipseMoments', sphere_s1),
        ('SphereDome', sphere_r('SphereDome')),
        ('SphereCentre', sphere_r('SphereCentre')),
        ('SphereCylindrical', sphere_r('SphereCylindrical')),
        ('CircleEllipseMoments', circle_s1),
        ('CircleSphericalMoments xy', circle_sph),
        ('SphericalMomentInvariants, 8-point cloud', invariants),
        ('polygon_spherical_moments (pentagon)', polygon('polygon_spherical_moments')),
        ('polygon_image_moments (pentagon)', polygon('polygon_image_moments')),
        ('MarkedSphereCowan', marked('MarkedSphereCowan')),
        ('MarkedSphereSn', marked('MarkedSphereSn')),
        ('MarkedSphereTranslation', marked('MarkedSphereTranslation')),
    ]


def _polygon_reference(fam, cTo):
    """Time the loop-based spherical moments of before issue 18 (frozen in the tests)."""
    sys.path.insert(0, str(ROOT / 'test' / 'core' / 'features'))
    import region_moments_reference as ref
    f = ref.PlanarRegionSphericalMoments()

    def value_and_L():
        cP = fam.target.polygon_in_camera(cTo)
        m = ref.polygon_spherical_moments(cP, ref.MOMENT_ORDER)
        s = f.from_moments(m)
        return s, f.interaction_matrix(s, (m, ref.polygon_plane(cP)))
    s0, L0 = value_and_L()
    s1, L1 = fam.compute_truth(cTo)
    print(f'polygon_spherical_moments: vectorised vs loop-based reference, max |ds| '
          f'{np.abs(s1 - s0).max():.1e}, max |dL| {np.abs(L1 - L0).max():.1e}')
    return value_and_L


def main(argv=None) -> int:
    """Print the machine and one line per family and call."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rounds', type=int, default=5)
    ap.add_argument('--calls', type=int, default=400)
    ap.add_argument('--only', default='', help='only the families whose name contains this')
    a = ap.parse_args(argv)
    print(machine_info())
    floor = numpy_floor()
    print(floor_line(floor))
    print(f'us per call; {a.rounds} rounds x {a.calls} calls; [x floor] = median / one numpy call')
    for name, build in cases():
        if a.only and a.only not in name:
            continue
        try:
            calls = build()
            for fn in calls.values():
                fn()
        except Exception as exc:  # noqa: BLE001 - report, never hide
            print(f'{name:42s} skipped: {type(exc).__name__}: {exc}')
            continue
        for label, fn in calls.items():
            for _ in range(50):
                fn()
            t = np.concatenate([time_calls(fn, a.calls) for _ in range(a.rounds)])
            print(f'{name:42s} {label:24s} {stats(t, "us", 1e6)} '
                  f'[{np.median(t) * 1e6 / floor["numpy call"]:7.0f} x floor]')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
