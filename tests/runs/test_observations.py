"""Tests of the calibration and the observations scorecard (pollenpde.runs.observations)."""

import dataclasses
import math

import pytest

from pollenpde import ActinRun, VesicleParameters, VesicleRun, balance
from pollenpde.physics.vesicles import CALIBRATIONS
from pollenpde.physics.vesicles.analysis import region_density
from pollenpde.runs import observations
from pollenpde.runs.observations import (
    calibrate_vesicles,
    calibrated_supply,
    scorecard,
    tip_scorecard,
)

COARSE = VesicleRun(vesicles=VesicleParameters(spacing=0.4))


@pytest.mark.slow
def test_calibration_meets_its_target_and_is_reproducible():
    start = dataclasses.replace(
        COARSE, vesicles=dataclasses.replace(COARSE.vesicles, inflow_density=40.0)
    )
    first = calibrate_vesicles(start, {"delivered_over_secretion": 6.0})
    assert first.achieved["delivered_over_secretion"] == pytest.approx(6.0, rel=1e-3)
    model = first.run.make_model()
    budget = balance(model, model.steady_state())
    assert budget["delivered"] / budget["secretion"] == pytest.approx(6.0, rel=1e-3)
    again = calibrate_vesicles(start, {"delivered_over_secretion": 6.0})
    assert again.parameters == first.parameters and again.evaluations == first.evaluations
    with pytest.raises(ValueError, match="unknown targets"):
        calibrate_vesicles(start, {"happiness": 1.0})


@pytest.mark.slow
@pytest.mark.parametrize("geometry", list(CALIBRATIONS))
def test_documented_calibrations_are_reproduced(geometry):
    """Each geometry's calibrated ρ_s is what calibrate_vesicles gives on its grid (4 digits)."""
    recorded = CALIBRATIONS[geometry]
    params = VesicleParameters(geometry=geometry, spacing=recorded.spacing)
    assert params.calibrated().inflow_density == recorded.inflow_density
    assert params.calibrated().backward_speed == recorded.backward_speed
    assert params.calibrated().diffusivity == recorded.diffusivity
    calibration = calibrate_vesicles(VesicleRun(vesicles=params))
    assert calibration.parameters["inflow_density"] == pytest.approx(
        recorded.inflow_density, rel=1e-3
    )
    assert calibration.achieved["delivered_over_secretion"] == pytest.approx(10, rel=1e-3)


def test_each_geometry_runs_at_its_calibrated_values_unless_set():
    tube = VesicleParameters(geometry="axisymmetric")
    assert tube.inflow_density is None  # the definition records "calibrated"
    model = VesicleRun(vesicles=dataclasses.replace(tube, spacing=0.5)).make_model()
    assert model.params.inflow_density == CALIBRATIONS["axisymmetric"].inflow_density == 27.59
    assert model.params.backward_speed == CALIBRATIONS["axisymmetric"].backward_speed == 3.0
    assert model.params.diffusivity == CALIBRATIONS["axisymmetric"].diffusivity == 0.5
    section = VesicleParameters(spacing=0.5).calibrated()
    assert (section.inflow_density, section.backward_speed, section.diffusivity) == (
        59.50, 0.8, 0.25,
    )  # fmt: skip
    chosen = VesicleParameters(
        geometry="axisymmetric", inflow_density=20.0, diffusivity=0.25
    ).calibrated()
    assert (chosen.inflow_density, chosen.backward_speed, chosen.diffusivity) == (20.0, 3.0, 0.25)


def test_scorecard_rows_are_computed():
    """The rows are the calibrated run's numbers: delivered = 10 × secretion to 1e-3."""
    card = scorecard(COARSE)
    calibration = calibrated_supply(COARSE)
    assert calibration.how == "run" and calibration.ratio == pytest.approx(10, rel=1e-3)
    model = calibration.run.make_model()
    steady = model.steady_state()
    budget = balance(model, steady)
    row = card["delivered / secretion"]
    assert row.value == pytest.approx(budget["delivered"] / budget["secretion"], rel=1e-9)
    cone = region_density(model, steady, "clear_zone") / region_density(model, steady, "shank")
    assert card["V-shaped accumulation: clear zone / shank density"].value == pytest.approx(cone)
    assert card["largest volume fraction"].value <= 0.64
    for claim, entry in card.items():
        assert isinstance(entry.holds, bool) and entry.target, claim

    # the same claims respond to the model: a given supply is kept, and a larger one
    # delivers more (on either side of the calibrated one)
    def delivered(supply):
        given = dataclasses.replace(COARSE.vesicles, inflow_density=supply)
        return scorecard(dataclasses.replace(COARSE, vesicles=given))["delivered / secretion"]

    supply = calibration.run.vesicles.inflow_density
    assert delivered(0.8 * supply).value < row.value < delivered(1.25 * supply).value
    slow_core = dataclasses.replace(COARSE.vesicles, geometry="axisymmetric")
    tube = scorecard(dataclasses.replace(COARSE, vesicles=slow_core))
    assert tube["backward corridor faster: backward / forward speed"].value > 2
    assert tube["motor speeds (µm/s)"].value == 3.0


