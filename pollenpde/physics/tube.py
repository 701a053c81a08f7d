r"""The tube interior on a grid: wall outline, fringe front and regions.

Part 4 of the model (reconstructed, see docs/model.md) needs the inside of the tube
tip: the dome of part 1 (:mod:`pollenpde.physics.wall`) on top of a straight shank of
radius a, from the tip (y = 0) back to the shank cut (y = −ℓ). Inside it, the
fringe front of part 3 (:mod:`pollenpde.physics.fringe`), y_f(x) = y_F + f(∣x∣),
meets the wall at the distance d_F behind the tip, y_F = −d_F, where the wall
radius is the fringe half-width L. It splits the interior into

- the **clear zone** above the front (inside the cone and the dome),
- the **fringe band** below the front, within the vertical distance W of it,
- the **shank** further back.

:class:`TubeGeometry` rasterises this onto a py-pde
:class:`~pde.grids.CartesianGrid` over [−a, a] × [−ℓ, 0] (the paper's 2-D
section; areas and volumes per µm of depth) or a
:class:`~pde.grids.CylindricalSymGrid` over r ∈ [0, a], z ∈ [−ℓ, 0] (the
axisymmetric tube). Axis 0 of either grid is the lateral coordinate (x or r),
axis 1 the axial one (y or z). A cell belongs to the domain if its centre lies
inside the wall. Face areas and cell volumes come from the grid, so the same
finite-volume code serves both geometries.

Lengths in µm.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.checks import check_choice, check_positive
from ..core.memory import check_memory
from ..numerics.raster import Faces, Raster, domain_faces
from .fringe import FringeFront
from .wall import WallShape

GEOMETRIES = ("cartesian", "axisymmetric")


#: Cells across the tube radius that a grid must have at least.
MIN_CELLS_PER_RADIUS = 4


#: Bytes per grid cell of a vesicle model: masks, faces, the sparse operator and
#: the fill-in of the direct solve (measured as the peak RSS of building and
#: solving the default tube: 1.8 kB at 0.2 and 0.1 µm, 2.0 kB at 0.05 µm).
BYTES_PER_CELL = 2000


def grid_shape(geometry: str, radius: float, shank_length: float, spacing: float):
    """Cells (lateral, axial) of the tube's grid, checked before anything is allocated.

    Raises:
        ValueError: if the spacing leaves fewer than four cells across the
            radius, or if the grid would need more than half of the memory.
    """
    check_choice("geometry", geometry, GEOMETRIES)
    check_positive("spacing", spacing)
    if spacing > radius / MIN_CELLS_PER_RADIUS:
        raise ValueError(
            f"spacing = {spacing} µm is too coarse for the tube of radius {radius:.4g} µm: "
            f"it needs at least {MIN_CELLS_PER_RADIUS} cells across the radius, "
            f"spacing <= {radius / MIN_CELLS_PER_RADIUS:.4g} µm"
        )
    per_radius, num_axial = round(radius / spacing), round(shank_length / spacing)
    num_lateral = 2 * per_radius if geometry == "cartesian" else per_radius
    check_memory(
        f"a vesicle grid of {num_lateral} × {num_axial} cells (spacing {spacing} µm)",
        float(num_lateral) * num_axial * BYTES_PER_CELL,
    )
    return num_lateral, num_axial


class TubeGeometry:
    """The tube interior: wall, fringe front and regions (docs/model.md, part 4).

    Args:
        wall: The dome's shape (part 1); its radius is the tube radius a.
        front: The fringe front (part 3) with half-width L, the wall radius
            at y = −fringe_distance: on the dome, or a on the shank behind a
            short dome.
        fringe_distance: Distance d_F of the front's meeting with the wall
            behind the tip in µm (choice: 5 µm; the fringe starts 1–5 µm
            behind the apex, Lovy-Wheeler et al. 2005).
        band_width: Vertical width W of the fringe band in µm (choice: 5 µm).
        shank_length: Length ℓ of tube from the tip to the shank cut in µm
            (choice: 40 µm).
    """

    def __init__(
        self,
        wall: WallShape,
        front: FringeFront,
        *,
        fringe_distance: float = 5.0,
        band_width: float = 5.0,
        shank_length: float = 40.0,
    ):
        self.wall = wall
        self.front = front
        self.fringe_distance = check_positive("fringe_distance", fringe_distance)
        self.band_width = check_positive("band_width", band_width)
        self.shank_length = check_positive("shank_length", shank_length)
        if shank_length <= fringe_distance + front.depth + band_width:
            raise ValueError(
                f"shank_length = {shank_length} µm must exceed the fringe's reach "
                f"{fringe_distance + front.depth + band_width:.4g} µm"
            )
        expected = self.wall_radius(-fringe_distance)
        if not math.isclose(front.length, expected, rel_tol=1e-6):
            raise ValueError(
                f"the front's half-width {front.length:.6g} µm must be the wall radius "
                f"{expected:.6g} µm at y = -fringe_distance; use TubeGeometry.from_parts"
            )

    @classmethod
    def fringe_half_width(cls, wall: WallShape, fringe_distance: float) -> float:
        """The wall radius at y = −fringe_distance, the half-width L of the front (µm):
        on the dome, or the tube radius a where d_F lies behind it."""
        return float(np.interp(-fringe_distance, wall.z[::-1], wall.r[::-1]))

    @property
    def radius(self) -> float:
        """Tube radius a in µm."""
        return self.wall.radius

    def wall_radius(self, axial) -> np.ndarray:
        """Distance of the wall from the axis at axial position y (µm): the dome, then a."""
        axial = np.asarray(axial, dtype=float)
        dome = np.interp(axial, self.wall.z[::-1], self.wall.r[::-1], left=self.radius)
        return np.where(axial > 0, np.nan, dome)

    def front_position(self, lateral) -> np.ndarray:
        """y_f(∣x∣) = −d_F + f(∣x∣), continued flat beyond the half-width L (µm)."""
        distance = np.minimum(np.abs(lateral), self.front.length)
        return -self.fringe_distance + self.front(distance)

    def height_above_front(self, lateral, axial) -> np.ndarray:
        """y − y_f(∣x∣): positive in the clear zone, negative below the front (µm)."""
        return np.asarray(axial) - self.front_position(lateral)

    @property
    def shank_middle(self) -> float:
        """y halfway between the fringe band's end and the shank cut (µm), where the
        shank's developed streaming is measured."""
        top = -(self.fringe_distance + self.front.depth + self.band_width)
        return 0.5 * (top - self.shank_length)

    def zones(self, lateral, axial, width: float) -> tuple[np.ndarray, np.ndarray]:
        """Smooth weights (below the front, in the band) at points (µm), each
        ½(1 + tanh(·/width)) of the distance past its edge: 1 below the fringe
        front and 0 in the clear zone; 1 in the fringe band and 0 in the shank."""
        height = self.height_above_front(lateral, axial)
        below_front = 0.5 * (1 - np.tanh(height / width))
        in_band = 0.5 * (1 + np.tanh((height + self.band_width) / width))
        return below_front, in_band

    def make_grid(self, geometry: str, spacing: float):
        """A grid over the tube with cells of about `spacing` µm.

        Args:
            geometry: ``"cartesian"`` (2-D section, x ∈ [−a, a]) or
                ``"axisymmetric"`` (r ∈ [0, a]).
            spacing: Requested cell size in µm; the actual one divides the
                extents exactly.
        """
        from pde import CartesianGrid, CylindricalSymGrid  # (py-pde only where grids are made)

        a, length = self.radius, self.shank_length
        num_lateral, num_axial = grid_shape(geometry, a, length, spacing)
        if geometry == "cartesian":
            return CartesianGrid([(-a, a), (-length, 0.0)], [num_lateral, num_axial])
        return CylindricalSymGrid(a, (-length, 0.0), (num_lateral, num_axial))

    def rasterize(self, grid) -> Raster:
        """Domain mask, regions, cell volumes and the faces of the domain on `grid`."""
        from pde import CartesianGrid, CylindricalSymGrid

        cylindrical = isinstance(grid, CylindricalSymGrid)
        if not (cylindrical or (isinstance(grid, CartesianGrid) and grid.dim == 2)):
            raise ValueError("grid must be a 2-D CartesianGrid or a CylindricalSymGrid")
        lateral, axial = (np.asarray(c) for c in grid.axes_coords)
        lat, ax = np.meshgrid(lateral, axial, indexing="ij")
        with np.errstate(invalid="ignore"):
            mask = np.abs(lat) < self.wall_radius(ax)
        height = self.height_above_front(lat, ax)
        clear = mask & (height > 0)
        fringe = mask & ~clear & (height > -self.band_width)
        regions = {"clear_zone": clear, "fringe": fringe, "shank": mask & ~clear & ~fringe}
        index = np.full(grid.shape, -1, dtype=np.int64)
        index[mask] = np.arange(mask.sum())
        per_axis = [np.broadcast_to(v, (n,)) for v, n in zip(grid.cell_volume_data, grid.shape)]
        volume = per_axis[0][:, None] * per_axis[1][None, :]

        interior, boundary = domain_faces(grid, mask, index, cylindrical)
        is_cut = (
            (boundary.axis == 1)
            & (boundary.sign < 0)
            & np.isclose(boundary.axial, -self.shank_length)
        )
        wall = boundary.subset(~is_cut)
        arc_length, on_dome, projection = self._wall_contact(wall)
        return Raster(
            grid=grid,
            domain_mask=mask,
            regions=regions,
            height=height,
            cell_volume=volume[mask].copy(),
            interior=interior,
            wall=wall,
            wall_arc_length=arc_length,
            on_dome=on_dome,
            wall_projection=projection,
            cut=boundary.subset(is_cut),
        )

    def _wall_contact(self, faces: Faces):
        """(arc length s of the nearest wall point, whether it lies on the dome, ν·n) of
        each wall face; below the dome's end the wall is the shank, r = a, whose s is
        S + the axial distance below the end and whose normal is radial."""
        shape = self.wall
        s_fine = np.linspace(0, shape.arc_length, 4001)
        r_fine = np.interp(s_fine, shape.s, shape.r)
        z_fine = np.interp(s_fine, shape.s, shape.z)
        phi_fine = np.interp(s_fine, shape.s, shape.phi)
        distance = np.abs(faces.lateral)
        arc_length = shape.arc_length + shape.z[-1] - faces.axial
        projection = np.where(faces.axis == 0, 1.0, 0.0)
        on_dome = faces.axial > shape.z[-1]
        for k in np.flatnonzero(on_dome):
            nearest = np.argmin((r_fine - distance[k]) ** 2 + (z_fine - faces.axial[k]) ** 2)
            arc_length[k] = s_fine[nearest]
            # outward normal of the meridian: (sin φ, cos φ), mirrored for x < 0
            side = 1.0 if faces.lateral[k] >= 0 else -1.0
            normal = (side * math.sin(phi_fine[nearest]), math.cos(phi_fine[nearest]))
            projection[k] = max(0.0, normal[faces.axis[k]] * faces.sign[k])
        return arc_length, on_dome, projection
