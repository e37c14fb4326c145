"""
Write reference.json: the reference ellipses and lines of test/data/ellipses and test/data/lines.

Made with OpenCV primitives that are not the code under test (MANIFEST.md):
Canny edge pixels (thresholds 50/150, L2 gradient) farther than 3 px from the
image border, then ``cv2.fitEllipse`` (algebraic least squares) for the
ellipse photos, and for the line photos ``cv2.fitLine`` (L2) of the Canny
pixels within 3 px of each line a human marked coarsely (:data:`COARSE`:
two points read off the photo, checked against ``cv2.HoughLinesP``).  Canny's
pixels are integer positions on the bright side of the step; the fitted
curve is within about ±½ px of the true edge, which the tests allow for.
``circle.png`` is referenced by its drawing (``circle.fig``), not by this.
Run: ``python test/data/ellipses/make_reference.py``.
"""

import json
import os

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
LINES = os.path.join(HERE, '..', 'lines')
#: per line photo: the edges a human marked, two points (u, v) each (coarse, ±2 px)
COARSE = {'line_0001.png': [[[113, 0], [319, 255]]],
          'line_0017.png': [[[35, 0], [245, 255]], [[320, 4], [351, 242]]],
          'line_0033.png': [[[122, 0], [167, 255]], [[173, 0], [208, 207]]]}


def edge_pixels(g: np.ndarray) -> np.ndarray:
    """Return Canny's edge pixels (K, 2) as (u, v), the 3 px next to the border left out."""
    e = cv2.Canny(g, 50, 150, L2gradient=True)
    e[:3], e[-3:], e[:, :3], e[:, -3:] = 0, 0, 0, 0
    v, u = np.nonzero(e)
    return np.column_stack([u, v]).astype(np.float32)


def main() -> None:
    """Fit and write the references."""
    out = {'ellipses': {}, 'lines': {}}
    for f in sorted(os.listdir(HERE)):
        if f.startswith('ellipse-1_') and f.endswith('.png'):
            p = edge_pixels(cv2.imread(os.path.join(HERE, f), cv2.IMREAD_GRAYSCALE))
            (cu, cv), (w, h), ang = cv2.fitEllipse(p)
            out['ellipses'][f] = {'centre': [cu, cv], 'axes': [w / 2, h / 2],
                                  'angle_deg': ang, 'edge_pixels': int(len(p))}
    for f, marks in COARSE.items():
        p = edge_pixels(cv2.imread(os.path.join(LINES, f), cv2.IMREAD_GRAYSCALE))
        refs = []
        for a, b in marks:
            a, b = np.asarray(a, float), np.asarray(b, float)
            d = (b - a) / np.linalg.norm(b - a)
            near = p[np.abs((p - a) @ np.array([-d[1], d[0]])) <= 3.0]
            du, dv, u0, v0 = cv2.fitLine(near, cv2.DIST_L2, 0, 0.01, 0.01).ravel()
            refs.append({'coarse': [a.tolist(), b.tolist()], 'point': [float(u0), float(v0)],
                         'direction': [float(du), float(dv)], 'edge_pixels': int(len(near))})
        out['lines'][f] = refs
    with open(os.path.join(HERE, 'reference.json'), 'w') as fh:
        json.dump(out, fh, indent=1, default=float)
        fh.write('\n')


if __name__ == '__main__':
    main()
