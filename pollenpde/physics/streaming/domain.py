"""The tube's interior as a finite-element mesh of its meridian (docs/model.md, part 7).

The half-plane r ≥ 0 (or x ≥ 0 of the 2-D section) inside the wall, from the
pole (0, 0) to the shank cut z = −ℓ: its sides are the cut, the wall (the
shank, r = a, then the dome's meridian up to the pole) and the axis. The
wall's meridian is sampled every quarter of the mesh size, so the polygon lies
within 3·10⁻⁴ µm of the SI dome at the default 0.4 µm.
"""

from __future__ import annotations

import numpy as np

from ...numerics.stokes import MeridianMesh
from ..tube import TubeGeometry

#: Wall samples per mesh size along the meridian.
WALL_SAMPLES = 4


def _line(start, end, size: float) -> np.ndarray:
    count = max(int(np.ceil(np.hypot(*np.subtract(end, start)) / size)), 1)
    return np.linspace(start, end, count + 1)


def tube_mesh(geometry: TubeGeometry, size: float) -> MeridianMesh:
    """The meridian of `geometry`'s tube, triangulated with edges of about `size` µm;
    boundaries ``"cut"``, ``"wall"`` and ``"axis"``."""
    wall, a, length = geometry.wall, geometry.radius, geometry.shank_length
    dome_end = wall.z[-1]
    count = max(int(np.ceil(WALL_SAMPLES * wall.arc_length / size)), 8)
    s = np.linspace(wall.arc_length, 0, count + 1)
    dome = np.stack([np.interp(s, wall.s, wall.r), np.interp(s, wall.s, wall.z)], axis=1)
    dome[0] = (a, dome_end)
    shank = _line((a, -length), (a, dome_end), size)
    return MeridianMesh.triangulate(
        {
            "cut": _line((0.0, -length), (a, -length), size),
            "wall": np.concatenate([shank[:-1], dome]),
            "axis": _line((0.0, 0.0), (0.0, -length), size),
        },
        size,
    )
