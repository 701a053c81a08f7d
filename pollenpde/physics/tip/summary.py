r"""The numbers of the self-consistent tip (part 5), beside its reference dome, with
units (:func:`tip_summary`), and the wall's numbers under the mechanics (part 6,
:func:`mechanics_summary`).

Units: µm, s, MPa.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import integrate

from ..constants import GROWTH_RATE_PER_MIN
from ..wall import WallShape
from ..wall.mechanical_shape import MechanicalShape
from ..wall.outline import distances_from_curve
from .delivery import CAPILLARY_FRACTION
from .solve import TipSolution


def meridian_distance(a: WallShape, b: WallShape) -> float:
    """The largest distance of either meridian from the other, each continued by its
    shank down to the deeper dome's end, in units of a (a symmetric Hausdorff distance)."""
    depth = max(a.length, b.length)

    def outline(shape):
        return np.column_stack(
            [np.append(shape.r, shape.radius), np.append(shape.z, -depth - shape.radius)]
        )

    first, second = outline(a), outline(b)
    largest = max(
        distances_from_curve(first, second).max(), distances_from_curve(second, first).max()
    )
    return float(largest / a.radius)


def deposition_mismatch(solution: TipSolution) -> float:
    """max over s of ∣∫₀ˢ r R_delivered ds − τ v_g r sin φ∣ / (τ v_g a): how far the
    deposition the transport delivers is from the one the dome needs (mass balance
    across each parallel circle, the well-conditioned form of R = τ v_g cos φ (κs + κθ))."""
    shape = solution.shape
    delivered = integrate.cumulative_simpson(
        shape.r * solution.delivery.deposition(shape.s), x=shape.s, initial=0.0
    )
    need = solution.thickness * solution.growth_rate
    return float(
        np.max(np.abs(delivered - need * shape.r * np.sin(shape.phi))) / (need * shape.radius)
    )


class WallLawWarning(UserWarning):
    """A tip that no wall of part 1 builds: under the orthogonal step its flow coupling
    ν = (1 − κs/κθ)/2 leaves [0, ½] (its extensibility Φ is undefined there); under the
    mechanics a strain rate falls below 0 or the thickness to 0."""


