r"""Finite-volume advection–diffusion on the faces of a rasterised domain.

:class:`TransportOperator` is assembled once from a
:class:`~pollenpde.numerics.raster.Raster` (cell volumes, face areas and distances),
the normal velocity at every face and the diffusivity D, in the spirit of
py-pde's ``grid.make_operator``: whatever depends only on the grid and the
parameters is computed here, and a time step or a solve is a sparse product.

Face flux from the low cell to the high cell (vesicles/s):

.. math::
    F = \frac{D A}{h}(\rho_{low} - \rho_{high}) + a^+\rho_{low} - a^-\rho_{high}

with u the velocity along the face normal, A the face area, h the distance
between the cell centres, Pe = u h / D the cell Péclet number and the
advective coefficients a± (µm³/s) of the scheme:

- ``"upwind"``: a± = A u^±. First order: it adds a numerical diffusion ∣u∣h/2.
- ``"hybrid"``: a± = A u^± − θ A∣u∣/2 with θ = min(1, 2/∣Pe∣): the central
  flux A u (ρ_low + ρ_high)/2 wherever ∣Pe∣ ≤ 2 (second order, no numerical
  diffusion), and above that just enough upwinding to stay monotone
  (∂F/∂ρ_high ≤ 0), a diffusion ∣u∣h/2 in all, not D + ∣u∣h/2.
- ``"exponential"`` (Scharfetter–Gummel): a± = (D A/h)[B(∓Pe) − 1] with
  B(x) = x/(eˣ − 1), exact for steady 1-D transport at constant u; its
  numerical diffusion is D[(Pe/2) coth(Pe/2) − 1] ≈ D Pe²/12.

All three have D A/h + a± ≥ 0, so the matrix is monotone and ρ ≥ 0 is kept. Boundaries: an
inflow of density ρ_s through the cut faces where u > 0 (into the domain), free
advective outflow where u < 0, and secretion through the wall faces, either
prescribed (vesicles/s per face) or first order (a rate per face times ρ).
Conservation is exact: every interior flux leaves one cell and enters its
neighbour.

Units: µm, s, vesicles; ρ in vesicles/µm³ (per µm² and µm of depth on a
Cartesian grid).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np
from scipy import sparse
from scipy.sparse import linalg as sparse_linalg

from .raster import Raster

#: Advection schemes of the face fluxes (module docstring).
ADVECTION_SCHEMES = ("upwind", "hybrid", "exponential")


def bernoulli(x):
    """B(x) = x / (eˣ − 1), with B(0) = 1 (the Scharfetter–Gummel weight)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-6
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        value = x / np.expm1(x)
    return np.where(small, 1 - x / 2, np.where(x > 700, 0.0, value))


def face_matrix(rows, columns, values, shape) -> sparse.csr_matrix:
    """A sparse matrix from (row, column, value) triplets."""
    return sparse.csr_matrix((values, (rows, columns)), shape=shape)


def gather(cells, count: int) -> sparse.csr_matrix:
    """The (count × faces) matrix that sums face quantities into their cells."""
    faces = np.arange(len(cells))
    return face_matrix(cells, faces, np.ones(len(cells)), (count, len(cells)))


def advective_coefficients(advection: str, flow, conductance, peclet):
    """The advective coefficients (a⁺, a⁻) of a scheme (module docstring), in µm³/s.

    Args:
        advection: ``"upwind"``, ``"hybrid"`` or ``"exponential"``.
        flow: A u of each face (µm³/s).
        conductance: D A / h of each face (µm³/s).
        peclet: u h / D of each face.
    """
    forward, backward = np.maximum(flow, 0), np.maximum(-flow, 0)
    if advection == "upwind":
        return forward, backward
    if advection == "hybrid":
        with np.errstate(divide="ignore"):
            central = np.minimum(1.0, 2 / np.abs(peclet))
        shift = central * np.abs(flow) / 2
        return forward - shift, backward - shift
    if advection == "exponential":
        return conductance * (bernoulli(-peclet) - 1), conductance * (bernoulli(peclet) - 1)
    raise ValueError(f"advection must be one of {ADVECTION_SCHEMES}, got {advection!r}")


