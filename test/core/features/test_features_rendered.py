"""
Feature from image measurements equals feature from geometry, through the simulator.

Lines, 3D circles and spheres are rendered (``vs_ros.core.sim.render``,
area-sampled, noise-free, mono8) through perspective, unified and fish-eye
cameras, measured with ``vs_ros.core.vision`` (``fit_line``, ``measure_blob``,
``measure_spherical_moments``) and turned into features with the families'
image-side constructors; each is compared with ``from_geometry`` of the true
object.  Tolerances are stated per test; they are about 3× the worst error
seen over the poses used (8-bit quantisation and the finite rendering
supersampling are the error sources).
"""

import numpy as np
import pytest

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.features.base import wrap_angle
from vs_ros.core.features.circles import (Circle3D as CircleGeometry, CircleEllipseMoments,
                                          CircleSphericalMoments)
from vs_ros.core.features.lines import (line_planes, LineK3K4, LineRhoTheta, LineSpherical,
                                        LineSphericalCartesian)
from vs_ros.core.features.spheres import (ellipse_moments_from_conic, Sphere as SphereGeometry,
                                          SphereCentre)
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.scene import Circle3D, Line3D, Scene, Sphere
from vs_ros.core.vision.blobs import measure_blob
from vs_ros.core.vision.lines import fit_line, line_conic
from vs_ros.core.vision.spherical_moments import measure_spherical_moments

SPECS = {
    'perspective': {'model': 'perspective', 'fu': 500.0, 'width': 640, 'height': 480},
    'unified': {'model': 'hyperbolic', 'xi': 0.8, 'fu': 220.0, 'width': 640, 'height': 480},
    'fisheye': {'model': 'equidistant', 'fu': 160.0, 'width': 640, 'height': 480},
}
_RAYS = {}
OTC = np.eye(4)                      # camera at the world origin: objects are given in its frame


def camera(name):
    """Camera of ``SPECS[name]``, with one shared ray cache."""
    if name not in _RAYS:
        cam = make_camera(SPECS[name])
        _RAYS[name] = Renderer(cam, Scene([])).rays
    return _RAYS[name].camera


def render(name, obj):
    """Noise-free mono8 image of one object."""
    cam = camera(name)
    return Renderer(cam, obj, rays=_RAYS[name]).render(OTC)


def xi_of(name):
    """Unified-model ξ of the camera (0 for perspective)."""
    return float(getattr(camera(name), 'xi', 0.0))


# --------------------------------------------------------------------------- lines
def line_poses(name, rng, n=5):
    """Lines ``(P0, u)`` in the camera frame, well imaged (unified: full ellipse, n1z > 0.7)."""
    out = []
    while len(out) < n:
        if name == 'perspective':
            P0 = np.array([rng.uniform(-.2, .2), rng.uniform(-.15, .15), rng.uniform(.8, 1.5)])
            a = rng.uniform(-np.pi, np.pi)
            u = np.array([np.cos(a), np.sin(a), rng.uniform(-.3, .3)])
        else:
            a = rng.uniform(-np.pi, np.pi)
            P0 = rng.uniform(.8, 1.2) * np.array([np.cos(a), np.sin(a), rng.uniform(.1, .4)])
            u = np.array([-np.sin(a), np.cos(a), rng.uniform(-.2, .2)])
        n1 = line_planes(np.stack([P0, P0 + u]))[0]
        if name != 'perspective' and abs(n1[2]) < 0.7:
            continue
        out.append((P0, u / np.linalg.norm(u)))
    return out


@pytest.mark.parametrize('name', ('perspective', 'unified', 'fisheye'))
def test_rendered_line_normal_and_families(name):
    """
    fit_line → n1 within 0.05° of the truth; every family within 3e-3·(1 + |s|).

    Worst seen (10 poses): 0.0025° / 0.005° / 0.018° (perspective / ξ = 0.8 /
    fish-eye, whose 4 mm tube is under 1 px wide); families ≤ 1.2e-3.
    """
    rng = np.random.default_rng(1)
    fams = (LineRhoTheta(), LineK3K4(), LineSpherical(), LineSphericalCartesian())
    for P0, u in line_poses(name, rng):
        length = 0.6 if name == 'perspective' else 1.2
        line = Line3D(P0, u, length=length, width=0.004)
        fit = fit_line(render(name, line), camera(name))
        assert fit.valid, fit.reason
        P = np.stack([P0 - u, P0 + u])
        n_true = line_planes(P)[0]
        n1 = fit.n1 * np.sign(fit.n1 @ n_true)        # fit_line orients n1z >= 0
        assert np.degrees(np.arccos(min(1.0, n1 @ n_true))) < 0.05
        for f in fams:
            t = f.from_geometry(P)
            d = f.from_normal(n1) - t
            d[f.angular()] = wrap_angle(d[f.angular()])
            assert np.abs(d).max() < 3e-3 * (1.0 + np.abs(t).max()), (f.name, d)
            if name == 'unified':                      # the conic route (2.38–2.39)
                mu = ellipse_moments_from_conic(line_conic(n1, xi_of(name)))
                s = f.from_moments(mu, xi_of(name), np.sign(n1[2]))
                np.testing.assert_allclose(s, f.from_normal(n1), atol=1e-9)