def tip_summary(solution: TipSolution, reference_name: str = "the SI's dome") -> tuple[dict, dict]:
    """The numbers of the self-consistent tip beside its reference dome (the start;
    `reference_name` names it), with units.

    Under the orthogonal step, warns (:class:`WallLawWarning`) when the ν the tip
    needs leaves [0, ½]; under the mechanics, adds the wall's numbers
    (:func:`mechanics_summary`).

    Returns:
        (values, units); the keys ending in ``_reference`` are the reference dome's.
    """
    shape, reference, delivery = solution.shape, solution.reference, solution.delivery
    mechanics = solution.mechanics
    built = shape if mechanics is None else mechanics  # the meridian the wall builds
    radius = built.radius
    s = np.linspace(0.0, delivery.wall_end, len(shape.s) if mechanics is None else 4001)
    r = np.interp(s, built.s, built.r, right=radius)  # (the shank beyond the dome)
    deposition = delivery.deposition(s)

    def on_wall(values):  # ∫ values dA over the wall that R(s) covers, µm² × unit
        return float(integrate.simpson(2 * np.pi * r * values, x=s))

    total = on_wall(deposition)
    held = solution.radius_mode == "held"
    values = {
        "shape_builder": "orthogonal" if mechanics is None else "mechanics",
        "radius": radius,
        "radius_reference": reference.radius,
        "growth_rate_per_min": solution.growth_rate * 60,
        "growth_rate_si_per_min": GROWTH_RATE_PER_MIN,
        "thickness_times_growth_rate": solution.thickness * solution.growth_rate * 60,
        "dome_length_over_radius": built.length / radius,
        "dome_length_over_radius_reference": reference.length / reference.radius,
        "apex_curvature_times_radius": float(built.kappa_s[0] * radius),
        "apex_curvature_times_radius_reference": float(reference.kappa_s[0] * reference.radius),
        "distance_from_reference": meridian_distance(shape, reference),
        "fusion_weighted_position": on_wall(s * deposition) / total,
        "fusion_weighted_position_over_arc_length": (
            on_wall(s * deposition) / total / built.arc_length
        ),
        "fixed_point_residual": solution.changes[-1],
        "iterations": solution.iterations,
        "fusion_faces_over_wall": float(
            delivery.face_flux.sum() * delivery.model.params.vesicle_volume / total
        ),
        "capillary_length": delivery.capillary_length,
        "max_volume_fraction": float(
            delivery.model.density(delivery.state).data.max() * delivery.model.params.vesicle_volume
        ),
        "reference_dome": reference_name,
        "flow": delivery.model.params.flow,
    }
    units = {
        "shape_builder": "what builds the shape: the wall's mechanics or orthogonal growth",
        "flow": "the vesicles' velocity: prescribed (motors) or computed (Stokes)",
        "radius": f"µm (a, {'held: the reference dome' if held else 'predicted'})",
        "radius_reference": "µm (a of the reference dome)",
        "growth_rate_per_min": "µm/min (v_g, predicted: ∫R dA / (2π a τ∞), or by k)",
        "growth_rate_si_per_min": "µm/min (the SI's pollen tube)",
        "thickness_times_growth_rate": "µm²/min (τ∞ v_g, independent of τ∞)",
        "dome_length_over_radius": "dome length / a (mechanics: to 1 − r/a = 1e-4)",
        "dome_length_over_radius_reference": "dome length / a of the reference dome",
        "apex_curvature_times_radius": "κ₀ a",
        "apex_curvature_times_radius_reference": "κ₀ a of the reference dome",
        "distance_from_reference": "largest distance from the reference dome's meridian / a",
        "fusion_weighted_position": "µm (∫ s R dA / ∫ R dA)",
        "fusion_weighted_position_over_arc_length": "of the dome's S",
        "fixed_point_residual": "max |Δr|, |Δz| / a of the last step",
        "iterations": "transport solves",
        "fusion_faces_over_wall": "fusion through the grid's faces / ∫ R dA of the wall",
        "capillary_length": f"µm (L_c, at most {CAPILLARY_FRACTION} × the front's half-width)",
        "max_volume_fraction": "largest ρ V_ves in the tube",
        "reference_dome": "the start, beside which the tip is set",
    }
    if mechanics is None:
        values["deposition_mismatch"] = deposition_mismatch(solution)
        values["nu_range"] = _orthogonal_nu_range(shape)
        units["deposition_mismatch"] = "max_s |∫ r R ds − τ v_g r sin φ| / (τ v_g a)"
        units["nu_range"] = "min, max of ν = (1 − κs/κθ)/2 the wall must have"
    else:
        if not mechanics.physical:
            warnings.warn(
                f"the wall the mechanics builds is not a wall of part 1: a strain rate "
                f"reaches {mechanics.both_strain_rates.min():.3g} 1/s (below 0, compression) "
                f"or the thickness 0; its numbers describe that wall, not a growing one",
                WallLawWarning, stacklevel=2,
            )  # fmt: skip
        more, more_units = mechanics_summary(mechanics, reference, solution.radius_mode)
        values.update(more)
        units.update(more_units)
    return values, units


def _orthogonal_nu_range(shape: WallShape) -> list[float]:
    """[min, max] of the ν = (1 − κs/κθ)/2 that an orthogonally grown `shape` needs;
    warns (:class:`WallLawWarning`) where it leaves [0, ½]."""
    low, high = float(np.min(shape.nu)), float(np.max(shape.nu))
    if low < -1e-6 or high > 0.5 + 1e-6:
        warnings.warn(
            f"the flow coupling this tip needs, ν = (1 − κs/κθ)/2, reaches [{low:.3g}, "
            f"{high:.3g}], outside [0, 1/2] (where R(s) ends steeply, κs diverges): no "
            f"Lockhart wall (SI eq. 3) builds this dome, and Φ(s) is undefined there",
            WallLawWarning, stacklevel=3,
        )  # fmt: skip
    return [low, high]


