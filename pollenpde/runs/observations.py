"""The model held against the SI's claims and published observations.

For the actin run, :func:`actin_claims` turns the SI's statements about it
into computed checks with the thresholds of :class:`ActinClaimTargets`, and
:func:`fringe_time_scales` converts its t_i into the times the SI's reading
of time as distance implies.

:func:`scorecard` computes, for one run definition (a 2-D section or a 3-D
tube), one row per claim: its value, its target and whether it holds. Every
value is computed from steady states of the model; thresholds are written in
:data:`TARGETS` with the observation they come from (docs/model.md, part 4).
:func:`calibrate_vesicles` picks free parameters (by default the supply ρ_s)
so that named outputs meet their targets, with scipy.optimize; :func:`calibrated_supply`
calibrates a run's ρ_s at run time, on whichever flow, binding and orientation it has.

Sources of the targets:

- SI (Kroeger et al. 2009): V-shaped accumulation in the cone; growth arrest
  and blocked secretion "not significantly different" from normal growth;
  the flux pattern only marginally affected by where secretion happens.
- Bove et al. 2008 (Plant Physiol 147:1646, lily, STICS and FRAP): a reverse
  fountain, forward in the cortex and rearward in the centre; vesicles in an
  annulus at the apex's shoulder, the extreme apex depleted.
- Volumetric STICS in Camellia (arXiv 2603.27484): a backward axial corridor
  faster than the forward cortical flow, about 2 µm wide.
- Myosin XI: at most about 7 µm/s.
- Fusion runs at about ten times the wall's need (order of magnitude).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
from scipy import optimize

from ..physics.actin import wrap_angle
from ..physics.constants import MYOSIN_XI_SPEED, PACKING_LIMIT, SI_FRINGE_STEPS
from ..physics.vesicles import (
    apex_profile,
    balance,
    pattern_difference,
    region_density,
    streaming,
)
from .claim_targets import ActinClaimTargets

#: Largest relative L2 difference and flux angle (rad) that count as "not significantly
#: different" (the SI gives no number; 0.2 and 0.2 rad ≈ 11° are our choice).
SAME_PATTERN = (0.2, 0.2)
#: Width of the backward corridor in µm (volumetric STICS: about 2 µm) and the range we accept.
CORRIDOR_WIDTH = (2.0, 1.0, 3.0)
#: Delivered over secreted vesicles: about 10, accepted within the order of magnitude.
SUPPLY_RATIO = (10.0, 3.0, 30.0)
#: The extreme apex counts as depleted below this fraction of the dome's peak density.
APEX_DEPLETION = 0.8


@dataclasses.dataclass(frozen=True)
class Row:
    """One claim: the computed value (None where it is undefined, e.g. a ratio to no
    secretion), the target in words, whether it holds."""

    value: float | None
    target: str
    holds: bool

    def to_dict(self) -> dict:
        """As summary.json writes it."""
        value = None if self.value is None else float(self.value)
        return {"value": value, "target": self.target, "holds": bool(self.holds)}


def flow_scorecard(values: dict, target: float) -> dict[str, Row]:
    """The computed streaming (part 7) against volumetric STICS: the calibrated backward
    speed (its `target`, µm/s), the corridor it predicts, and the motors' limit, from the
    flow's summary `values`."""
    width, low, high = CORRIDOR_WIDTH
    speed = values["backward_speed_max"]
    fastest = values["fastest_flow_speed"]
    return {
        "backward speed, calibrated (µm/s)": Row(
            speed, f"{target:g} ± 5 % (vSTICS)", abs(speed - target) <= 0.05 * target),
        "backward corridor width (µm)": Row(
            values["flow_corridor_width"], f"≈ {width:g} ({low:g}–{high:g}, STICS)",
            low <= values["flow_corridor_width"] <= high),
        "flow speeds (µm/s)": Row(fastest, f"≤ {MYOSIN_XI_SPEED:g} (myosin XI)",
                                  fastest <= MYOSIN_XI_SPEED),
    }  # fmt: skip


