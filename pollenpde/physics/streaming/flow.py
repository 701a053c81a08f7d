r"""Cytoplasmic streaming computed from the actin (docs/model.md, part 7).

The cytoplasm is a Newtonian fluid at vanishing Reynolds number, driven by the
myosin force density f = f₀ n ê of :mod:`.forcing`:

.. math::
    -\nabla p + \mu\nabla^2\mathbf u + \mathbf f = 0, \qquad \nabla\cdot\mathbf u = 0

in the tube's meridian (axisymmetric, or the planar 2-D section), in the frame
of the tip. Boundaries:

- **wall**: no slip. The wall is at rest in the lab frame behind the tip and
  grows normally at the dome; in the tip frame its material moves along the
  meridian at u = −v_g (e_z·t) t = v_g sin φ (cos φ, −sin φ), which is −v_g e_z
  on the shank and 0 at the pole, and never crosses the wall;
- **axis**: symmetry, u_r = 0 (u_z free);
- **shank cut**: developed flow, u_r = 0 with μ ∂_z u_z = p. Behind the fringe
  the bundles run axially and do not change along the tube, so the flow
  becomes independent of z within about a radius (measured: docs/model.md);
  a developed cut then holds exactly where the flow is developed, and it
  fixes the pressure's level. (A periodic shank would need the tip repeated;
  an open cut would let the flow turn at it.)

The tip is closed: no volume enters or leaves, so the net flux through every
cross-section is zero. The transport uses the stream function ψ (u_z = ∂_rψ/r,
u_r = −∂_zψ/r), zero on the axis and the wall, whose fluxes are divergence-free
on any grid and close every section exactly.

**Calibration.** Stokes flow is linear in f₀/μ and v_g: u = (f₀/μ) U₁ + U_w.
f₀/μ is set so that the fastest backward speed, max(−u_z), is the observed
one (volumetric STICS: 3 µm/s backward); the corridor's width and the
fountain's shape are then predictions.

Units: µm, s; f₀/μ in 1/(µm s).
"""

from __future__ import annotations

import warnings
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...numerics.raster import Faces, Raster
from ...numerics.stokes import BoundaryVelocity, StokesFlow, StokesOperator
from ..constants import MYOSIN_XI_SPEED
from ..tube import TubeGeometry
from .domain import tube_mesh
from .forcing import BundleLayout, actin_force
from .shank import developed_profile, zero_crossings

#: Points across the shank's mid-section where the corridor is measured.
SECTION_POINTS = 801

#: How many sets of probed points a flow remembers (:meth:`CytoplasmicFlow.velocity_at`,
#: :meth:`CytoplasmicFlow.stream_at`): the cells and the faces of three nested grids.
PROBES_KEPT = 8

#: How far inside the wall (µm) points are pulled before the mesh is probed: the
#: polygon lies within 3·10⁻⁴ µm of the SI dome (:mod:`.domain`).
WALL_MARGIN = 1e-3


@dataclass(frozen=True)
class StreamingParts:
    """The Stokes solves of one tube and bundle layout that every wall speed shares
    (Stokes flow is linear in f₀/μ and in v_g): the assembled operator, the flow the bundles
    drive at f₀/μ = 1 1/(µm s) past a wall at rest, and the flow the wall drags at
    v_g = 1 µm/s with no force."""

    operator: StokesOperator
    driven: StokesFlow
    dragged: StokesFlow


def solve_streaming_parts(
    geometry: TubeGeometry, orientation: Callable, layout: BundleLayout, *, planar: bool,
    mesh_size: float,
) -> StreamingParts:  # fmt: skip
    """The :class:`StreamingParts` of `geometry` meshed at `mesh_size` (µm), its bundles
    `layout` with the fringe's band along Θ(∣x∣) = `orientation` (rad)."""
    operator = StokesOperator(
        tube_mesh(geometry, mesh_size),
        {
            "axis": BoundaryVelocity((0,)),
            "wall": BoundaryVelocity((0, 1), lambda points: _wall_velocity(geometry, points)),
            "cut": BoundaryVelocity((0,)),
        },
        planar=planar,
        stream_boundaries=("axis", "wall"),
    )
    driven = operator.solve(
        lambda x: actin_force(geometry, orientation, layout, x[0], x[1]),
        moving_boundaries=False,
    )
    return StreamingParts(operator, driven, operator.solve())


