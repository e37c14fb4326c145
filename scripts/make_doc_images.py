"""Regenerate the README's rendered frames (docs/images/): one scene through every camera model."""

from pathlib import Path

import cv2
import numpy as np

from vs_ros.core.cameras.factory import make_camera
from vs_ros.core.geometry import se3
from vs_ros.core.sim.render import Renderer
from vs_ros.core.sim.scene import Circle3D, Line3D, PointSet, Scene, Sphere

OUT = Path(__file__).resolve().parents[1] / 'docs' / 'images'
CAMERAS = {
    'perspective': {'model': 'perspective', 'fu': 200.0},
    'hyperbolic mirror (unified, xi = 0.8)': {'model': 'hyperbolic', 'fu': 150.0, 'xi': 0.8},
    'parabolic mirror (xi = 1), dead zone': {'model': 'paracatadioptric', 'fu': 110.0,
                                             'dead_zone_px': 20.0},
    'equidistant fish-eye': {'model': 'equidistant', 'fu': 110.0},
}


def scene() -> Scene:
    """Return a grid of dots, a sphere, a circle and a line, in front of the camera."""
    g = np.linspace(-1.5, 1.5, 9)
    pts = np.array([[x, y, 0.0] for x in g for y in g])
    return Scene([PointSet(pts, radius=0.02), Sphere([0.3, -0.2, -0.4], 0.25),
                  Circle3D([-0.6, 0.5, -0.2], [0, 0, 1], 0.3, width=0.02),
                  Line3D([0.0, 0.9, -0.1], [1.0, 0.2, 0.0], length=2.0, width=0.02)])


def main() -> None:
    """Render and save one tile per camera and the 2×2 mosaic."""
    OUT.mkdir(parents=True, exist_ok=True)
    oTc = se3.inv(se3.pose_from_tu([0.1, 0.0, 0.9], [0.15, -0.1, 0.2]))
    tiles = []
    for title, spec in CAMERAS.items():
        cam = make_camera({'width': 480, 'height': 360, **spec})
        img = Renderer(cam, scene(), dot_radius_px=2.5).render(oTc)
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
        cv2.putText(img, title, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 200, 255), 1,
                    cv2.LINE_AA)
        tiles.append(img)
    mosaic = np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])
    cv2.imwrite(str(OUT / 'cameras.png'), mosaic)
    print(OUT / 'cameras.png')


if __name__ == '__main__':
    main()