def scorecard(run) -> dict[str, Row]:
    """Every claim for one vesicle run definition (its geometry), computed.

    Args:
        run: A :class:`~pollenpde.runs.definitions.VesicleRun` (its ρ_s calibrated for
            its geometry, flow and binding unless given, :func:`calibrated_supply`); its
            scenario is replaced by normal growth, growth arrest and blocked secretion,
            and its secretion profile by the shoulder profile, as each claim needs.
    """
    run = calibrated_supply(run).run
    params = run.vesicles.calibrated()

    def steady(**changes):
        variant = dataclasses.replace(run, vesicles=dataclasses.replace(params, **changes))
        model = variant.make_model()
        return model, model.steady_state()

    normal = steady(scenario="normal")
    arrest = steady(scenario="arrest")
    blocked = steady(scenario="no-secretion")
    shoulder = steady(scenario="normal", secretion_profile="shoulder")
    model, state = normal
    budget = balance(model, state)
    ratio = budget["delivered"] / budget["secretion"] if budget["secretion"] > 0 else None
    arrested, not_secreting = (
        pattern_difference(*normal, *arrest),
        pattern_difference(*normal, *blocked),
    )
    moved = pattern_difference(*normal, *shoulder)
    flows, apex = streaming(model, state), apex_profile(model, state)
    cone = region_density(model, state, "clear_zone") / region_density(model, state, "shank")
    fraction = float(model.density(state).data.max() * params.vesicle_volume)
    limit_l2, limit_angle = SAME_PATTERN
    low, high = SUPPLY_RATIO[1:]
    width_low, width_high = CORRIDOR_WIDTH[1:]
    speed_ratio = flows["backward_speed"] / max(flows["forward_speed"], 1e-300)
    top_speed = (  # the motors' speeds, or the flow they drive
        max(params.forward_speed, params.backward_speed)
        if model.flow is None
        else model.flow.fastest_speed
    )
    packing = params.max_volume_fraction or PACKING_LIMIT
    return {
        "V-shaped accumulation: clear zone / shank density": Row(cone, "> 1 (SI)", cone > 1),
        "growth arrest: density L2": Row(arrested["density_l2"], f"< {limit_l2} (SI)",
                                         arrested["density_l2"] < limit_l2),
        "growth arrest: flux angle (rad)": Row(arrested["flux_angle"], f"< {limit_angle} (SI)",
                                               arrested["flux_angle"] < limit_angle),
        "blocked secretion: flux angle (rad)": Row(
            not_secreting["flux_angle"], f"< {limit_angle} (SI)",
            not_secreting["flux_angle"] < limit_angle),
        "secretion moved to the shoulder: flux angle (rad)": Row(
            moved["flux_angle"], f"< {limit_angle} (SI: marginal)",
            moved["flux_angle"] < limit_angle),
        "reverse fountain: cortex flux forward, axis flux backward": Row(
            flows["cortex_flux"] * flows["axis_flux"], "< 0 (Bove et al. 2008)",
            flows["cortex_flux"] > 0 > flows["axis_flux"]),
        "apex depleted: apex / peak density in the dome": Row(
            apex["apex_over_peak"], f"< {APEX_DEPLETION}, peak off the axis (Bove et al. 2008)",
            apex["apex_over_peak"] < APEX_DEPLETION and apex["peak_distance"] > 1.0),
        "backward corridor faster: backward / forward speed": Row(
            speed_ratio, "> 1 (STICS, Camellia)", speed_ratio > 1),
        "backward corridor width (µm)": Row(
            flows["corridor_width"],
            f"≈ {CORRIDOR_WIDTH[0]:g} ({width_low:g}–{width_high:g}, STICS)",
            width_low <= flows["corridor_width"] <= width_high),
        "motor speeds (µm/s)": Row(top_speed, f"≤ {MYOSIN_XI_SPEED:g} (myosin XI)",
                                   top_speed <= MYOSIN_XI_SPEED),
        "largest volume fraction": Row(fraction, f"≤ {packing:g} (packing)", fraction <= packing),
        "delivered / secretion": Row(ratio, f"≈ {SUPPLY_RATIO[0]:g} ({low:g}–{high:g}, reviews)",
                                     ratio is not None and low <= ratio <= high),
    }  # fmt: skip


#: The SI's two claims that the regime map shows (:func:`si_claims`).
SI_CLAIMS = ("V-shaped accumulation", "growth arrest not different")