@dataclass(frozen=True)
class TransportOperator:
    """The linear transport dρ/dt = matrix ρ + source over the domain cells.

    Attributes:
        raster: The :class:`~pollenpde.numerics.raster.Raster` it was built on.
        velocity: Velocity along +axis at the interior faces (µm/s).
        cut_velocity: Velocity along +axis (into the domain) at the cut faces (µm/s).
        conductance: D A / h of each interior face (µm³/s).
        forward, backward: The advective coefficients a⁺, a⁻ of each interior face
            (µm³/s; module docstring).
        divergence: (cells × interior faces) matrix, −(gain − loss)/volume of a
            face flux vector: ``divergence @ F`` is dρ/dt from the interior faces.
        matrix, source: The assembled linear system (1/s and vesicles µm⁻³ s⁻¹).
        interior_flux: Face fluxes low → high (vesicles/s) = interior_flux @ ρ.
        cut_inflow: Vesicles/s entering through each cut face.
        cut_outflow: Vesicles/s leaving through each cut face = cut_outflow @ ρ.
        wall_fixed: Prescribed secretion through each wall face (vesicles/s).
        wall_rate: Secretion k A ρ through each wall face = wall_rate @ ρ (vesicles/s).
    """

    raster: Raster
    velocity: np.ndarray
    cut_velocity: np.ndarray
    conductance: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    divergence: sparse.csr_matrix
    matrix: sparse.csr_matrix
    source: np.ndarray
    interior_flux: sparse.csr_matrix
    cut_inflow: np.ndarray
    cut_outflow: sparse.csr_matrix
    wall_fixed: np.ndarray
    wall_rate: sparse.csr_matrix

    @classmethod
    def assemble(
        cls,
        raster,
        velocity: np.ndarray,
        cut_velocity: np.ndarray,
        *,
        diffusivity: float,
        advection: str,
        inflow_density: float,
        wall_secretion: np.ndarray,
        wall_uptake: np.ndarray,
    ) -> TransportOperator:
        """Build the operator (once per model).

        Args:
            raster: The rasterised domain.
            velocity: Velocity along +axis at ``raster.interior`` (µm/s).
            cut_velocity: Velocity along +axis at ``raster.cut`` (µm/s).
            diffusivity: D in µm²/s.
            advection: ``"upwind"``, ``"hybrid"`` or ``"exponential"`` (module docstring).
            inflow_density: ρ_s at the cut where the flow enters (vesicles/µm³).
            wall_secretion: Prescribed vesicles/s through each wall face.
            wall_uptake: k A through each wall face (µm³/s), whose secretion is
                k A ρ of the cell behind it: the first-order and the fusion law.
                A face may have both.
        """
        count = len(raster.cell_volume)
        faces = raster.interior
        conductance = diffusivity * faces.area / faces.distance
        forward, backward = advective_coefficients(
            advection, faces.area * velocity, conductance, velocity * faces.distance / diffusivity
        )
        out_low, out_high = conductance + forward, conductance + backward
        rows = np.arange(len(faces))
        interior_flux = face_matrix(
            np.concatenate([rows, rows]), np.concatenate([faces.cell, faces.neighbor]),
            np.concatenate([out_low, -out_high]), (len(faces), count),
        )  # fmt: skip
        net = gather(faces.neighbor, count) - gather(faces.cell, count)  # gain − loss
        scale = sparse.diags(1 / raster.cell_volume)
        matrix = net @ interior_flux

        cut = raster.cut
        inflow = inflow_density * np.maximum(cut_velocity, 0) * cut.area
        outflow = face_matrix(
            np.arange(len(cut)), cut.cell, np.maximum(-cut_velocity, 0) * cut.area,
            (len(cut), count),
        )  # fmt: skip
        source = np.bincount(cut.cell, inflow, minlength=count)
        matrix = matrix - gather(cut.cell, count) @ outflow

        wall = raster.wall
        wall_rate = face_matrix(np.arange(len(wall)), wall.cell, wall_uptake, (len(wall), count))
        if np.any(wall_uptake):  # (else the matrix keeps its structure, without zeros)
            matrix = matrix - gather(wall.cell, count) @ wall_rate
        source = source - np.bincount(wall.cell, wall_secretion, minlength=count)
        return cls(
            raster=raster,
            velocity=velocity,
            cut_velocity=cut_velocity,
            conductance=conductance,
            forward=forward,
            backward=backward,
            divergence=(scale @ net).tocsr(),
            matrix=(scale @ matrix).tocsr(),
            source=source / raster.cell_volume,
            interior_flux=interior_flux,
            cut_inflow=inflow,
            cut_outflow=outflow,
            wall_fixed=wall_secretion,
            wall_rate=wall_rate,
        )

    def rate(self, values: np.ndarray) -> np.ndarray:
        """dρ/dt in the domain cells (vesicles µm⁻³ s⁻¹)."""
        return self.matrix @ values + self.source

    @cached_property
    def boundary(self) -> sparse.csr_matrix:
        """The matrix without its interior faces: cut outflow and first-order secretion
        (1/s; diagonal)."""
        return (self.matrix - self.divergence @ self.interior_flux).tocsr()

    def jacobian(self, values: np.ndarray) -> sparse.csr_matrix:
        """∂(dρ/dt)/∂ρ (1/s): the matrix, whatever ρ."""
        return self.matrix

    def face_flux(self, values: np.ndarray) -> np.ndarray:
        """Interior face fluxes low → high (vesicles/s)."""
        return self.interior_flux @ values

    def inflow(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s entering through each cut face (independent of ρ here)."""
        return self.cut_inflow

    def gross_rate(self, values: np.ndarray) -> np.ndarray:
        """Σ ∣face flux∣ / volume of each cell: the scale of its budget (vesicles µm⁻³ s⁻¹)."""
        return abs(self.divergence) @ np.abs(self.face_flux(values))

    def wall_flux(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s secreted through each wall face."""
        return self.wall_fixed + self.wall_rate @ values


@dataclass(frozen=True)
class CrowdedTransport:
    r"""Transport with mean-field exclusion: J = −D∇ρ + ρ(1 − ρ/ρ_max) v.

    On the faces of a :class:`TransportOperator`, with its advective
    coefficients a± (module docstring), the advective flux from the low cell i
    to the high cell j is that of an exclusion process,

    .. math::
        F^{adv} = a^+\rho_i\left(1 - \frac{\rho_j}{\rho_{max}}\right)
                  - a^-\rho_j\left(1 - \frac{\rho_i}{\rho_{max}}\right):

    a vesicle moves only into free room. Upwind (a± = A u±) is the one-sided
    exclusion process; the hybrid scheme's central flux is the mean of the two
    one-sided ones, A u [ρ_i(1 − ρ_j/ρ_max) + ρ_j(1 − ρ_i/ρ_max)]/2, which
    differs from the continuum's A u ρ̄(1 − ρ̄/ρ_max) at the face by O(h²).
    Since D A/h + a± ≥ 0 for every scheme, ∂F/∂ρ_i ≥ 0 ≥ ∂F/∂ρ_j on
    0 ≤ ρ ≤ ρ_max, and F vanishes at ρ = 0 and at ρ = ρ_max on both sides: the
    scheme is monotone and keeps 0 ≤ ρ ≤ ρ_max. Diffusion stays linear. The cut
    inflow obeys the same exclusion, A u⁺ ρ_s (1 − ρ/ρ_max); outflow and secretion
    are those of the operator.
    As ρ_max → ∞ this is the operator itself.

    Attributes:
        operator: The linear operator whose faces, advective coefficients a± and
            boundary part (cut outflow, first-order secretion) this uses.
        capacity: ρ_max in vesicles/µm³.
    """

    operator: TransportOperator
    capacity: float

    @classmethod
    def build(cls, operator: TransportOperator, capacity: float) -> CrowdedTransport:
        """The crowded transport on the faces of `operator` with ρ_max = `capacity`."""
        return cls(operator, float(capacity))

    def _faces(self):
        op, faces = self.operator, self.operator.raster.interior
        return faces.cell, faces.neighbor, op.forward, op.backward

    def face_flux(self, values: np.ndarray) -> np.ndarray:
        """Interior face fluxes low → high (vesicles/s)."""
        low, high, forward, backward = self._faces()
        free = 1 - values / self.capacity
        diffusive = self.operator.conductance * (values[low] - values[high])
        return diffusive + forward * values[low] * free[high] - backward * values[high] * free[low]

    def inflow(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s entering through each cut face, into free room."""
        op = self.operator
        return op.cut_inflow * (1 - values[op.raster.cut.cell] / self.capacity)

    def rate(self, values: np.ndarray) -> np.ndarray:
        """dρ/dt in the domain cells (vesicles µm⁻³ s⁻¹)."""
        op = self.operator
        cut = op.raster.cut
        blocked = np.bincount(cut.cell, op.cut_inflow - self.inflow(values), len(values))
        return (
            op.divergence @ self.face_flux(values)
            + op.boundary @ values
            + op.source
            - blocked / op.raster.cell_volume
        )

    def jacobian(self, values: np.ndarray) -> sparse.csr_matrix:
        """∂(dρ/dt)/∂ρ as a sparse matrix (1/s)."""
        op = self.operator
        low, high, forward, backward = self._faces()
        m, c = self.capacity, op.conductance
        by_low = c + forward * (1 - values[high] / m) + backward * values[high] / m
        by_high = -c - forward * values[low] / m - backward * (1 - values[low] / m)
        rows = np.arange(len(low))
        count = len(values)
        face = face_matrix(
            np.concatenate([rows, rows]), np.concatenate([low, high]),
            np.concatenate([by_low, by_high]), (len(low), count),
        )  # fmt: skip
        cut = op.raster.cut
        inflow = np.bincount(cut.cell, op.cut_inflow / m, count) / op.raster.cell_volume
        return (op.divergence @ face + op.boundary - sparse.diags(inflow)).tocsr()

    def gross_rate(self, values: np.ndarray) -> np.ndarray:
        """Σ ∣face flux∣ / volume of each cell: the scale of its budget (vesicles µm⁻³ s⁻¹)."""
        return abs(self.operator.divergence) @ np.abs(self.face_flux(values))

    def wall_flux(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s secreted through each wall face."""
        return self.operator.wall_flux(values)


class NotConverged(RuntimeError):
    """The steady solve did not reach its tolerance in `steps` pseudo-time steps."""

    def __init__(self, steps: int, residual: float):
        super().__init__(
            f"the crowded steady state did not converge in {steps} steps "
            f"(relative residual {residual:.3g})"
        )
        self.steps, self.residual = steps, residual


class Infeasible(RuntimeError):
    """No steady state with ρ ≥ 0: Newton's step wants `lowest` (vesicles/µm³) somewhere."""

    def __init__(self, lowest: float):
        super().__init__(f"the steady density would reach {lowest:.3g} vesicles/µm³")
        self.lowest = lowest


@dataclass(frozen=True)
class SteadySolution:
    """A steady state of the crowded transport and how it was found.

    Attributes:
        values: ρ in the domain cells (vesicles/µm³).
        iterations: Newton iterations (linear solves).
        factorizations: LU factorisations of the Newton matrix.
        residual: ‖dρ/dt‖₂ / ‖gross rate‖₂ at the solution (relative imbalance).
    """

    values: np.ndarray
    iterations: int
    factorizations: int
    residual: float


def relative_residual(transport, values: np.ndarray) -> float:
    """‖dρ/dt‖₂ / ‖Σ∣F∣/V‖₂: how far a state is from steady, relative to its fluxes.

    `transport` is a :class:`TransportOperator` or a :class:`CrowdedTransport`.
    """
    scale = float(np.linalg.norm(transport.gross_rate(values)))
    return float(np.linalg.norm(transport.rate(values))) / max(scale, 1e-300)


#: Δτ₀ in explicit steps for a start far from the solution (the filled tube).
FAR_START_STEP = 1e3
#: Δτ₀ in explicit steps for a start near it (a coarser grid's steady state):
#: close to Newton's method from the first step.
NEAR_START_STEP = 1e6


class CrowdedSystem(Protocol):
    """What :func:`solve_crowded` solves: its ρ_max, and its rates, their Jacobian and
    their scale (a :class:`CrowdedTransport`, or bound and free cargo)."""

    @property
    def capacity(self) -> float: ...

    def rate(self, values: np.ndarray) -> np.ndarray: ...

    def jacobian(self, values: np.ndarray) -> sparse.csr_matrix: ...

    def gross_rate(self, values: np.ndarray) -> np.ndarray: ...


def solve_crowded(
    transport: CrowdedSystem,
    initial: np.ndarray,
    *,
    tolerance: float = 1e-12,
    initial_step: float = FAR_START_STEP,
    max_steps: int = 200,
) -> SteadySolution:
    """The steady state by pseudo-transient continuation with implicit Euler steps.

    The continuation starts from `initial` (the filled tube, or the steady
    state of a coarser grid) with a pseudo-time step Δτ of `initial_step`
    explicit steps 1/max∣∂G/∂ρ∣.

    Each pseudo-time step solves the backward-Euler equation
    ρ − ρ_n − Δτ G(ρ) = 0 (G = dρ/dt) by Newton iterations, each kept inside
    0 ≤ ρ ≤ ρ_max (fraction to the boundary 0.95). The scheme is monotone, so
    an implicit step exists for every Δτ. Δτ grows by the residual's fall
    (switched evolution relaxation, Δτ ← Δτ r_{n−1}/r_n, by 1.5 to 100
    times a step), so the iteration follows the physical transient far from
    the solution, where a damped Newton method stalls at the bounds, and
    becomes Newton's method near it. A step that does not converge within
    eight factorisations, or whose full Newton steps ask for ρ < 0
    :data:`BLOCKED_ITERATIONS` iterations running when it needs new factors,
    is retried shorter: the k-th failure in a row divides Δτ by 4ᵏ. A step
    that converges hands its LU factors to the next (chord iterations, in
    :func:`_implicit_step`).

    Raises:
        Infeasible: if Δτ must shrink 10⁶-fold because the steps want ρ < 0
            (a prescribed secretion that the supply cannot meet has no steady
            state).
        NotConverged: if the residual does not reach `tolerance` (relative,
            :func:`relative_residual`) in `max_steps`.
    """
    capacity = transport.capacity  # a start at ρ = 0 exactly could not move off the bound
    values = np.clip(np.asarray(initial, dtype=float), 1e-9 * capacity, 0.99 * capacity)
    pseudo_step = initial_step / np.abs(transport.jacobian(values).diagonal()).max()
    smallest, solves, factorizations, previous = pseudo_step / 1e6, 0, 0, None
    failures, factors = 0, None  # (consecutive failures; the last step's LU)
    for _ in range(max_steps):
        residual = relative_residual(transport, values)
        if residual < tolerance:
            return SteadySolution(values, solves, factorizations, residual)
        if previous is not None:
            pseudo_step *= min(100.0, max(1.5, previous / residual))
        step = _implicit_step(transport, values, pseudo_step, factors)
        solves, factorizations = solves + step.solves, factorizations + step.factorizations
        if step.values is None:
            failures += 1
            pseudo_step, previous, factors = pseudo_step / 4**failures, None, None
            if pseudo_step < smallest:
                raise Infeasible(step.lowest)
        else:
            values, previous, failures, factors = step.values, residual, 0, step.factors
    raise NotConverged(max_steps, relative_residual(transport, values))


@dataclass(frozen=True)
class _Step:
    """One implicit pseudo-time step: ρ (None if it failed), its work, and the
    lowest ρ an unbounded Newton step asked for (vesicles/µm³)."""

    values: np.ndarray | None
    solves: int
    factorizations: int
    lowest: float
    factors: _Factors | None = None


@dataclass(frozen=True)
class _Factors:
    """The LU of a Newton matrix I − Δτ ∂G/∂ρ and its Δτ (s)."""

    lu: sparse_linalg.SuperLU
    pseudo_step: float

    def step(self, mismatch: np.ndarray, pseudo_step: float) -> np.ndarray:
        """The chord step of the mismatch of a step of `pseudo_step` (s): its Newton matrix
        is about this one times pseudo_step/Δτ where Δτ ∣∂G/∂ρ∣ ≫ 1, as near the
        steady state."""
        return self.lu.solve(-mismatch) * (self.pseudo_step / pseudo_step)


#: Consecutive Newton iterations whose full step asks for ρ < 0 after which an implicit
#: step is given up (and retried shorter).
BLOCKED_ITERATIONS = 2


def _implicit_step(transport, start, pseudo_step, factors=None, max_factorizations=8,
                   contraction=0.5):  # fmt: skip
    """Solve ρ − start − Δτ G(ρ) = 0 by Newton iterations kept inside the bounds.

    The LU factors of the Newton matrix I − Δτ ∂G/∂ρ (`factors`: the last step's, if
    any) are reused (chord iterations: one solve costs about 1/30 of a factorisation)
    while each iteration shrinks the mismatch at least `contraction`-fold, and renewed
    when it does not. The step has converged when a full Newton step
    changes ρ by less than 10⁻⁹ relative. It is given up after
    `max_factorizations`, or when it needs new factors and its last
    :data:`BLOCKED_ITERATIONS` full steps, taken with factors of its own, all asked
    for ρ < 0: held at the bound by the fraction to it, such a step creeps towards
    ρ = 0 and fails (where a supply cannot feed the secretion, every step does).
    """
    values, lowest, previous = start.copy(), np.inf, np.inf
    solves = factorizations = blocked = 0
    while True:
        mismatch = values - start - pseudo_step * transport.rate(values)
        size = float(np.linalg.norm(mismatch))
        if factors is None or size > contraction * previous:
            held = blocked >= BLOCKED_ITERATIONS and factorizations > 0  # (by its own LU)
            if factorizations == max_factorizations or held:
                return _Step(None, solves, factorizations, lowest)
            factors = _Factors(implicit_factors(transport, values, pseudo_step), pseudo_step)
            factorizations += 1
        change = factors.step(mismatch, pseudo_step)
        solves, previous = solves + 1, size
        asked = float((values + change).min())
        lowest, blocked = min(lowest, asked), (blocked + 1 if asked < 0 else 0)
        length = _fraction_to_boundary(values, change, 0.0, transport.capacity, 0.95)
        values = values + length * change
        if length == 1 and np.linalg.norm(change) <= 1e-9 * np.linalg.norm(values):
            return _Step(values, solves, factorizations, lowest, factors)


def implicit_factors(transport, values: np.ndarray, step: float):
    """The sparse LU of I − step ∂G/∂ρ at `values`, the Newton matrix of an implicit Euler
    step of `step` (s) of `transport` (SuperLU, the ordering MMD_AT_PLUS_A)."""
    identity = sparse.identity(len(values), format="csc")
    matrix = (identity - step * transport.jacobian(values)).tocsc()
    return sparse_linalg.splu(matrix, permc_spec="MMD_AT_PLUS_A")


def _fraction_to_boundary(values, step, lower, upper, keep) -> float:
    """The largest step length ≤ 1 that goes at most `keep` of the way to a bound."""
    with np.errstate(divide="ignore", invalid="ignore"):
        down = np.where(step < 0, (values - lower) / -step, np.inf)
        up = np.where(step > 0, (upper - values) / step, np.inf)
    return float(min(1.0, keep * min(down.min(initial=np.inf), up.min(initial=np.inf))))
