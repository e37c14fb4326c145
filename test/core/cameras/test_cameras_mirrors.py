"""Mirror table (thesis Table 1.2) and the generalised focal (thesis §1.1.4)."""

import numpy as np
import pytest

from vs_ros.core.cameras.mirrors import generalised_focal, mirror_parameters, mirror_shape
from vs_ros.core.cameras.unified import UnifiedCamera


def test_table_1_2_hand_computed_values():
    # d_m = 3, f_m = 2: √(d² + 4f²) = 5
    assert mirror_parameters('hyperboloid', 2.0, 3.0) == pytest.approx((0.6, 1.4))
    assert mirror_parameters('ellipsoid', 2.0, 3.0) == pytest.approx((0.6, -0.2))
    assert mirror_shape('hyperboloid', 2.0, 3.0) == pytest.approx((0.5, np.sqrt(2.0)))
    assert mirror_shape('ellipsoid', 2.0, 3.0) == pytest.approx((4.5, np.sqrt(18.0)))
    # d_m = 5, f_m = 6: √(25 + 144) = 13
    assert mirror_parameters('hyperboloid', 6.0, 5.0) == pytest.approx((5 / 13, 17 / 13))
    assert mirror_parameters('paraboloid', 0.25) == pytest.approx((1.0, 1.5))


@pytest.mark.parametrize('kind', ['hyperboloid', 'ellipsoid'])
def test_semi_axes_put_the_foci_d_m_apart(kind):
    for d, f in [(3.0, 2.0), (0.1, 0.02), (1.0, 5.0)]:
        lz, lxy = mirror_shape(kind, f, d)
        c2 = lz ** 2 + lxy ** 2 if kind == 'hyperboloid' else lz ** 2 - lxy ** 2
        assert np.sqrt(c2) == pytest.approx(d / 2)   # foci at 0 and ±d_m


def _mirror_points(kind, f, d, p):
    """Where the ray t·p (t > 0) from the viewpoint meets the mirror of Table 1.2."""
    if kind == 'paraboloid':
        return (2 * f / (1 - p[:, 2]))[:, None] * p
    lz, lxy = mirror_shape(kind, f, d)
    c = -d / 2 if kind == 'hyperboloid' else d / 2   # (z + c)/l_z in the surface equation
    s = -1.0 if kind == 'hyperboloid' else 1.0
    a = p[:, 2] ** 2 / lz ** 2 + s * (1 - p[:, 2] ** 2) / lxy ** 2
    b = 2 * c * p[:, 2] / lz ** 2
    q = c ** 2 / lz ** 2 - 1
    disc = np.sqrt(b ** 2 - 4 * a * q)
    roots = np.stack([(-b - disc) / (2 * a), (-b + disc) / (2 * a)], axis=1)
    z = roots * p[:, 2:3]
    keep = (roots > 0) & ((z < d / 2) if kind == 'hyperboloid' else True)
    return np.where(keep, roots, np.inf).min(axis=1)[:, None] * p


@pytest.mark.parametrize('kind,d,f', [('hyperboloid', 3.0, 2.0), ('hyperboloid', 0.2, 0.03),
                                      ('ellipsoid', 3.0, 2.0), ('paraboloid', None, 0.04)])
def test_ray_traced_mirror_matches_the_unified_model(kind, d, f):
    """
    Compare a ray-traced mirror with the unified model.

    Reflect rays aimed at the viewpoint off the mirror into the camera (at the other focus;
    orthographic along z for the paraboloid) and compare with |φ − ξ|·(unified image).
    """
    xi, phi = mirror_parameters(kind, f, d)
    rng = np.random.default_rng(4)
    ang = rng.uniform(0.05, 1.5, 200)
    az = rng.uniform(-np.pi, np.pi, 200)
    p = np.stack([np.sin(ang) * np.cos(az), np.sin(ang) * np.sin(az), np.cos(ang)], axis=1)
    if kind == 'paraboloid':
        p[:, 2] *= -1          # Table 1.2 writes this mirror with the camera on −z
    m = _mirror_points(kind, f, d, p)
    if kind == 'hyperboloid':
        img = m[:, :2] / (d - m[:, 2:])          # pinhole at (0, 0, d) looking down
    elif kind == 'ellipsoid':
        img = m[:, :2] / (m[:, 2:] + d)          # pinhole at (0, 0, −d) looking up
    else:
        img = m[:, :2]                           # orthographic, unit magnification
    model_p = p.copy()
    if kind == 'paraboloid':
        model_p[:, 2] *= -1
    x = UnifiedCamera.from_mirror(kind, f, d, f=1.0, l_u=1.0).project_metric(model_p)
    assert np.linalg.norm(img, axis=1) == pytest.approx(
        abs(phi - xi) * np.linalg.norm(x, axis=1), rel=1e-9)
    # same radial direction, even for the ellipsoid where φ − ξ < 0
    cosang = np.sum(img * x, axis=1) / np.linalg.norm(img, axis=1) / np.linalg.norm(x, axis=1)
    np.testing.assert_allclose(cosang, 1.0, atol=1e-9)


def test_from_mirror_generalised_focal():
    cam = UnifiedCamera.from_mirror('paraboloid', 0.02, f=1.0, l_u=20000.0, l_v=21000.0,
                                    width=800, height=600)
    assert (cam.xi, cam.phi) == pytest.approx((1.0, 1.04))
    assert cam.intrinsics.fu == pytest.approx(2 * 0.02 * 20000.0)   # fu = 2 f_m f l_u
    assert cam.intrinsics.fv == pytest.approx(2 * 0.02 * 21000.0)
    assert (cam.intrinsics.u0, cam.intrinsics.v0) == (399.5, 299.5)
    hyp = UnifiedCamera.from_mirror('hyperboloid', 2.0, 3.0, f=0.008, l_u=1e5)
    assert hyp.intrinsics.fu == pytest.approx(0.8 * 0.008 * 1e5)     # (φ − ξ) f l_u
    assert generalised_focal(0.6, -0.2, 0.008, 1e5) == pytest.approx(0.8 * 800)


@pytest.mark.parametrize('args,match', [
    (('cone', 1.0, 1.0), 'unknown mirror'),
    (('hyperboloid', 1.0), 'needs d_m'),
    (('paraboloid', 1.0, 2.0), 'no d_m'),
    (('ellipsoid', -1.0, 2.0), 'f_m'),
    (('ellipsoid', 1.0, float('nan')), 'd_m'),
    (('hyperboloid', True, 1.0), 'number'),
])
def test_mirror_errors(args, match):
    with pytest.raises(ValueError, match=match):
        mirror_parameters(*args)
