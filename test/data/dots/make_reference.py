"""
Build the independent dot reference of a real clip (test/data/dots/MANIFEST.md: its use).

Not the code under test: no vs_ros import.  A human gives each dot's
approximate position (±3 px) in the first frame, in the target's id order;
every frame then, for each dot, in a window of ``WIN`` px around its position
in the previous frame (a hand-given region of interest, propagated):

1. the window is upsampled ×4 (bilinear) and thresholded at the *half level*
   between its dark level (10th percentile) and the dot's bright level (the
   maximum within ``PEAK`` px of the predicted position, a radius that grows
   by ``PEAK`` for every frame the dot was missed);
2. the connected blob holding that brightest pixel is taken (the level is
   raised by steps of 10 % up to 90 % while the blob reaches the window's edge: a
   bright background next to the dot), its outer
   contour (the half-level isophote, to a quarter pixel) is fitted with an
   ellipse (``cv2.fitEllipse``, least squares, Fitzgibbon 1999);
3. the reference is the ellipse's centre, in the project's pixel convention
   (pixel centres at integers); a blob whose area differs from the dot's
   area in the previous frame by more than ``AREA_JUMP``, or that another dot
   of the frame already took, is not the dot (the cell is left blank).

The output CSV has one row per frame: ``frame,u0,v0,u1,v1,...`` (blank when
the window holds no blob).  Usage::

    python make_reference.py 'DIR/image.%04d.pgm' FIRST LAST OUT.csv u,v u,v ...
"""

import sys

import cv2
import numpy as np

WIN = 22
PEAK = 5
AREA_JUMP = 1.6
UP = 4


def centre(img, u, v, area=None, peak=6):
    """Return the reference ``(u, v, area)`` of the dot near ``(u, v)``, or None."""
    H, W = img.shape
    u0, v0 = max(int(round(u)) - WIN, 0), max(int(round(v)) - WIN, 0)
    u1, v1 = min(int(round(u)) + WIN + 1, W), min(int(round(v)) + WIN + 1, H)
    win = img[v0:v1, u0:u1].astype(np.float32)
    # the dot's bright level: the brightest pixel within PEAK px of where it was
    yy, xx = np.mgrid[v0:v1, u0:u1]
    near = np.hypot(xx - u, yy - v) <= peak
    if not near.any():
        return None
    k = np.argmax(np.where(near, win, -1))
    py, px = np.unravel_index(k, win.shape)
    dark, bright = np.percentile(win, 10), win[py, px]
    if bright - dark < 20:
        return None
    big = cv2.resize(win, None, fx=UP, fy=UP, interpolation=cv2.INTER_LINEAR)
    seed = (int(px * UP + UP // 2), int(py * UP + UP // 2))
    for frac in (0.5, 0.6, 0.7, 0.8, 0.9):      # raise the level until the blob stands alone
        mask = (big > dark + frac * (bright - dark)).astype(np.uint8)
        n, lab = cv2.connectedComponents(mask)
        if lab[seed[1], seed[0]] == 0:
            return None
        blob = (lab == lab[seed[1], seed[0]]).astype(np.uint8)
        ys, xs = np.nonzero(blob)
        if xs.min() > 0 and ys.min() > 0 and xs.max() < big.shape[1] - 1 \
                and ys.max() < big.shape[0] - 1:
            break
    else:
        return None
    contours, _ = cv2.findContours(blob, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    c = max(contours, key=len)
    if len(c) < 12:
        return None
    a = float(blob.sum()) / UP ** 2
    if area is not None and not area / AREA_JUMP <= a <= area * AREA_JUMP:
        return None                      # not the same blob as in the last frame
    (cx, cy), _, _ = cv2.fitEllipse(c.astype(np.float32))
    # upsampled pixel k covers original ((k + 1/2) / UP - 1/2)
    return (cx + 0.5) / UP - 0.5 + u0, (cy + 0.5) / UP - 0.5 + v0, a


def main(argv):
    pattern, first, last, out = argv[0], int(argv[1]), int(argv[2]), argv[3]
    pos = [tuple(float(x) for x in p.split(',')) for p in argv[4:]]
    rows = []
    vel = [(0.0, 0.0)] * len(pos)
    areas = [None] * len(pos)
    missed = [0] * len(pos)
    for f in range(first, last + 1):
        img = cv2.imread(pattern % f, cv2.IMREAD_GRAYSCALE)
        row = [str(f)]
        found = []
        for k, (u, v) in enumerate(pos):
            # constant velocity from the two previous frames (a hand-held target)
            pu, pv = u + vel[k][0], v + vel[k][1]
            c = centre(img, pu, pv, areas[k], min(PEAK * (1 + missed[k]), WIN - 4))
            taken = [q for q in found if c is not None and np.hypot(c[0] - q[0], c[1] - q[1]) < 2]
            if c is None or taken:
                row += ['', '']
                vel[k] = (0.0, 0.0)
                missed[k] += 1
            else:
                missed[k] = 0
                vel[k] = (c[0] - u, c[1] - v)
                pos[k], areas[k] = c[:2], c[2]
                found.append(c)
                row += [f'{c[0]:.3f}', f'{c[1]:.3f}']
        rows.append(','.join(row))
    n = len(pos)
    head = 'frame,' + ','.join(f'u{k},v{k}' for k in range(n))
    with open(out, 'w') as fh:
        fh.write(head + '\n' + '\n'.join(rows) + '\n')


if __name__ == '__main__':
    main(sys.argv[1:])