def si_claims(values: dict) -> dict[str, bool]:
    """The SI's two claims from a vesicle job's numbers (``summary.json``).

    Returns:
        ``{claim: holds}`` for ``"V-shaped accumulation"`` (the clear zone denser
        than the shank) and ``"growth arrest not different"`` (density L2 and
        flux angle below :data:`SAME_PATTERN`).
    """
    limit_l2, limit_angle = SAME_PATTERN
    cone = values["clear_zone_over_shank"] > 1
    arrest = values["arrest_density_l2"] < limit_l2 and values["arrest_flux_angle"] < limit_angle
    return dict(zip(SI_CLAIMS, (cone, arrest)))


@dataclasses.dataclass(frozen=True)
class Calibration:
    """The outcome of :func:`calibrate_vesicles`.

    Attributes:
        parameters: The free parameters' calibrated values, by name.
        achieved: Each target output's value at them.
        evaluations: Steady states computed.
        run: The calibrated run definition.
    """

    parameters: dict
    achieved: dict
    evaluations: int
    run: object


#: Largest relative miss of delivered/secretion = 10 that the run-time calibration of ρ_s
#: accepts (:func:`calibrated_supply`), and the most steady states it may take.
SUPPLY_TOLERANCE, SUPPLY_EVALUATIONS = 1e-3, 12


@dataclasses.dataclass(frozen=True)
class SupplyCalibration:
    """A run's ρ_s, calibrated (:func:`calibrated_supply`).

    Attributes:
        run: The run with ``inflow_density`` set.
        ratio: delivered/secretion at that ρ_s (None: given, not computed).
        evaluations: Steady states computed (1: the geometry's tabled ρ_s holds).
        how: ``"given"`` (the run's own ρ_s); ``"table"`` (the geometry's, which meets
            the target, or where the dome secretes nothing to calibrate against); ``"run"``
            (calibrated for this run); or ``"nearest"`` (no supply meets the target: the
            one tried whose ratio was nearest, with a :class:`SupplyWarning`).
    """

    run: object
    ratio: float | None
    evaluations: int
    how: str


class SupplyWarning(UserWarning):
    """No supply ρ_s meets delivered = 10 × secretion on a run's tube."""


def calibrated_supply(run, target: float = SUPPLY_RATIO[0]) -> SupplyCalibration:
    """`run` with ρ_s calibrated so that delivered = `target` × secretion in normal growth,
    on its own flow, binding, orientation and geometry; a run whose ``inflow_density`` is
    given keeps it, and one with no secretion (R̄ = 0) takes the table's.

    Secant steps in ln ρ_s against ln(delivered/secretion) from the geometry's tabled ρ_s
    (:data:`~pollenpde.physics.vesicles.CALIBRATIONS`, calibrated on the motors' field),
    kept inside the bracket of supplies known to give too little and too much (a supply
    that cannot meet a prescribed secretion gives too little), to
    :data:`SUPPLY_TOLERANCE`, and below packing. Where the ratio cannot reach the target
    (on the computed 2-D flow the least supply that still feeds the prescribed secretion
    delivers 10.4 × it) the bracket closes on that edge, and the supply tried whose ratio
    was nearest the target is taken, with a :class:`SupplyWarning` naming both.
    """
    params = run.vesicles
    if params.inflow_density is not None:
        return SupplyCalibration(run, None, 0, "given")

    def at(supply, **changes):
        changed = dataclasses.replace(params, inflow_density=supply, **changes)
        return dataclasses.replace(run, vesicles=changed)

    if params.mean_fusion_rate <= 0:  # no secretion to calibrate against
        return SupplyCalibration(at(params.supply), None, 0, "table")

    low, high = 0.0, 0.95 * params.capacity  # (a supply at packing cannot enter)
    supply, tried = params.supply, {}  # supply → delivered/secretion (0: cannot feed)
    for evaluation in range(1, SUPPLY_EVALUATIONS + 1):
        normal = at(supply, scenario="normal")  # (a property of the supply, whatever the scenario)
        ratio = tried[supply] = _outputs(normal).get("delivered_over_secretion", 0.0)
        if abs(ratio / target - 1) <= SUPPLY_TOLERANCE:
            return SupplyCalibration(
                at(supply), ratio, evaluation, "table" if evaluation == 1 else "run"
            )
        low, high = (supply, high) if ratio < target else (low, supply)
        supply = _next_supply(tried, target, low, high)
        # the bracket closed; 1 % wide on the edge of the supplies that feed the wall
        width = SUPPLY_TOLERANCE if tried.get(low, 0.0) > 0 else 10 * SUPPLY_TOLERANCE
        if high / max(low, 1e-300) < 1 + width:
            break
    fed = {supply: ratio for supply, ratio in tried.items() if ratio > 0}
    if not fed:
        raise ValueError("[vesicles] inflow_density: no supply below packing feeds the wall's "
                         "secretion on this tube; lower mean_fusion_rate_per_min")  # fmt: skip
    supply = min(fed, key=lambda value: abs(math.log(fed[value] / target)))
    warnings.warn(
        f"[vesicles] inflow_density: no supply below packing meets delivered = {target:g} × "
        f"secretion on this tube ({params.flow} flow, binding {params.binding!r}); the "
        f"nearest, {fed[supply]:.3g} ×, at ρ_s = {supply:.4g} vesicles/µm³",
        SupplyWarning, stacklevel=2,
    )  # fmt: skip
    return SupplyCalibration(at(supply), fed[supply], len(tried), "nearest")


