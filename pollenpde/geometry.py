r"""The tube interior on a grid: wall outline, fringe front and regions.

Part 4 of the model (reconstructed, see docs/model.md) needs the inside of the tube
tip: the dome of part 1 (:mod:`pollenpde.wall`) on top of a straight shank of
radius a, from the tip (y = 0) back to the shank cut (y = −ℓ). Inside it, the
fringe front of part 3 (:mod:`pollenpde.fringe`), y_f(x) = y_F + f(∣x∣),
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
from dataclasses import dataclass

import numpy as np
from pde import CartesianGrid, CylindricalSymGrid
from pde.grids.base import GridBase
from scipy import ndimage
from scipy.interpolate import RegularGridInterpolator

from ._validation import check_choice, check_positive
from .fringe import FringeFront
from .parameters import check_memory
from .wall import WallShape

GEOMETRIES = ("cartesian", "axisymmetric")


@dataclass(frozen=True)
class Faces:
    """A set of cell faces of the domain.

    Attributes:
        cell: Domain index of the cell on the low side (interior faces) or of
            the only domain cell (boundary faces).
        neighbor: Domain index of the cell on the high side (interior faces);
            −1 for boundary faces.
        axis: 0 for faces normal to the lateral axis, 1 for the axial axis.
        sign: +1 if the face's normal (pointing out of `cell`) is along +axis.
        area: Face area in µm² (per µm of depth on a Cartesian grid).
        distance: Distance between the two cell centres in µm (interior faces).
        lateral, axial: Position of the face centre in µm.
    """

    cell: np.ndarray
    neighbor: np.ndarray
    axis: np.ndarray
    sign: np.ndarray
    area: np.ndarray
    distance: np.ndarray
    lateral: np.ndarray
    axial: np.ndarray

    def __len__(self) -> int:
        return len(self.cell)

    def subset(self, selection) -> Faces:
        """The faces selected by a boolean or index array."""
        return Faces(*(getattr(self, name)[selection] for name in self.__dataclass_fields__))


@dataclass(frozen=True)
class Raster:
    """The tube rasterised on one grid.

    Attributes:
        grid: The py-pde grid.
        domain_mask: Boolean array of the grid's shape, True inside the wall.
        regions: Boolean arrays ``"clear_zone"``, ``"fringe"``, ``"shank"``
            (disjoint, together the domain).
        height: Height above the front, y − y_f(∣x∣), at the cell centres (µm).
        cell_volume: Volume of each domain cell in µm³ (µm² per µm of depth
            on a Cartesian grid), in domain order.
        interior: Faces between two domain cells.
        wall: Faces between a domain cell and the outside (not the cut).
        wall_arc_length: Arc length s of the nearest wall point of each wall
            face (µm); NaN on the shank.
        wall_projection: ν·n of the wall's outward normal ν and the face's
            normal n (≥ 0), so that a flux density j across the wall gives
            j ν·n A through the face.
        cut: Faces on the shank cut y = −ℓ.
    """

    grid: GridBase
    domain_mask: np.ndarray
    regions: dict
    height: np.ndarray
    cell_volume: np.ndarray
    interior: Faces
    wall: Faces
    wall_arc_length: np.ndarray
    wall_projection: np.ndarray
    cut: Faces

    @property
    def on_dome(self) -> np.ndarray:
        """Which wall faces lie on the dome (where secretion happens)."""
        return np.isfinite(self.wall_arc_length)

    def to_domain(self, data: np.ndarray) -> np.ndarray:
        """Values of a grid-shaped array in the domain cells, in domain order."""
        return np.asarray(data)[self.domain_mask]

    def to_grid(self, values: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """A grid-shaped array with `values` in the domain cells and `fill` elsewhere."""
        data = np.full(self.grid.shape, fill, dtype=np.result_type(values, float))
        data[self.domain_mask] = values
        return data

    def resample(self, values: np.ndarray, onto: Raster) -> np.ndarray:
        """Domain `values` of this raster, interpolated to the domain cells of `onto`.

        Bilinear in the cell centres, with the cells outside this domain
        taking the value of their nearest domain cell, so a finer raster's
        wall cells that lie outside this one's staircase get a value too.
        Points beyond the outermost centres take the edge value: the result
        stays within the range of `values`.
        """
        _, nearest = ndimage.distance_transform_edt(~self.domain_mask, return_indices=True)
        data = self.to_grid(values)[tuple(nearest)]
        axes = [np.asarray(c) for c in self.grid.axes_coords]
        points = np.meshgrid(*onto.grid.axes_coords, indexing="ij")
        inside = [np.clip(p, a[0], a[-1]) for p, a in zip(points, axes, strict=True)]
        interpolate = RegularGridInterpolator(axes, data)
        return interpolate(np.stack(inside, axis=-1))[onto.domain_mask]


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
        front: The fringe front (part 3) with half-width L, which should be
            the wall radius at y = −fringe_distance (see :meth:`from_parts`).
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
        if fringe_distance >= wall.length:
            raise ValueError(
                f"fringe_distance = {fringe_distance} µm must lie on the dome, whose "
                f"length is {wall.length:.4g} µm"
            )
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
        """The wall radius at y = −fringe_distance, the half-width L of the front (µm)."""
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

    def make_grid(self, geometry: str, spacing: float):
        """A grid over the tube with cells of about `spacing` µm.

        Args:
            geometry: ``"cartesian"`` (2-D section, x ∈ [−a, a]) or
                ``"axisymmetric"`` (r ∈ [0, a]).
            spacing: Requested cell size in µm; the actual one divides the
                extents exactly.
        """
        a, length = self.radius, self.shank_length
        num_lateral, num_axial = grid_shape(geometry, a, length, spacing)
        if geometry == "cartesian":
            return CartesianGrid([(-a, a), (-length, 0.0)], [num_lateral, num_axial])
        return CylindricalSymGrid(a, (-length, 0.0), (num_lateral, num_axial))

    def rasterize(self, grid) -> Raster:
        """Domain mask, regions, cell volumes and the faces of the domain on `grid`."""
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

        interior, boundary = _faces(grid, mask, index, cylindrical)
        is_cut = (
            (boundary.axis == 1)
            & (boundary.sign < 0)
            & np.isclose(boundary.axial, -self.shank_length)
        )
        wall = boundary.subset(~is_cut)
        arc_length, projection = self._wall_contact(wall)
        return Raster(
            grid=grid,
            domain_mask=mask,
            regions=regions,
            height=height,
            cell_volume=volume[mask].copy(),
            interior=interior,
            wall=wall,
            wall_arc_length=arc_length,
            wall_projection=projection,
            cut=boundary.subset(is_cut),
        )

    def _wall_contact(self, faces: Faces):
        """Arc length of the nearest dome point and ν·n for each wall face.

        Faces whose nearest wall point lies on the shank get s = NaN.
        """
        shape = self.wall
        s_fine = np.linspace(0, shape.arc_length, 4001)
        r_fine = np.interp(s_fine, shape.s, shape.r)
        z_fine = np.interp(s_fine, shape.s, shape.z)
        phi_fine = np.interp(s_fine, shape.s, shape.phi)
        distance = np.abs(faces.lateral)
        arc_length = np.full(len(faces), np.nan)
        projection = np.zeros(len(faces))
        on_dome = faces.axial > shape.z[-1]
        for k in np.flatnonzero(on_dome):
            nearest = np.argmin((r_fine - distance[k]) ** 2 + (z_fine - faces.axial[k]) ** 2)
            arc_length[k] = s_fine[nearest]
            # outward normal of the meridian: (sin φ, cos φ), mirrored for x < 0
            side = 1.0 if faces.lateral[k] >= 0 else -1.0
            normal = (side * math.sin(phi_fine[nearest]), math.cos(phi_fine[nearest]))
            projection[k] = max(0.0, normal[faces.axis[k]] * faces.sign[k])
        return arc_length, projection


def _face_areas(grid, cylindrical: bool):
    """Areas of the faces normal to axis 0 (at the cell edges) and axis 1 (µm²)."""
    lat_edges, ax_edges = _edges(grid)
    d_lat, d_ax = grid.discretization
    if cylindrical:
        lateral_faces = 2 * np.pi * lat_edges * d_ax  # at r = edge, height Δz
        axial_faces = np.pi * (lat_edges[1:] ** 2 - lat_edges[:-1] ** 2)  # annuli
    else:
        lateral_faces = np.full(lat_edges.shape, d_ax)  # per µm of depth
        axial_faces = np.full(len(lat_edges) - 1, d_lat)
    return lat_edges, ax_edges, lateral_faces, axial_faces


def _edges(grid):
    """Cell edges along both axes of a uniform grid."""
    return [
        np.linspace(low, high, num + 1) for (low, high), num in zip(grid.axes_bounds, grid.shape)
    ]


def _faces(grid, mask, index, cylindrical):
    """Interior faces (between two domain cells) and boundary faces of the domain."""
    lat_edges, ax_edges, lateral_areas, axial_areas = _face_areas(grid, cylindrical)
    lateral, axial = (np.asarray(c) for c in grid.axes_coords)
    d_lat, d_ax = grid.discretization
    padded = np.pad(mask, 1, constant_values=False)
    interior, boundary = [], []
    for axis in (0, 1):
        for sign in (-1, 1):
            # neighbour of every cell in direction `sign` along `axis`
            shifted = np.roll(padded, -sign, axis=axis)[1:-1, 1:-1]
            cells = np.argwhere(mask)
            i, j = cells[:, 0], cells[:, 1]
            has_neighbor = shifted[i, j]
            if axis == 0:
                edge = i + (sign > 0)
                area = lateral_areas[edge]
                face_lat, face_ax = lat_edges[edge], axial[j]
                neighbor_i, neighbor_j = i + sign, j
                distance = np.full(len(i), d_lat)
            else:
                edge = j + (sign > 0)
                area = axial_areas[i]
                face_lat, face_ax = lateral[i], ax_edges[edge]
                neighbor_i, neighbor_j = i, j + sign
                distance = np.full(len(i), d_ax)
            if cylindrical and axis == 0 and sign < 0:
                # the axis r = 0 is no boundary: its faces have zero area
                on_axis = i == 0
                has_neighbor = has_neighbor & ~on_axis
                keep_boundary = ~has_neighbor & ~on_axis
            else:
                keep_boundary = ~has_neighbor
            if sign > 0:  # each interior face once, from its low side
                sel = has_neighbor
                interior.append(
                    (index[i[sel], j[sel]], index[neighbor_i[sel], neighbor_j[sel]],
                     np.full(sel.sum(), axis), np.ones(sel.sum(), int), area[sel],
                     distance[sel], face_lat[sel], face_ax[sel])
                )  # fmt: skip
            sel = keep_boundary
            boundary.append(
                (index[i[sel], j[sel]], np.full(sel.sum(), -1), np.full(sel.sum(), axis),
                 np.full(sel.sum(), sign), area[sel], np.full(sel.sum(), np.nan),
                 face_lat[sel], face_ax[sel])
            )  # fmt: skip

    def collect(parts):
        return Faces(*(np.concatenate(column) for column in zip(*parts)))

    return collect(interior), collect(boundary)