# --------------------------------------------------------------------------- circles
def circle_poses(rng, n=5):
    """Circles (centre, normal, radius) in front of the camera, tilted up to ~45°."""
    out = []
    for _ in range(n):
        c = np.array([rng.uniform(-.15, .15), rng.uniform(-.1, .1), rng.uniform(.7, 1.1)])
        nrm = np.array([rng.uniform(-.7, .7), rng.uniform(-.7, .7), 1.0])
        out.append((c, nrm / np.linalg.norm(nrm), rng.uniform(.08, .14)))
    return out


def test_rendered_circle_ellipse_moments_perspective():
    """measure_blob of a filled disc: g 0.02 px, 4n_ij 1e-3 of the trace (seen 0.004 px, 2e-4)."""
    rng = np.random.default_rng(2)
    f = CircleEllipseMoments()
    fu = SPECS['perspective']['fu']
    for c, nrm, R in circle_poses(rng):
        blob = measure_blob(render('perspective', Circle3D(c, nrm, R, filled=True)),
                            camera('perspective'))
        assert blob.valid, blob.reason
        s, t = f.from_ellipse_moments(blob.metric), f.from_geometry(CircleGeometry(c, nrm, R))
        assert np.abs(s[:2] - t[:2]).max() * fu < 0.02
        assert np.abs(s[2:] - t[2:]).max() < 1e-3 * (t[2] + t[4])


@pytest.mark.parametrize('name', ('perspective', 'unified', 'fisheye'))
def test_rendered_circle_spherical_moments(name):
    """
    measure_spherical_moments → (η g_d, φ_x, φ_y) (2.113): η g_d 5e-3 relative, φ 1e-3 rad.

    Worst seen (10 poses): 1.2e-4 / 1.8e-3 / 9.6e-4 relative, φ ≤ 2e-4 rad.
    """
    rng = np.random.default_rng(3)
    f = CircleSphericalMoments('xy')
    for c, nrm, R in circle_poses(rng):
        sm = measure_spherical_moments(render(name, Circle3D(c, nrm, R, filled=True)),
                                       camera(name))
        assert sm.valid, sm.reason
        s, t = f.from_moments(sm.m), f.from_geometry(CircleGeometry(c, nrm, R))
        assert np.linalg.norm(s[:3] - t[:3]) < 5e-3 * np.linalg.norm(t[:3])
        assert np.abs(wrap_angle(s[3:] - t[3:])).max() < 1e-3


# --------------------------------------------------------------------------- spheres
#: relative tolerance on s_n1 = O/R per camera (perspective 500 px; ξ = 0.8 / fish-eye ~200 px)
SPHERE_RTOL = {'perspective': 5e-4, 'unified': 4e-3, 'fisheye': 4e-3}


def sphere_poses(rng, n=5):
    """Sphere centres in front of the camera, radius 0.1 m."""
    return [np.array([rng.uniform(-.2, .2), rng.uniform(-.15, .15), rng.uniform(.6, 1.0)])
            for _ in range(n)]


@pytest.mark.parametrize('name', ('perspective', 'unified'))
def test_rendered_sphere_centre_from_ellipse_moments(name):
    """measure_blob → s_n1 = O/R (2.56–2.58): 5e-4 / 4e-3 relative (seen 1.4e-4 / 1.1e-3)."""
    rng = np.random.default_rng(4)
    for cO in sphere_poses(rng):
        blob = measure_blob(render(name, Sphere(cO, 0.1)), camera(name))
        assert blob.valid, blob.reason
        s = SphereCentre.from_ellipse_moments(blob.metric, xi_of(name))
        t = SphereCentre().from_geometry(SphereGeometry(cO, 0.1))
        assert np.linalg.norm(s - t) < SPHERE_RTOL[name] * np.linalg.norm(t)


@pytest.mark.parametrize('name', ('perspective', 'unified', 'fisheye'))
def test_rendered_sphere_centre_from_spherical_moments(name):
    """
    measure_spherical_moments → s_n1 = η g_d (2.105), any camera including the fish-eye.

    5e-4 relative (perspective) / 4e-3 (ξ = 0.8, fish-eye); seen 1e-4 / 1.2e-3 / 8.6e-4.
    """
    rng = np.random.default_rng(5)
    for cO in sphere_poses(rng):
        sm = measure_spherical_moments(render(name, Sphere(cO, 0.1)), camera(name))
        assert sm.valid, sm.reason
        s = SphereCentre.from_spherical_moments(sm.m)
        t = SphereCentre().from_geometry(SphereGeometry(cO, 0.1))
        assert np.linalg.norm(s - t) < SPHERE_RTOL[name] * np.linalg.norm(t)
