r"""The tip in time (part 8): the wall's shape, thickness and fresh material evolving
together under quasi-static mechanics, in the frame of the moving pole.

The meridian is described by its tangent angle φ(s, t) on the arc length s from the
pole to a cut at s = L, sampled at nodes s_j = j h that stay at their arc length (an
arbitrary Lagrangian–Eulerian grid: the nodes move with the wall along its normal and
slide along it to keep their arc length). At every instant the mechanics is part 6's:

.. math::
    \sigma_s = \frac{p}{2\tau\kappa_\theta}, \quad \sigma_\theta = \sigma_s (2 - x),
    \quad x = \kappa_s/\kappa_\theta, \qquad
    \dot\epsilon_s = \Phi(\sigma_s - \nu\sigma_\theta), \quad
    \dot\epsilon_\theta = \Phi(\sigma_\theta - \nu\sigma_s),

(part 6's laws, evaluated by :func:`~pollenpde.physics.wall.shape.membrane_stresses` and
:func:`~pollenpde.physics.wall.shots.flow_law`), with Φ = Φ₀ g(s) a fluidity zone that
moves with the pole (secretion law) or Φ₁ m/τ (fresh law). The material velocity
V = V_s t + V_n n has ε̇s = ∂s V_s + κs V_n and ε̇θ = V_s cos φ / r + κθ V_n. Eliminating
V_n leaves ∂s V_s − x (cos φ/r) V_s = ε̇s − x ε̇θ, whose integrating factor is sin φ
(d ln sin φ/ds = x cos φ/r), so

.. math::
    V_s = \sin\varphi \left[\frac{\dot\epsilon_0}{\kappa_0}
        + \int_0^s \frac{\dot\epsilon_s - x\,\dot\epsilon_\theta}{\sin\varphi}\,ds'\right],
    \qquad V_n = \frac{\dot\epsilon_\theta - V_s \cos\varphi / r}{\kappa_\theta};

the constant ε̇₀/κ₀ is the rigid translation along z that holds the pole still
(V_n(0) = 0): this is the pole's frame. The nodes slide at α = −∫₀ˢ κs V_n ds′ so that
they keep their arc length, and then

.. math::
    \partial_t\varphi = \alpha\kappa_s - \partial_s V_n, \qquad
    \partial_t\tau = R - \tau(\dot\epsilon_s + \dot\epsilon_\theta) - (V_s - \alpha)\,
        \partial_s\tau, \qquad
    \partial_t m = R - k m - m(\dot\epsilon_s + \dot\epsilon_\theta)
        - (V_s - \alpha)\,\partial_s m,

the balances D_t τ = R − τ ε̇_A and D_t m = R − km − m ε̇_A of MODEL.md part 8 along
material points, written at the sliding nodes. The far shank rests in the lab, so the
pole grows at v_g = V_s sin φ − V_n cos φ at the cut. With ∂t = 0 the equations are
part 6's: V_n = 0, V_s = W, ε̇θ = W cos φ / r and (1/r) d(r τ W)/ds = R.

The deposition R(s) is carried with the pole (part 6's steady profile: the quick mode
of the dynamic-tip issue).

Units: µm, s, MPa; R in µm/s.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import integrate, interpolate, linalg

from ...core.checks import check_count, check_positive
from ..wall.mechanical_shape import MechanicalShape
from ..wall.shape import membrane_stresses
from ..wall.shots import flow_law
from .dynamics_parameters import BALANCES, DynamicsParameters
from .wall_volumes import WallVolumes

#: Relative step of the finite-difference Jacobian of the rates.
JACOBIAN_STEP = 1e-7
#: Rates this small a part of the largest deposition R, times N², are round-off: a steady
#: state. (Two differences of the state, each ∝ N: Newton's steps from the fresh law's
#: discrete steady state leave 1.0e-11, 1.9e-11, 9.7e-11 of max R at N = 100, 200, 400.)
STEADY_ROUND_OFF = 2e-15
#: An eigenvector this aligned with (0, τ) is the secretion law's neutral thickness scale.
NEUTRAL_ALIGNMENT = 0.99
#: The grid of ``[dynamics]``'s defaults (nodes, pole_spacing, balances).
_GRID = DynamicsParameters()


@dataclass(frozen=True)
class WallLaw:
    """The extensibility of the tip in time: the secretion law's Φ(s) (the fluidity zone,
    moving with the pole), or the fresh law's Φ₁ and k.

    Attributes:
        pressure: Turgor p in MPa.
        nu: The flow coupling ν (a constant).
        fluidity: Secretion law: Φ(s) in 1/(MPa s), a callable of the arc length from the
            pole (µm); None under the fresh law.
        fresh_fluidity: Fresh law: Φ₁ in 1/(MPa s) (0 under the secretion law).
        hardening_rate: Fresh law: k in 1/s (0 under the secretion law).
    """

    pressure: float
    nu: float
    fluidity: Callable | None = None
    fresh_fluidity: float = 0.0
    hardening_rate: float = 0.0
    #: Secretion law: the factor on Φ(s) (the discrete steady state's eigenvalue Π).
    fluidity_scale: float = 1.0

    @property
    def fresh(self) -> bool:
        """Whether the fresh law sets the extensibility."""
        return self.fluidity is None

    @classmethod
    def of(cls, shape: MechanicalShape) -> WallLaw:
        """The law of part 6's steady `shape`: its Φ₁ and k, or its Φ(s) continued past
        the meridian's end as the Gaussian of its fluidity zone (w = its width)."""
        if shape.law == "fresh":
            return cls(shape.pressure, float(shape.nu[0]), None, float(shape.fresh_fluidity or 0),
                       float(shape.hardening_rate or 0))  # fmt: skip
        peak, width = float(shape.fluidity[0]), shape.width
        s, values = shape.s, shape.fluidity

        def fluidity(points):
            points = np.asarray(points, dtype=float)
            inside = np.interp(points, s, values)
            return np.where(points <= s[-1], inside, peak * np.exp(-0.5 * (points / width) ** 2))

        return cls(shape.pressure, float(shape.nu[0]), fluidity)