def _next_supply(tried: dict, target: float, low: float, high: float) -> float:
    """The secant step in (ln ρ_s, ln ratio) of the last two supplies `tried` that fed the
    wall (slope 1 from one), or the bracket's geometric middle where the step leaves
    (low, high)."""
    points = [(math.log(s), math.log(r)) for s, r in tried.items() if r > 0]
    x1, y1 = points[-1] if points else (math.log(high), 0.0)
    slope = 1.0
    if len(points) > 1 and points[-2][0] != x1:
        slope = (y1 - points[-2][1]) / (x1 - points[-2][0])
    step = math.exp(x1 + (math.log(target) - y1) / (slope if slope > 0.05 else 1.0))
    if low < step < high and points:
        return step
    return math.sqrt(max(low, high / 64) * high)


def _outputs(run) -> dict:
    """The outputs a calibration can target, of one steady state (or NaN if none exists)."""
    model = run.make_model()
    try:
        state = model.steady_state()
    except ValueError:  # the supply cannot meet the secretion
        return {}
    budget = balance(model, state)
    return {
        "delivered_over_secretion": budget["delivered"] / budget["secretion"],
        "clear_zone_over_shank": region_density(model, state, "clear_zone")
        / region_density(model, state, "shank"),
        "max_volume_fraction": float(model.density(state).data.max() * model.params.vesicle_volume),
    }


def calibrate_vesicles(run, targets=None, free=("inflow_density",), bounds=None) -> Calibration:
    """Pick free vesicle parameters so that named outputs meet their targets.

    Minimises Σ ln(output/target)² over the logarithms of the free
    parameters with scipy's bounded Nelder–Mead (deterministic, so a
    recalibration gives the same numbers). A parameter set whose prescribed
    secretion the supply cannot meet counts as far off.

    Args:
        run: The :class:`~pollenpde.runs.definitions.VesicleRun` to start from.
        targets: ``{output: value}``; outputs ``delivered_over_secretion``
            (default 10), ``clear_zone_over_shank``, ``max_volume_fraction``.
        free: Names of :class:`~pollenpde.physics.vesicles.VesicleParameters` fields.
        bounds: ``{name: (low, high)}`` for the free parameters (default:
            a factor 20 around the start, within the field's own range).

    Returns:
        The :class:`Calibration`.

    Raises:
        ValueError: for an unknown output or parameter, or targets that no
            value within the bounds meets to 1 %.
    """
    targets = {"delivered_over_secretion": SUPPLY_RATIO[0]} if targets is None else targets
    known = set(_OUTPUT_NAMES)
    if not set(targets) <= known:
        raise ValueError(
            f"unknown targets {sorted(set(targets) - known)}; allowed: {sorted(known)}"
        )
    start = {name: float(getattr(run.vesicles.calibrated(), name)) for name in free}
    bounds = {name: (value / 20, value * 20) for name, value in start.items()} | (bounds or {})
    evaluations = 0

    def variant(logs):
        values = dict(zip(free, np.exp(logs)))
        return dataclasses.replace(run, vesicles=dataclasses.replace(run.vesicles, **values))

    def misfit(logs):
        nonlocal evaluations
        evaluations += 1
        outputs = _outputs(variant(logs))
        if not outputs:
            return 1e3
        return sum(math.log(outputs[key] / value) ** 2 for key, value in targets.items())

    limits = [tuple(math.log(b) for b in bounds[name]) for name in free]
    result = optimize.minimize(
        misfit, [math.log(start[name]) for name in free], method="Nelder-Mead",
        bounds=limits, options={"xatol": 1e-4, "fatol": 1e-10, "maxfev": 200},
    )  # fmt: skip
    calibrated = variant(result.x)
    achieved = {key: _outputs(calibrated).get(key, math.nan) for key in targets}
    for key, value in targets.items():
        if not abs(achieved[key] / value - 1) < 0.01:
            raise ValueError(
                f"calibration missed {key} = {value}: reached {achieved[key]:.4g} within {bounds}"
            )
    parameters = {name: float(getattr(calibrated.vesicles, name)) for name in free}
    return Calibration(parameters, achieved, evaluations, calibrated)