#: The range of shank thicknesses τ∞ (µm) that the fresh law may predict without a
#: warning: a tenth to ten times the SI's 0.2 µm ([R] choice).
THICKNESS_RANGE = (0.02, 2.0)


class WallThicknessWarning(UserWarning):
    """The fresh law predicts a shank wall thickness outside :data:`THICKNESS_RANGE`."""


def mechanics_summary(shape: MechanicalShape, reference, radius_mode: str) -> tuple[dict, dict]:
    """The wall's numbers of a mechanical tip beside its `reference` dome (a WallShape),
    with units; `radius_mode` says whether its radius was predicted or held."""
    a = shape.radius
    rates = shape.both_strain_rates
    values = {
        "radius_mode": radius_mode,
        "length_99_over_radius": shape.length_99 / a,
        "length_99_over_radius_reference": reference.axial_length(0.99) / reference.radius,
        "length_999_over_radius": shape.length_999 / a,
        "length_999_over_radius_reference": reference.axial_length(0.999) / reference.radius,
        "pole_thickness_over_shank": float(shape.thickness[0] / shape.shank_thickness),
        "smallest_strain_rate": float(rates.min()),
        "largest_strain_rate": float(rates.max()),
        "wall_physical": shape.physical,
        "fluidity_width": shape.width,
        "mechanics_eigenvalue": shape.eigenvalue,
        "flow_coupling": float(shape.nu[0]),
        "shank_thickness": shape.shank_thickness,
        "extensibility_law": shape.law,
    }
    if shape.law == "fresh":
        values["fresh_fluidity"] = shape.fresh_fluidity
        values["hardening_rate"] = shape.hardening_rate
        low, high = THICKNESS_RANGE
        if not low <= shape.shank_thickness <= high:
            warnings.warn(
                f"the fresh law predicts a shank wall {shape.shank_thickness:.3g} µm thick, "
                f"outside [{low:g}, {high:g}] µm: τ∞ v_g = {shape.mass_flux * 60:.3g} µm²/min "
                f"is what the transport delivers, so at k = {shape.hardening_rate:g} 1/s "
                f"(v_g = {shape.growth_rate * 60:.3g} µm/min) the wall is implausible; a "
                f"lower k thickens it",
                WallThicknessWarning, stacklevel=3,
            )  # fmt: skip
    units = {
        "radius_mode": "predicted by the mechanics, or held (w_Φ solved for it)",
        "length_99_over_radius": "L99 / a: axial distance from the pole to r = 0.99 a",
        "length_99_over_radius_reference": "L99 / a of the reference dome",
        "length_999_over_radius": "L999 / a: to r = 0.999 a",
        "length_999_over_radius_reference": "L999 / a of the reference dome",
        "pole_thickness_over_shank": "τ(0) / τ∞",
        "smallest_strain_rate": "1/s (min of ε̇s, ε̇θ: ≥ 0 on a growing wall)",
        "largest_strain_rate": "1/s (max of ε̇s, ε̇θ)",
        "wall_physical": "ε̇s, ε̇θ ≥ 0, τ > 0 and ν ∈ [0, 1/2] everywhere",
        "fluidity_width": "µm (w_Φ, or R's width without a fluidity zone; of Π)",
        "mechanics_eigenvalue": "Π = p Φ₀ w / R(0) (secretion law), ε̇₀ in 1/s (fresh law)",
        "flow_coupling": "ν of the wall",
        "shank_thickness": "µm (τ∞: [wall] thickness, predicted under the fresh law)",
        "extensibility_law": "the extensibility's law: secretion or fresh",
        "fresh_fluidity": "1/(MPa s) (Φ₁ of fresh wall; solved when the radius is held)",
        "hardening_rate": "1/s (k, at which fresh wall hardens)",
    }
    return values, units
