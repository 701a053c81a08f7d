"""Tests of the run-time calibration of the supply ρ_s (pollenpde.runs.observations.
calibrated_supply): delivered = 10 × secretion on whichever flow, binding and geometry a
run has, the table's ρ_s where it holds, a given ρ_s kept, and an honest nearest where no
supply meets it."""

import dataclasses

import pytest

from pollenpde import VesicleParameters, VesicleRun
from pollenpde.physics.vesicles import CALIBRATIONS, balance
from pollenpde.runs.observations import SupplyWarning, calibrated_supply, scorecard


def _ratio(run) -> float:
    model = run.make_model()
    budget = balance(model, model.steady_state())
    return budget["delivered"] / budget["secretion"]


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_the_defaults_keep_the_table(geometry):
    """The motors' field at the defaults: the geometry's tabled ρ_s meets the target,
    in one steady state."""
    calibration = calibrated_supply(VesicleRun(vesicles=VesicleParameters(geometry=geometry)))
    assert calibration.how == "table" and calibration.evaluations == 1
    assert calibration.run.vesicles.inflow_density == CALIBRATIONS[geometry].inflow_density
    assert calibration.ratio == pytest.approx(10, rel=1e-3)


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_bound_and_free_cargo_on_the_computed_flow_is_calibrated(geometry):
    """Bound and free cargo on the computed flow at the defaults: ρ_s calibrated for it
    (the table's misses by 54 % in 2-D), every scorecard row reported, delivered /
    secretion 10 ± 5 % (to 1e-3), and the ratio recomputed from the run agrees."""
    params = VesicleParameters(geometry=geometry, flow="computed", binding="actin")
    calibration = calibrated_supply(VesicleRun(vesicles=params))
    assert calibration.how == "run" and calibration.ratio == pytest.approx(10, rel=1e-3)
    assert _ratio(calibration.run) == pytest.approx(calibration.ratio, rel=1e-12)
    rows = scorecard(calibration.run)  # (its ρ_s given: not calibrated again)
    assert len(rows) == 12 and all(row.value is not None for row in rows.values())
    assert rows["delivered / secretion"].value == pytest.approx(10, rel=0.05)


def test_a_given_supply_is_kept():
    run = VesicleRun(vesicles=VesicleParameters(spacing=0.4, inflow_density=30.0))
    calibration = calibrated_supply(run)
    assert calibration.run is run and calibration.how == "given"


@pytest.mark.slow
def test_a_target_no_supply_meets_takes_the_nearest_and_says_so():
    """On the computed 2-D flow the least supply that still feeds the prescribed secretion
    delivers more than 10 × it: the nearest supply tried is taken, with a warning naming
    its ratio, which is above the target and the nearest of those tried."""
    params = VesicleParameters(spacing=0.4, flow="computed", mesh_size=0.8)
    with pytest.warns(SupplyWarning, match="no supply below packing meets") as caught:
        calibration = calibrated_supply(VesicleRun(vesicles=params))
    assert calibration.how == "nearest" and 10 < calibration.ratio < 11
    assert f"{calibration.ratio:.3g} ×" in str(caught[0].message)
    below = dataclasses.replace(
        params, inflow_density=0.99 * calibration.run.vesicles.inflow_density
    )
    try:  # 1 % less supply: still above the target, or it cannot feed the secretion
        assert _ratio(VesicleRun(vesicles=below)) > 10
    except ValueError as err:
        assert "more vesicles than the supply brings" in str(err)