def si_like_values(**changes):
    """Run-summary numbers of an actin run that shows everything the SI describes."""
    values = dict(
        network_fraction_initial=0.76, network_fraction_at_fringe=0.9,
        network_fraction_final=0.98, slope_over_pi_per_length=-1.05, r_squared=0.97,
        weighted_r_squared=0.95, late_orientation_axis=-math.pi / 2 + 0.1,
        late_orientation_cortex=math.pi / 2 - 0.1, fringe_step=12_000, fringe_rise=6.0,
        density_variation_at_fringe=0.1,
    )  # fmt: skip
    return {**values, **changes}


def test_actin_claims_hold_for_the_si_picture_and_each_fails_alone():
    rows = observations.actin_claims(si_like_values())
    assert len(rows) == 8 and all(row.holds for row in rows.values())
    broken = {
        "sudden rise of ∫∫N": dict(fringe_rise=1.5),
        "near-uniform density at t_i": dict(density_variation_at_fringe=1.3),
        "network fraction between early and late": dict(network_fraction_at_fringe=0.99),
        "Θ̄ linear: slope L/π (absolute)": dict(slope_over_pi_per_length=1.5),
        "Θ̄ linear: R²": dict(r_squared=0.5),
        "Θ̄ linear: R² weighted by density": dict(weighted_r_squared=0.5),
        "two late bundles: largest ΔΘ (rad)": dict(late_orientation_axis=math.pi / 2),
        "t_i / 10⁴ Δt": dict(fringe_step=30_200),
    }
    for name, change in broken.items():
        rows = observations.actin_claims(si_like_values(**change))
        assert [claim for claim, row in rows.items() if not row.holds] == [name]
    # angles wrap: −π/2 + 2π is the same bundle
    wrapped = si_like_values(late_orientation_axis=3 * math.pi / 2)
    assert observations.actin_claims(wrapped)["two late bundles: largest ΔΘ (rad)"].holds


def test_fringe_time_scales():
    scales, units = observations.fringe_time_scales(
        {"fringe_time": 100.0, "length": 40.0}, growth_rate=7 / 60, radius=5.65
    )
    assert scales["fringe_age_at_1um"] == pytest.approx(60 / 7)
    assert scales["time_unit_at_5um"] == pytest.approx(5 * 60 / 7 / 100)
    assert scales["si_dt_at_5um"] == pytest.approx(1e3 * 5 * 60 / 7 / 1e4)
    assert set(units) == set(scales)


def test_claim_targets_belong_to_the_run_definition():
    strict = observations.ActinClaimTargets(r_squared=0.99)
    rows = observations.actin_claims(si_like_values(), strict)
    assert not rows["Θ̄ linear: R²"].holds and rows["Θ̄ linear: R²"].target == "≥ 0.99"
    assert ActinRun(actin_claims=strict).fingerprint() != ActinRun().fingerprint()
    with pytest.raises(ValueError, match="r_squared"):
        observations.ActinClaimTargets(r_squared=1.5)


def test_tip_scorecard_sets_the_tip_beside_the_si_dome():
    values = {
        "fixed_point_residual": 5e-7, "radius": 5.65, "distance_from_reference": 0.18,
        "apex_curvature_times_radius": 0.73, "apex_curvature_times_radius_reference": 1.27,
        "dome_length_over_radius": 2.0, "dome_length_over_radius_reference": 2.2,
    }  # fmt: skip
    rows = tip_scorecard(values)
    assert rows["closure: a self-consistent tip exists"].holds
    assert rows["convex apex: κ₀a > 0"].holds
    assert rows["dome length / a"].holds  # 9 % from the SI's
    assert not rows["apex curvature κ₀a"].holds  # 43 % from it
    assert not rows["meridian within the reference dome"].holds
    missing = tip_scorecard(None, "NoTipError: no convex apex")
    assert list(missing) == ["closure: a self-consistent tip exists"]
    row = missing["closure: a self-consistent tip exists"]
    assert not row.holds and row.value is None and "no convex apex" in row.target


def test_the_mechanical_tip_s_scorecard_holds_its_wall_shape_radius_and_growth():
    """Under the mechanics: the wall is physical; κ₀a, L99/a and a predicted radius within
    10 % of the reference dome's; the growth rate beside the SI's 7 µm/min."""
    values = {
        "shape_builder": "mechanics", "fixed_point_residual": 4e-7, "radius_mode": "predicted",
        "radius": 5.63, "radius_reference": 5.65, "reference_dome": "the SI's dome",
        "apex_curvature_times_radius": 1.229, "apex_curvature_times_radius_reference": 1.271,
        "length_99_over_radius": 1.60, "length_99_over_radius_reference": 1.421,
        "growth_rate_per_min": 1.29, "growth_rate_si_per_min": 7.0,
        "smallest_strain_rate": -3e-19, "wall_physical": True,
    }  # fmt: skip
    rows = tip_scorecard(values)
    assert rows["the wall is physical: ε̇ ≥ 0, τ > 0, ν ∈ [0, ½]"].holds
    assert rows["radius a"].holds and rows["apex curvature κ₀a"].holds
    assert not rows["L99 / a"].holds  # 12.6 % from the SI's
    assert not rows["growth rate v_g (µm/min)"].holds
    assert "dome length / a" not in rows  # the orthogonal step's rows
    held = tip_scorecard(values | {"radius_mode": "held", "radius": 5.65, "wall_physical": False})
    assert held["radius a"].holds and "held" in held["radius a"].target
    assert not held["the wall is physical: ε̇ ≥ 0, τ > 0, ν ∈ [0, ½]"].holds