def frozen_apex(law: WallLaw, deposition: float, apex_curvature: float) -> dict:
    r"""The apex alone with its shape frozen, under the fresh law (MODEL.md part 8):

    .. math::
        \dot\tau_0 = R - c\,m_0/\tau_0, \qquad
        \dot m_0 = R - k m_0 - c\,m_0^2/\tau_0^2, \qquad c = \Phi_1 (1 - \nu) p/\kappa_0,

    steady at τ₀ = (c − R)/k, f₀ = m₀/τ₀ = R/c, with the Jacobian's determinant
    R k²/(R − c) < 0: a saddle.

    Args:
        law: The fresh law (Φ₁, k, ν, p).
        deposition: R(0) in µm/s.
        apex_curvature: κ₀ in 1/µm.

    Returns:
        dict with ``thickness`` τ₀ (µm), ``fraction`` f₀, ``jacobian`` (2 × 2, 1/s) and
        ``eigenvalues`` (1/s, rightmost first).
    """
    c = law.fresh_fluidity * (1 - law.nu) * law.pressure / apex_curvature
    k, rate = law.hardening_rate, deposition
    tau, fraction = (c - rate) / k, rate / c
    jacobian = np.array([
        [c * fraction / tau, -c / tau],
        [2 * c * fraction**2 / tau, -k - 2 * c * fraction / tau],
    ])  # fmt: skip
    values = np.sort(linalg.eigvals(jacobian).real)[::-1]
    return dict(thickness=tau, fraction=fraction, jacobian=jacobian, eigenvalues=values)