_OUTPUT_NAMES = ("delivered_over_secretion", "clear_zone_over_shank", "max_volume_fraction")


# --- the actin run against the SI's statements --------------------------------------


#: Where the fringe sits behind the tip in µm (Lovy-Wheeler et al. 2005, lily).
FRINGE_DISTANCE = (1.0, 5.0)


def actin_claims(values: dict, targets: ActinClaimTargets | None = None) -> dict[str, Row]:
    """The SI's statements about an actin run, computed from its run summary.

    Args:
        values: The run's :func:`~pollenpde.physics.actin.run_summary`.
        targets: The thresholds (default: :class:`ActinClaimTargets`).

    Returns:
        name → :class:`Row`: a sudden rise of ∫∫N; a near-uniform density at
        t_i; a network fraction at t_i between its initial and final values;
        Θ̄(x) linear per eq. 22 (slope L/π, R² unweighted and weighted by the
        density); two late bundles; t_i near 10⁴ Δt.
    """
    t = ActinClaimTargets() if targets is None else targets
    start, final = values["network_fraction_initial"], values["network_fraction_final"]
    between = (values["network_fraction_at_fringe"] - start) / (final - start)
    slope = abs(values["slope_over_pi_per_length"])
    bundles = max(
        abs(wrap_angle(values["late_orientation_axis"] + math.pi / 2)),
        abs(wrap_angle(values["late_orientation_cortex"] - math.pi / 2)),
    )
    steps = values["fringe_step"] / SI_FRINGE_STEPS
    density = values["density_variation_at_fringe"]
    rows = {
        "sudden rise of ∫∫N": (values["fringe_rise"], f"≥ {t.sudden_rise:g}× the slow rate",
                               values["fringe_rise"] >= t.sudden_rise),
        "near-uniform density at t_i": (density, f"std/mean ≤ {t.uniform_density:g}",
                                        density <= t.uniform_density),
        "network fraction between early and late": (between, "in (0, 1) of the way",
                                                    0 < between < 1),
        "Θ̄ linear: slope L/π (absolute)": (slope, f"1 ± {t.slope_tolerance:g}",
                                           abs(slope - 1) <= t.slope_tolerance),
        "Θ̄ linear: R²": (values["r_squared"], f"≥ {t.r_squared:g}",
                          values["r_squared"] >= t.r_squared),
        "Θ̄ linear: R² weighted by density": (values["weighted_r_squared"], f"≥ {t.r_squared:g}",
                                             values["weighted_r_squared"] >= t.r_squared),
        "two late bundles: largest ΔΘ (rad)": (bundles, f"≤ {t.bundle_tolerance:g}",
                                               bundles <= t.bundle_tolerance),
        "t_i / 10⁴ Δt": (steps, f"within ×{t.fringe_step_factor:g}",
                          1 / t.fringe_step_factor <= steps <= t.fringe_step_factor),
    }  # fmt: skip
    return {name: Row(float(v), target, bool(holds)) for name, (v, target, holds) in rows.items()}