class CytoplasmicFlow:
    """The calibrated streaming of one tube and one bundle layout.

    Attributes:
        geometry: The :class:`~pollenpde.physics.tube.TubeGeometry`.
        layout: The :class:`~.forcing.BundleLayout`.
        planar: True for the 2-D section, False for the axisymmetric tube.
        parts: Its :class:`StreamingParts` (which a flow of the same tube at another wall
            speed may share).
        solution: The calibrated :class:`~pollenpde.numerics.stokes.StokesFlow` (µm/s).
        force_per_viscosity: The calibrated f₀/μ in 1/(µm s).
        backward_speed: The calibration's target, max(−u_z), in µm/s.
        wall_speed: v_g in µm/s.
    """

    def __init__(
        self,
        geometry: TubeGeometry,
        orientation: Callable,
        layout: BundleLayout,
        *,
        planar: bool,
        mesh_size: float,
        backward_speed: float,
        wall_speed: float,
        parts: StreamingParts | None = None,
    ):
        """
        Args:
            geometry: The tube.
            orientation: Θ(∣x∣) in rad of the fringe band.
            layout: The bundles.
            planar: The 2-D section (True) or the axisymmetric tube.
            mesh_size: The finite elements' edge length in µm.
            backward_speed: The calibration's target max(−u_z) in µm/s.
            wall_speed: The wall's backward speed v_g in the tip frame, µm/s.
            parts: The Stokes solves of this tube, layout, orientation, geometry and mesh
                (:func:`solve_streaming_parts`), or None: solved here.

        Raises:
            ValueError: if the layout drives no backward flow to calibrate.
        """
        self.geometry, self.layout, self.planar = geometry, layout, planar
        self.backward_speed, self.wall_speed = backward_speed, wall_speed
        if parts is None:
            parts = solve_streaming_parts(geometry, orientation, layout, planar=planar,
                                          mesh_size=mesh_size)  # fmt: skip
        self.parts = parts
        self._probes: OrderedDict = OrderedDict()
        dragged = parts.dragged.scaled(wall_speed)
        self.force_per_viscosity = _calibrate(parts.driven, dragged, backward_speed)
        self.solution = parts.driven.scaled(self.force_per_viscosity, dragged)
        fastest = self.fastest_speed
        if fastest > MYOSIN_XI_SPEED:
            warnings.warn(
                f"the computed flow reaches {fastest:.3g} µm/s, faster than myosin XI walks "
                f"({MYOSIN_XI_SPEED:g} µm/s): the cytoplasm cannot outrun its motors; lower "
                f"streaming_speed or change the bundles",
                FlowSpeedWarning, stacklevel=2,
            )  # fmt: skip

    @property
    def operator(self) -> StokesOperator:
        """The assembled :class:`~pollenpde.numerics.stokes.StokesOperator` (its parts')."""
        return self.parts.operator

    @property
    def fastest_speed(self) -> float:
        """The largest ∣u∣ at the velocity nodes (µm/s)."""
        velocity = self.solution.velocity.reshape(-1, 2)
        return float(np.max(np.hypot(velocity[:, 0], velocity[:, 1])))

    def _inside(self, lateral: np.ndarray, axial: np.ndarray) -> np.ndarray:
        """Points (∣x∣, y) pulled just inside the wall, shape (2, n)."""
        axial = np.minimum(axial, -WALL_MARGIN)
        limit = np.nan_to_num(self.geometry.wall_radius(axial)) - WALL_MARGIN
        return np.stack((np.clip(np.abs(lateral), 0, np.maximum(limit, 0)), axial))

    def velocity_at(self, lateral, axial) -> np.ndarray:
        """u in µm/s at points inside the tube (µm), shape (2, n); mirrored for x < 0."""
        lateral, axial = (
            np.ravel(np.asarray(v, float)) for v in np.broadcast_arrays(lateral, axial)
        )
        velocity = self._probed("velocity", self._inside(lateral, axial))
        velocity[0] *= np.where(lateral < 0, -1.0, 1.0)
        return velocity

    def stream_at(self, lateral, axial) -> np.ndarray:
        """ψ at points (µm): µm³/s axisymmetric (flux 2πΔψ), µm²/s planar (odd in x)."""
        lateral, axial = np.asarray(lateral, float), np.asarray(axial, float)
        psi = self._probed("stream", self._inside(lateral, axial))
        return psi * np.where(lateral < 0, -1.0, 1.0)

    def _probed(self, field: str, points: np.ndarray) -> np.ndarray:
        """The solution's `field` (``"velocity"`` or ``"stream"``) at `points` (2, n) inside
        the mesh, remembered for the last :data:`PROBES_KEPT` sets of points: every model
        on one raster, and each level of a nested steady solve, probes the same points."""
        key = (field, points.shape, points.tobytes())
        if key not in self._probes:
            probe = self.solution.velocity_at if field == "velocity" else self.solution.stream_at
            self._probes[key] = probe(points)
            while len(self._probes) > PROBES_KEPT:
                self._probes.popitem(last=False)
        self._probes.move_to_end(key)
        return self._probes[key].copy()

    def face_velocity(self, raster: Raster, faces: Faces) -> np.ndarray:
        """Velocity along +axis at `faces` of `raster` (µm/s), from ψ at their corners.

        The flux of a face is c Δψ between its ends (c = 2π axisymmetric, 1 in
        2-D), with ψ = 0 at every corner of a wall face; the fluxes of each
        cell then cancel exactly, and no net volume crosses any row.
        """
        low, high = _face_ends(raster.grid, faces)
        corners = np.concatenate([low, high], axis=1)
        wall_low, wall_high = _face_ends(raster.grid, raster.wall)
        on_wall = np.concatenate([wall_low, wall_high], axis=1)
        keys, inverse = np.unique(_key(corners), return_inverse=True)
        psi = np.zeros(len(keys))
        free = ~np.isin(keys, _key(on_wall))
        first = np.zeros(len(keys), int)
        first[inverse] = np.arange(len(inverse))
        points = corners[:, first[free]]
        psi[free] = self.stream_at(points[0], points[1])
        psi_low, psi_high = np.split(psi[inverse], 2)
        flux = (1.0 if self.planar else 2 * np.pi) * np.where(
            faces.axis == 1, psi_high - psi_low, psi_low - psi_high
        )
        return np.divide(flux, faces.area, out=np.zeros(len(faces)), where=faces.area > 0)

    def cell_velocity(self, raster: Raster) -> np.ndarray:
        """u at the domain's cell centres, shape ``(2, *grid.shape)``, 0 outside (µm/s)."""
        lateral, axial = np.meshgrid(*raster.grid.axes_coords, indexing="ij")
        mask = raster.domain_mask
        velocity = np.zeros((2, *mask.shape))
        values = self.velocity_at(lateral[mask], axial[mask])
        velocity[0][mask], velocity[1][mask] = values
        return velocity

    def section(self, axial: float) -> tuple[np.ndarray, np.ndarray]:
        """(∣x∣, u_z) across the tube at `axial` (µm, µm/s)."""
        radius = float(self.geometry.wall_radius(axial))
        lateral = np.linspace(0, radius, SECTION_POINTS)
        return lateral, self.velocity_at(lateral, np.full_like(lateral, axial))[1]

    def corridor_width(self) -> float:
        """Width of the backward flow at the shank's mid-section (µm): the diameter
        of the core where u_z < 0 (its whole width in 2-D); 0 if the axis moves forward."""
        return float(2 * _first_crossing(*self.section(self.geometry.shank_middle)))

    def developed(self) -> tuple[np.ndarray, np.ndarray]:
        """(r, u_z) of the developed shank under this layout and f₀/μ, in closed form
        (:func:`~.shank.developed_profile`): what the mid-section nears far from the tip."""
        radius = self.geometry.radius
        r, u, _ = developed_profile(
            lambda r: self.force_per_viscosity * self.layout.shank_force(radius, r),
            radius, self.wall_speed, planar=self.planar,
        )  # fmt: skip
        return r, u

    def on_vertices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(points (2, n) in µm, triangles (3, m), ψ, ∣u∣ in µm/s) at the mesh's
        vertices, for drawing."""
        mesh = self.operator.meridian.mesh
        velocity = self.solution.velocity_at(mesh.p)
        return mesh.p, mesh.t, self.solution.stream_at(mesh.p), np.hypot(*velocity)

    def summary(self) -> tuple[dict, dict]:
        """The flow's numbers and their units."""
        velocity = self.solution.velocity.reshape(-1, 2).T  # P2 nodal values (u_r, u_z)
        lateral, speed = self.section(self.geometry.shank_middle)
        values = {
            "backward_speed_max": float(np.max(-velocity[1])),
            "forward_speed_max": float(np.max(velocity[1])),
            "fastest_flow_speed": self.fastest_speed,
            "flow_corridor_width": float(2 * _first_crossing(lateral, speed)),
            "axis_speed": float(speed[0]),
            "developed_corridor_width": float(2 * _first_crossing(*self.developed())),
            "force_per_viscosity": self.force_per_viscosity,
            "flow_divergence": self.relative_divergence(),
            "flow_elements": int(self.operator.meridian.mesh.t.shape[1]),
        }
        units = {
            "backward_speed_max": "µm/s, largest −u_z of the computed flow",
            "forward_speed_max": "µm/s, largest u_z",
            "fastest_flow_speed": "µm/s, largest |u|",
            "flow_corridor_width": "µm, where u_z < 0 at the shank's mid-section",
            "axis_speed": "µm/s, u_z on the axis at the shank's mid-section",
            "developed_corridor_width": "µm, the developed shank's, in closed form",
            "force_per_viscosity": "f₀/μ, 1/(µm s), calibrated",
            "flow_divergence": "‖∇·u‖ / (‖u‖ / a), Taylor–Hood",
            "flow_elements": "triangles",
        }
        return values, units

    def relative_divergence(self) -> float:
        """‖∇·u‖₂ of the Taylor–Hood velocity over ‖u‖₂ / a (0 for an exactly
        incompressible flow; falls as the mesh is refined)."""
        solution = self.solution
        norm = max(solution.velocity_norm(), 1e-300)
        return solution.divergence_norm() * self.geometry.radius / norm