class TipInTime:
    r"""The tip's rates of change on a grid of N + 1 nodes (module docstring), graded
    towards the pole, where the curvature and the strain rates are:

    .. math::
        s_j = L\left[\epsilon\,\xi_j + (1 - \epsilon)\,\xi_j^3\right], \qquad
        \xi_j = j/N,

    the pole's spacing ε times the even one L/N and the cut's (3 − 2ε) times (ε = 1: even),
    or any other nodes s_j (`arc_length`: a remeshed grid,
    :mod:`~pollenpde.physics.tip.remeshing`). The map s(ξ) is the cubic spline through the
    nodes continued oddly past the pole (:func:`mirrored_spline`: the cubic above exactly),
    so the fields' symmetry at the pole is their symmetry in ξ, and every difference and
    integral is taken in ξ with the metric ds/dξ, the spline's derivative at the nodes.

    The state is one array: φ at the nodes 1 … N (φ(0) = 0), then τ at 0 … N, then
    (fresh law) m at 0 … N; :meth:`kinematics` and :meth:`rates` also take a stack of
    states (their last axis the state), so that the Jacobian's differences are one
    evaluation.

    Args:
        law: The extensibility (:class:`WallLaw`).
        deposition: R(s) in µm/s, a vectorised callable of the arc length from the pole.
        length: The cut L, in µm of arc from the pole (beyond the growth zone).
        nodes: N, the grid's intervals.
        pole_spacing: ε, the spacing at the pole as a part of the even one, in (0, 1].
        balances: How the balances of τ and m are discretised: ``"differenced"`` at the
            nodes from upwind (the module docstring), or ``"conservative"``, the nodes'
            rings as finite volumes (:mod:`~pollenpde.physics.tip.wall_volumes`: the
            budgets close to round-off).
        arc_length: The nodes s_0 = 0 < s_1 < … < s_N = L (µm), instead of the graded
            ones (`nodes` and `pole_spacing` are then theirs).
    """

    def __init__(self, law: WallLaw, deposition: Callable, length: float,
                 nodes: int = _GRID.nodes, pole_spacing: float = _GRID.pole_spacing,
                 balances: str = _GRID.balances, arc_length: np.ndarray | None = None):  # fmt: skip
        self.law = law
        self.length = check_positive("length", length)
        if balances not in BALANCES:
            raise ValueError(f"balances must be one of {BALANCES}, got {balances!r}")
        if arc_length is None:
            check_count("nodes", nodes, 8)
            if not 0 < pole_spacing <= 1:
                raise ValueError(f"pole_spacing must be in (0, 1], got {pole_spacing}")
            xi = np.linspace(0.0, 1.0, nodes + 1)
            arc_length = length * (pole_spacing * xi + (1 - pole_spacing) * xi**3)
        self.s = _checked_nodes(arc_length, length)
        self.nodes = len(self.s) - 1
        self.balances = balances
        #: ds/dξ at the nodes (µm), and the even step of ξ
        self.step = 1.0 / self.nodes
        xi = np.linspace(0.0, 1.0, self.nodes + 1)
        mapping = mirrored_spline(xi, self.s, odd=True)  # (s(ξ), odd)
        self.metric = mapping(xi, 1)
        faces = mapping(xi[:-1] + 0.5 * self.step)
        if np.any(self.metric <= 0) or np.any(faces <= self.s[:-1]) or np.any(faces >= self.s[1:]):
            raise ValueError(
                "the nodes are too uneven for a smooth map s(ξ): its spline turns back between "
                "them (space them more evenly)"
            )
        #: The rings' finite volumes (``balances = "conservative"``), or None: differenced.
        self.volumes = None
        if balances == "conservative":
            self.volumes = WallVolumes(self.s, faces)
        #: R(s) in µm/s, a vectorised callable of the arc length from the pole, and its
        #: values at the nodes
        self.profile = deposition
        self.deposition = np.asarray(deposition(self.s), dtype=float)
        self.fields = 3 if law.fresh else 2
        # ∫₀ˢ f ds′ = ∫₀^ξ f ds/dξ dξ′ by the cumulative Simpson rule, a linear map of f
        self._cumulative = (
            integrate.cumulative_simpson(np.eye(self.nodes + 1), x=xi, axis=0, initial=0.0)
            * self.metric
        )

    def on_nodes(self, arc_length: np.ndarray) -> TipInTime:
        """This law, deposition profile R(s) and balances on other nodes s_j (µm, from 0 to
        the same cut L)."""
        return TipInTime(self.law, self.profile, self.length, balances=self.balances,
                         arc_length=arc_length)  # fmt: skip

    def state_of(self, shape: MechanicalShape) -> np.ndarray:
        """Part 6's steady `shape` on this grid, continued past its end by its shank (a
        cylinder at τ∞ whose fresh material hardens at k as it moves at v_g)."""
        s = self.s
        phi = np.interp(s, shape.s, shape.phi, right=0.5 * np.pi)
        tau = np.interp(s, shape.s, shape.thickness, right=shape.shank_thickness)
        parts = [phi[1:], tau]
        if self.law.fresh:
            fraction = shape.fluidity / self.law.fresh_fluidity
            end = shape.s[-1]
            beyond = fraction[-1] * np.exp(
                -self.law.hardening_rate * np.maximum(s - end, 0.0) / shape.growth_rate
            )
            parts.append(np.where(s <= end, np.interp(s, shape.s, fraction), beyond) * tau)
        return np.concatenate(parts)

    def split(self, state: np.ndarray) -> tuple[np.ndarray, ...]:
        """(φ, τ[, m]) at the nodes 0 … N (of each state of a stack: the last axis)."""
        n, state = self.nodes, np.asarray(state)
        phi = np.concatenate([np.zeros((*state.shape[:-1], 1)), state[..., :n]], axis=-1)
        rest = state[..., n:].reshape(*state.shape[:-1], self.fields - 1, n + 1)
        return (phi, *np.moveaxis(rest, -2, 0))

    def _odd_derivative(self, values: np.ndarray) -> np.ndarray:
        """∂s of an odd field (φ), central to second order; at the pole by the symmetry
        (f₋₁ = −f₁), at the cut one-sided."""
        gradient = np.gradient(values, self.step, axis=-1, edge_order=2) / self.metric
        gradient[..., 0] = values[..., 1] / self.s[1]
        return gradient

    def _upwind(self, values: np.ndarray, speed: np.ndarray) -> np.ndarray:
        """∂s of an even field carried at `speed` along s (τ, m, and V_n, which carries the
        shape's perturbations on the shank): second-order differences in ξ from upwind (the
        field mirrored at the pole; at the cut from behind), which damp the grid's
        oscillations that central differences leave undamped, over ds/dξ."""
        h = self.step
        # (f₋₂, f₋₁ mirrored at the pole, f_N repeated past the cut)
        padded = np.concatenate([values[..., 2:0:-1], values, values[..., -1:]], axis=-1)
        behind = (3 * padded[..., 2:-1] - 4 * padded[..., 1:-2] + padded[..., :-3]) / (2 * h)
        ahead = np.empty_like(values)
        ahead[..., :-2] = (-3 * values[..., :-2] + 4 * values[..., 1:-1] - values[..., 2:]) / (
            2 * h
        )
        ahead[..., -2:] = behind[..., -2:]
        return np.where(speed >= 0, behind, ahead) / self.metric

    def _integral(self, values: np.ndarray) -> np.ndarray:
        """∫₀ˢ values ds′ at every node (the cumulative Simpson rule)."""
        return values @ self._cumulative.T

    def zone_fluidity(self) -> np.ndarray:
        """The secretion law's Φ(s_j) = Π-factor × Φ(s_j) at the nodes, in 1/(MPa s)."""
        if self.law.fluidity is None:
            raise ValueError("the fresh law has no fluidity zone: its Φ = Φ₁ m/τ")
        return self.law.fluidity_scale * self.law.fluidity(self.s)

    def kinematics(self, state: np.ndarray) -> dict:
        """The tip at `state` (or at each of a stack of states): its meridian (r, z, κs,
        κθ), stresses, strain rates, the material's velocity (V_s, V_n), the nodes'
        sliding α and the growth rate v_g."""
        law = self.law
        phi, tau, *fresh = self.split(state)
        r = self._integral(np.cos(phi))
        z = -self._integral(np.sin(phi))
        kappa_s = self._odd_derivative(phi)
        kappa_theta = np.empty_like(phi)
        kappa_theta[..., 1:] = np.sin(phi[..., 1:]) / r[..., 1:]
        kappa_theta[..., 0] = kappa_s[..., 0]
        turn = kappa_s / kappa_theta
        sigma_s, sigma_theta = membrane_stresses(law.pressure, tau, kappa_s, kappa_theta)
        if law.fluidity is None:
            fluidity = law.fresh_fluidity * fresh[0] / tau
        else:
            fluidity = self.zone_fluidity()
        # (σy = 0; the law's Python form, for any stack of states)
        meridional, hoop = flow_law.py_func(fluidity, 1.0, 2 * sigma_s, turn, law.nu)
        inner = (..., slice(1, None))
        source = np.zeros_like(phi)
        source[inner] = (meridional[inner] - turn[inner] * hoop[inner]) / np.sin(phi[inner])
        start = hoop[..., :1] / kappa_theta[..., :1]
        speed = np.sin(phi) * (start + self._integral(source))
        normal = np.zeros_like(phi)
        normal[inner] = (hoop[inner] - speed[inner] * np.cos(phi[inner]) / r[inner]) / (
            kappa_theta[inner]
        )
        sliding = -self._integral(kappa_s * normal)
        growth = speed[..., -1] * np.sin(phi[..., -1]) - normal[..., -1] * np.cos(phi[..., -1])
        return dict(
            phi=phi, r=r, z=z, kappa_s=kappa_s, kappa_theta=kappa_theta, thickness=tau,
            fresh=fresh[0] if fresh else None, fluidity=fluidity, sigma_s=sigma_s,
            sigma_theta=sigma_theta, meridional_strain_rate=meridional, hoop_strain_rate=hoop,
            speed=speed, normal_speed=normal, sliding=sliding,
            growth_rate=growth if growth.ndim else float(growth),
        )  # fmt: skip

    def rates(self, state: np.ndarray) -> np.ndarray:
        """d(state)/dt (module docstring), of a state or of each of a stack."""
        return self.rates_of(self.kinematics(state))

    def rates_of(self, tip: dict) -> np.ndarray:
        """d(state)/dt of the tip whose :meth:`kinematics` are `tip`."""
        phi_rate, relative = self._shape_rate(tip)
        if self.volumes is not None:
            rings = self._rings(self.volumes, tip, phi_rate)
            return np.concatenate([phi_rate[..., 1:], *rings["rates"]], axis=-1)
        areal = tip["meridional_strain_rate"] + tip["hoop_strain_rate"]
        tau = tip["thickness"]
        tau_rate = self.deposition - tau * areal - relative * self._upwind(tau, relative)
        parts = [phi_rate[..., 1:], tau_rate]
        if self.law.fresh:
            m = tip["fresh"]
            parts.append(
                self.deposition - self.law.hardening_rate * m - m * areal
                - relative * self._upwind(m, relative)
            )  # fmt: skip
        return np.concatenate(parts, axis=-1)

    def _shape_rate(self, tip: dict) -> tuple[np.ndarray, np.ndarray]:
        """(∂t φ at the nodes in 1/s, the material's speed past them V_s − α in µm/s)."""
        relative = tip["speed"] - tip["sliding"]
        # (V_n carries the shape on the shank, V_n ≈ V_s δφ: its derivative from upwind)
        phi_rate = tip["sliding"] * tip["kappa_s"] - self._upwind(tip["normal_speed"], relative)
        return phi_rate, relative

    def _rings(self, volumes: WallVolumes, tip: dict, phi_rate: np.ndarray) -> dict:
        """The rings' finite volumes (``balances = "conservative"``, :mod:`.wall_volumes`):
        their areas A_j (µm²), dA_j/dt, the areal flux Φ through their outer faces
        (µm²/s), and of τ (and m) the `fields`, their rings' `sources` (∫2πrR ds, less
        the hardening k m A; µm³/s) and `rates` (µm/s)."""
        ring = 2 * np.pi * tip["r"]
        area, area_rate = volumes.integral(ring), volumes.integral(self._ring_rate(tip, phi_rate))
        strained = volumes.integral(
            ring * (tip["meridional_strain_rate"] + tip["hoop_strain_rate"])
        )
        flux = volumes.areal_flux(strained, area_rate)
        deposited = volumes.integral(ring * self.deposition)
        fields, sources = [tip["thickness"]], [deposited]
        if self.law.fresh:
            fields.append(tip["fresh"])
            sources.append(deposited - self.law.hardening_rate * tip["fresh"] * area)
        rates = [
            volumes.rate(f, source, area, area_rate, flux) for f, source in zip(fields, sources)
        ]
        return dict(area=area, area_rate=area_rate, flux=flux, fields=fields, sources=sources,
                    rates=rates)  # fmt: skip

    def _ring_rate(self, tip: dict, phi_rate: np.ndarray) -> np.ndarray:
        """∂t(2πr) at the nodes (µm/s): −2π∫₀ˢ sin φ ∂t φ ds′."""
        return -2 * np.pi * self._integral(np.sin(tip["phi"]) * phi_rate)

    def budget_errors(self, tip: dict) -> tuple[float, float | None]:
        r"""How far the balances of the tip whose :meth:`kinematics` are `tip` are from
        conserving the wall: the residual of

        .. math::
            \frac{d}{dt}\int_0^L \tau\,dA = \int_0^L R\,dA - 2\pi r\tau(V_s - \alpha)
            \Big|_L,

        d/dt at the nodes (∂t r = −∫₀ˢ sin φ ∂t φ ds′ with ∂t τ from the rates), over
        ∫R dA; and the same of the fresh material (its hardening ∫km dA a sink; None
        under the secretion law). Exactly 0 for the equations; the differenced balances do
        not conserve, so this is the grid's error (Simpson's rule); the rings' finite
        volumes (``balances = "conservative"``) do, to round-off, on their own rings."""
        if self.volumes is not None:
            return self._ring_budgets(self.volumes, tip)
        phi_rate, tau_rate, *fresh_rate = self.split(self.rates_of(tip))
        ring = 2 * np.pi * tip["r"]
        ring_rate = self._ring_rate(tip, phi_rate)
        through = ring[-1] * (tip["speed"][-1] - tip["sliding"][-1])
        total = lambda values: float(integrate.simpson(values, x=self.s))  # noqa: E731
        deposited = total(ring * self.deposition)
        tau = tip["thickness"]
        change = total(ring_rate * tau + ring * tau_rate)
        wall = abs(change - deposited + through * tau[-1]) / deposited
        if not self.law.fresh:
            return wall, None
        m = tip["fresh"]
        change = total(ring_rate * m + ring * fresh_rate[0])
        lost = total(ring * self.law.hardening_rate * m) + through * m[-1]
        return wall, abs(change - deposited + lost) / deposited

    def _ring_budgets(self, volumes: WallVolumes, tip: dict) -> tuple[float, float | None]:
        """The budget errors (:meth:`budget_errors`) of the rings' finite volumes."""
        rings = self._rings(volumes, tip, self._shape_rate(tip)[0])
        carried = (rings["area"], rings["area_rate"], rings["flux"])
        deposited = float(np.sum(rings["sources"][0]))
        errors = [
            abs(volumes.budget_residual(field, rate, source, *carried)) / deposited
            for field, rate, source in zip(rings["fields"], rings["rates"], rings["sources"])
        ]
        return errors[0], (errors[1] if self.law.fresh else None)

    def jacobian(self, state: np.ndarray) -> np.ndarray:
        """∂(rates)/∂(state) by forward differences (dense, 1/s)."""
        return differenced(self.rates, state, stacked=True)

    def with_law(self, law: WallLaw) -> TipInTime:
        """This grid and deposition under another `law`."""
        tip = object.__new__(TipInTime)
        tip.__dict__.update(self.__dict__, law=law)
        return tip

    def with_deposition(self, deposition: np.ndarray) -> TipInTime:
        """This grid and law with another deposition R(s_j) (µm/s, at the nodes)."""
        tip = self.with_law(self.law)
        tip.deposition = np.asarray(deposition, dtype=float)
        tip.profile = interpolate.PchipInterpolator(self.s, tip.deposition, extrapolate=False)
        return tip

    def steady_state(self, start: np.ndarray, reduction: float = 1e-9, steps: int = 20):
        """The discrete steady state (rates = 0) by Newton's method from `start`, and the
        tip whose law it is steady under.

        Under the secretion law a steady tube exists only at one Π = pΦ₀w/R(0) (part 6's
        eigenvalue), whose discrete value differs from part 6's by the grid's error: the
        factor on Φ is solved for too. Its steady states are a family, τ → λτ, V → V/λ (the
        thickness scale is neutral: τ∞ is the wall's history, an input as in part 6); the
        one with the start's τ at the cut is taken. The fresh law's steady tip is one.

        Raises:
            RuntimeError: if the rates do not fall by `reduction` (or to
                :data:`STEADY_ROUND_OFF` N² of max R, for a start that is steady already)
                in `steps` steps.
        """
        law, cut = self.law, 2 * self.nodes  # (τ at the cut: φ takes N entries, τ N + 1)
        if law.fresh:
            unknowns, equations = np.array(start, dtype=float), self.rates
        else:
            unknowns = np.append(start, law.fluidity_scale)

            def equations(x):  # (of a stack of unknowns too: one factor on Φ each)
                tip = self.with_law(dataclasses.replace(law, fluidity_scale=x[..., -1:]))
                held = first * (x[..., cut : cut + 1] / start[cut] - 1)
                return np.concatenate([tip.rates(x[..., :-1]), held], axis=-1)

        first = np.abs(self.rates(np.asarray(start, dtype=float))).max()
        floor = STEADY_ROUND_OFF * self.nodes**2 * np.abs(self.deposition).max()  # (µm/s)
        residual = equations(unknowns)
        for step in range(steps):
            if np.abs(residual).max() <= max(reduction * first, floor):
                break
            jacobian = differenced(equations, unknowns, stacked=True)
            try:  # (an ill-conditioned step is judged by the residual it leaves)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", linalg.LinAlgWarning)
                    unknowns = unknowns - linalg.solve(jacobian, residual)
            except (linalg.LinAlgError, ValueError) as err:  # (singular, or not finite)
                raise RuntimeError(
                    f"the tip in time has no steady state near its start: Newton's step "
                    f"{step + 1} is singular ({err})"
                ) from err
            residual = equations(unknowns)
        else:
            raise RuntimeError(
                f"the tip in time has no steady state near its start: its rates fell from "
                f"{first:.3g} to {np.abs(residual).max():.3g} in {steps} Newton steps"
            )
        if law.fresh:
            return unknowns, self
        scale = float(unknowns[-1])
        return unknowns[:-1], self.with_law(dataclasses.replace(law, fluidity_scale=scale))

    def spectrum(self, state: np.ndarray) -> np.ndarray:
        """The eigenvalues (1/s) of the linearised rates at `state`, rightmost first (the
        pole's frame and the arc-length grid leave no translation or relabelling mode)."""
        return rightmost_first(self.jacobian(state))

    def leading_eigenvalue(self, state: np.ndarray, jacobian: np.ndarray | None = None) -> complex:
        """The rightmost eigenvalue (1/s) at the steady `state` (of its `jacobian`, default
        the rates'), the neutral thickness scale of the secretion law (the eigenvector
        (0, τ), eigenvalue 0) left out."""
        values, vectors = linalg.eig(self.jacobian(state) if jacobian is None else jacobian)
        if not self.law.fresh:
            scale = np.concatenate([np.zeros(self.nodes), self.split(state)[1]])
            along = np.abs(scale @ vectors) / (
                np.linalg.norm(scale) * np.linalg.norm(vectors, axis=0)
            )
            values = values[along < NEUTRAL_ALIGNMENT]
        return complex(values[np.argmax(values.real)])

    def frozen_spectrum(self, state: np.ndarray) -> np.ndarray:
        """The eigenvalues (1/s) of τ (and m) with the shape frozen, rightmost first."""
        block = self.jacobian(state)[self.nodes :, self.nodes :]
        return rightmost_first(block)