def fringe_time_scales(values: dict, growth_rate: float, radius: float) -> tuple[dict, dict]:
    """What the SI's reading of time as distance implies for the model's units.

    A filament that is t_i old sits v_g t_i behind the tip. For the fringe to
    sit 1–5 µm behind the tip (:data:`FRINGE_DISTANCE`), one model time unit
    must last d / (v_g t_i), and the SI's Δt = t_i / 10⁴ steps then lasts
    d / (v_g 10⁴). The length unit is a / L (the run's x spans axis to cortex).

    Args:
        values: The run's :func:`~pollenpde.physics.actin.run_summary`.
        growth_rate: v_g in µm/s.
        radius: The tube radius a in µm.

    Returns:
        (values, units)
    """
    values_out, units = {}, {}
    for distance in FRINGE_DISTANCE:
        age = distance / growth_rate  # s
        where = f"at_{distance:g}um"
        values_out[f"fringe_age_{where}"] = age
        values_out[f"time_unit_{where}"] = age / values["fringe_time"]
        values_out[f"si_dt_{where}"] = 1e3 * age / SI_FRINGE_STEPS
        units[f"fringe_age_{where}"] = f"s: a filament {distance:g} µm behind the tip"
        units[f"time_unit_{where}"] = "s per model time unit, if t_i is that age"
        units[f"si_dt_{where}"] = "ms: the SI's Δt, if 10⁴ Δt is that age"
    values_out["length_unit"] = radius / values["length"]
    units["length_unit"] = "µm per model length unit (L = a)"
    return values_out, units


#: How far the orthogonal tip's dome length / a and κ₀a may lie from the SI's dome's
#: and still count as its shape (relative), and the largest distance between the
#: meridians (/ a): our choice, the SI gives no tolerance.
TIP_SHAPE_TOLERANCE = (0.25, 0.1)
#: How far the mechanical tip's κ₀a, L99/a and predicted radius may lie from the
#: reference dome's (relative; issue 29's choice: 10 %).
MECHANICAL_TOLERANCE = 0.1


def tip_scorecard(values: dict | None, error: str | None = None) -> dict[str, Row]:
    """The self-consistent tip (part 5) against its reference dome (the SI's, or a measured one).

    Args:
        values: The tip's summary (:func:`~pollenpde.physics.tip.tip_summary`), or None
            if no tip was found.
        error: Why not (a tip that does not exist, or a solver failure).
    """
    if values is None:
        return {"closure: a self-consistent tip exists": Row(None, error or "", False)}
    rows = {
        "closure: a self-consistent tip exists": Row(
            values["fixed_point_residual"], "a fixed point (change of shape / a)", True
        ),
        "convex apex: κ₀a > 0": Row(
            values["apex_curvature_times_radius"], "> 0", values["apex_curvature_times_radius"] > 0
        ),
    }
    if values.get("shape_builder") == "mechanics":
        return rows | _mechanical_rows(values)
    return rows | _orthogonal_rows(values)


def _near(values: dict, key: str, relative: float, reference: str, reference_key=None) -> Row:
    """The value of `key` within `relative` of its reference's (`reference_key`, default
    ``key_reference``: the reference dome's)."""
    computed, expected = values[key], values[reference_key or f"{key}_reference"]
    return Row(computed, f"{expected:.3g} ± {relative:.0%} ({reference})",
               abs(computed / expected - 1) <= relative)  # fmt: skip


def _orthogonal_rows(values: dict) -> dict[str, Row]:
    relative, distance = TIP_SHAPE_TOLERANCE
    reference = values.get("reference_dome", "the SI's dome")
    return {
        "radius a (held by the shank)": Row(values["radius"], f"the a of {reference}", True),
        "dome length / a": _near(values, "dome_length_over_radius", relative, reference),
        "apex curvature κ₀a": _near(values, "apex_curvature_times_radius", relative, reference),
        "meridian within the reference dome": Row(
            values["distance_from_reference"], f"< {distance} a",
            values["distance_from_reference"] < distance,
        ),
    }  # fmt: skip


def _mechanical_rows(values: dict) -> dict[str, Row]:
    relative, reference = MECHANICAL_TOLERANCE, values["reference_dome"]
    if values["radius_mode"] == "held":
        radius = Row(values["radius"], f"held at the a of {reference} (w_Φ solved)", True)
    else:
        radius = _near(values, "radius", relative, reference)
    return {
        "the wall is physical: ε̇ ≥ 0, τ > 0, ν ∈ [0, ½]": Row(
            values["smallest_strain_rate"], "≥ 0 (and τ > 0, ν ∈ [0, ½])",
            values["wall_physical"],
        ),
        "radius a": radius,
        "apex curvature κ₀a": _near(values, "apex_curvature_times_radius", relative, reference),
        "L99 / a": _near(values, "length_99_over_radius", relative, reference),
        "growth rate v_g (µm/min)": _near(
            values, "growth_rate_per_min", relative, "SI", "growth_rate_si_per_min"
        ),
    }  # fmt: skip