def _wall_velocity(geometry: TubeGeometry, points: np.ndarray) -> np.ndarray:
    """sin φ (cos φ, −sin φ) at wall points (2, n), φ = π/2 on the shank: the wall's
    velocity in the tip frame per µm/s of v_g."""
    wall = geometry.wall
    phi = np.interp(-points[1], -wall.z, wall.phi, right=np.pi / 2)
    return np.sin(phi) * np.stack((np.cos(phi), -np.sin(phi)))


class FlowSpeedWarning(UserWarning):
    """A computed flow faster than the motors that drive it."""


def _calibrate(driven: StokesFlow, dragged: StokesFlow, target: float) -> float:
    """f₀/μ such that max(−u_z) of f₀/μ × `driven` + `dragged` is `target`.

    max(−u_z) is convex and piecewise linear in f₀/μ, so Newton's steps along
    the current fastest node reach it exactly in a few steps.
    """
    unit, wall = driven.velocity[1::2], dragged.velocity[1::2]
    if np.max(-unit) <= 0:
        raise ValueError("this bundle layout drives no backward flow: nothing to calibrate")
    scale = target / np.max(-unit)
    for _ in range(50):
        speed = -(scale * unit + wall)
        fastest = int(np.argmax(speed))
        step = (target - speed[fastest]) / -unit[fastest]
        scale += step
        if abs(step) <= 1e-12 * scale:
            return float(scale)
    raise ValueError("the calibration of f₀/μ did not converge")


def _first_crossing(lateral: np.ndarray, speed: np.ndarray) -> float:
    """The edge of the backward core: the first zero of u_z(∣x∣) from the axis (µm);
    0 if the axis moves forward, the wall if u_z never turns."""
    if speed[0] >= 0:
        return 0.0
    crossings = zero_crossings(lateral, speed)
    return float(crossings[0] if len(crossings) else lateral[-1])


def _face_ends(grid, faces: Faces) -> tuple[np.ndarray, np.ndarray]:
    """The two corners (2, n) of each face: low and high along the face."""
    spacing = np.asarray(grid.discretization, float)
    along = np.where(faces.axis == 1, 0, 1)  # an axial face runs laterally, and back
    offset = np.zeros((2, len(faces)))
    offset[along, np.arange(len(faces))] = 0.5 * spacing[along]
    centre = np.stack((faces.lateral, faces.axial))
    return centre - offset, centre + offset


def _key(points: np.ndarray) -> np.ndarray:
    """An exact key of each grid corner (2, n): the corner rounded to 1e-6 µm."""
    rounded = np.rint(points * 1e6).astype(np.int64)
    return rounded[0] * (1 << 32) + rounded[1]
