"""
Fiducial tags as scene objects: real tag bitmaps on a plane, ray cast through any camera.

A :class:`TagBoard` holds one or more tags of one dictionary on the plane
``z = 0`` of the object frame, their printed faces towards ``−z`` (the side a
camera at the default desired pose ``cTo = (0, 0, d, 0, 0, 0)`` sees).  Tag
``k`` has its centre at ``(x_k, y_k)``, side ``s_k`` (the outer edge of its
black border, as AprilTag and OpenCV measure it) and an in-plane rotation
``θ_k`` about ``+z``; with ``θ = 0`` the printed columns run along ``+x`` and
the rows along ``+y``, so the tag reads upright in the camera image.  Each
tag is drawn with ``margin`` white cells around it (the quiet zone detectors
need); the rest of the plane is not drawn (the renderer's background).

Points: the four outer corners of every tag in OpenCV's order (the printed
top-left, top-right, bottom-right, bottom-left), tag after tag —
:attr:`TagBoard.corners_o`, and ``ground_truth`` gives their exact image
(:class:`~.scene.PointsTruth`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vs_ros.core.cameras.base import CameraModel
from vs_ros.core.vision.tags import dictionary, tag_bitmap, tag_cells

from .scene import _project_where_seen, _to_camera, _unit, PointsTruth
from .textures import TexturedSquares

__all__ = ['TagSpec', 'TagBoard', 'CORNER_SIGNS']

#: corner k of a tag = centre + s/2 (σx ex + σy ey), OpenCV order TL, TR, BR, BL
CORNER_SIGNS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


@dataclass(frozen=True)
class TagSpec:
    """One tag: id, centre ``(x, y)`` on the plane (m), side (m), in-plane rotation (rad)."""

    id: int  # noqa: A003 - the tag id
    x: float
    y: float
    side: float
    angle: float = 0.0

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """Return ``ex`` (printed columns) and ``ey`` (printed rows) in the object frame."""
        c, s = np.cos(self.angle), np.sin(self.angle)
        return np.array([c, s, 0.0]), np.array([-s, c, 0.0])

    def corners(self) -> np.ndarray:
        """Return the four outer corners in OpenCV order, shape 4 × 3."""
        ex, ey = self.axes()
        ctr = np.array([self.x, self.y, 0.0])
        return ctr + 0.5 * self.side * (CORNER_SIGNS[:, :1] * ex + CORNER_SIGNS[:, 1:] * ey)


def _squares_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test for two convex quadrilaterals (4, 2)."""
    for poly in (a, b):
        for k in range(4):
            e = poly[(k + 1) % 4] - poly[k]
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + 1e-12 or pb.max() <= pa.min() + 1e-12:
                return False
    return True


class TagBoard:
    """Tags of one dictionary on a plane (see the module docstring)."""

    def __init__(self, dictionary_name: str, tags, margin: int = 1, black: float = 0.0,
                 white: float = 255.0, back: float = 255.0):
        """``tags``: :class:`TagSpec` or ``(id, x, y, side[, angle])`` tuples (at least one)."""
        dictionary(dictionary_name)             # validates the name
        self.dictionary_name = str(dictionary_name).strip().lower()
        specs = [t if isinstance(t, TagSpec) else TagSpec(int(t[0]), *map(float, t[1:]))
                 for t in tags]
        if not specs:
            raise ValueError('a tag board needs at least one tag')
        ids = [t.id for t in specs]
        if len(set(ids)) != len(ids):
            raise ValueError(f'tag ids must be distinct, got {ids}')
        for t in specs:
            if not (np.isfinite([t.x, t.y, t.side, t.angle]).all() and t.side > 0):
                raise ValueError(f'tag {t.id}: centre, angle must be finite and side > 0')
        for v, name in ((black, 'black'), (white, 'white'), (back, 'back')):
            if not 0 <= float(v) <= 255:
                raise ValueError(f'{name} must be in [0, 255], got {v}')
        if int(margin) != margin or not 1 <= margin <= 8:
            raise ValueError(f'margin must be an integer number of cells in [1, 8], got {margin}')
        self.tags = tuple(specs)
        self.margin = int(margin)
        self.black, self.white, self.back = float(black), float(white), float(back)
        self.cells = tag_cells(self.dictionary_name)
        # textures (validates every id against the dictionary), then the quiet zones overlap
        self._tex = np.stack([self._texture(t.id) for t in specs])
        outer = [self._outline(t)[:, :2] for t in specs]
        for i in range(len(specs)):
            for j in range(i + 1, len(specs)):
                if _squares_overlap(outer[i], outer[j]):
                    raise ValueError(f'tags {specs[i].id} and {specs[j].id} overlap (with their '
                                     f'{self.margin}-cell white margins)')

    def _texture(self, tag_id: int) -> np.ndarray:
        bm = tag_bitmap(self.dictionary_name, tag_id, self.margin).astype(float) / 255.0
        return self.black + bm * (self.white - self.black)

    def _outline(self, t: TagSpec) -> np.ndarray:
        """Corners (4, 3) of the drawn square, margin included."""
        ex, ey = t.axes()
        half = 0.5 * t.side * (1.0 + 2.0 * self.margin / self.cells)
        ctr = np.array([t.x, t.y, 0.0])
        return ctr + half * (CORNER_SIGNS[:, :1] * ex + CORNER_SIGNS[:, 1:] * ey)

    @classmethod
    def single(cls, dictionary_name: str, tag_id: int, side: float, **kw) -> 'TagBoard':
        """One tag of side ``side`` centred at the origin."""
        return cls(dictionary_name, [TagSpec(int(tag_id), 0.0, 0.0, float(side))], **kw)

    @property
    def ids(self) -> tuple[int, ...]:
        """Return the tag ids, in board order."""
        return tuple(t.id for t in self.tags)

    def __len__(self) -> int:
        """Return the number of points (4 corners per tag)."""
        return 4 * len(self.tags)

    @property
    def corners_o(self) -> np.ndarray:
        """Return every tag's corners ``(4N, 3)``, tag after tag, OpenCV order."""
        return np.concatenate([t.corners() for t in self.tags])

    points_o = corners_o

    def points_in_camera(self, oTc) -> np.ndarray:
        """``cP`` of the corners ``(4N, 3)``."""
        return _to_camera(oTc, self.corners_o)

    in_camera = points_in_camera

    def primitives(self, oTc, foreground: float = 255.0):
        """One group of textured squares (tag bitmaps with their margins)."""
        cTo = np.linalg.inv(np.asarray(oTc, dtype=float))
        Rc, tc = cTo[:3, :3], cTo[:3, 3]
        o, ex, ey, cell = [], [], [], []
        for t in self.tags:
            a, b = t.axes()
            o.append(Rc @ self._outline(t)[0] + tc)
            ex.append(Rc @ a)
            ey.append(Rc @ b)
            cell.append(t.side / self.cells)
        return [TexturedSquares(o, ex, ey, cell, self._tex, back=self.back)]

    def ground_truth(self, camera: CameraModel, oTc) -> PointsTruth:
        """Exact corner projections; ``visible`` = imaged, inside the image, printed face seen."""
        cP = self.points_in_camera(oTc)
        uv, seen = _project_where_seen(camera, cP)
        inside = seen & camera.in_image(np.where(seen[:, None], uv, -1e9))
        cTo = np.linalg.inv(np.asarray(oTc, dtype=float))
        front_n = -cTo[:3, 2]                          # the printed face's normal (−z_o)
        facing = (cP @ front_n) < 0
        return PointsTruth(cP, uv, seen, inside & facing, _unit(cP))