def _checked_nodes(arc_length, length: float) -> np.ndarray:
    """The nodes s_j as floats, checked: 0 first, the cut `length` last, increasing, 9 or
    more of them."""
    s = np.array(arc_length, dtype=float)
    if s.ndim != 1 or len(s) < 9:
        raise ValueError(f"the grid needs 9 or more nodes, got {s.shape}")
    if s[0] != 0 or not np.isclose(s[-1], length, rtol=1e-12) or np.any(np.diff(s) <= 0):
        raise ValueError(f"the nodes must rise from 0 to the cut L = {length:g} µm")
    s[-1] = length
    return s


def mirrored_spline(x: np.ndarray, values: np.ndarray, odd: bool) -> interpolate.CubicSpline:
    """The cubic spline of `values` at the points 0 = x_0 < x_1 < … and at their mirror
    images −x_j, where the values are mirrored too (odd: −values; even: values), so the
    spline has the field's symmetry at 0 (not-a-knot at the ends: a cubic exactly)."""
    sign = -1.0 if odd else 1.0
    return interpolate.CubicSpline(
        np.concatenate([-x[:0:-1], x]), np.concatenate([sign * values[:0:-1], values])
    )


def rightmost_first(matrix: np.ndarray) -> np.ndarray:
    """The eigenvalues of `matrix`, rightmost (largest real part) first."""
    values = linalg.eigvals(matrix)
    return values[np.argsort(-values.real)]


def differenced(function: Callable, x: np.ndarray, stacked: bool = False) -> np.ndarray:
    """∂ function/∂x by forward differences (dense); a `stacked` function takes a stack of
    points (its last axis the point) and is evaluated once on all the shifted ones."""
    x = np.asarray(x, dtype=float)
    shifts = JACOBIAN_STEP * np.maximum(np.abs(x), 1e-3)
    moved = x + np.diag(shifts)  # (row j: x shifted in x_j)
    if stacked:
        stack = function(np.vstack([x, moved]))
        return ((stack[1:] - stack[0]) / shifts[:, None]).T
    base = function(x)
    return np.column_stack([(function(row) - base) / shift for row, shift in zip(moved, shifts)])
