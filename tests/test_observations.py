"""Tests of the calibration and the observations scorecard (pollenpde.observations)."""

import dataclasses

import pytest

from pollenpde.observations import calibrate_vesicles, scorecard
from pollenpde.runs import TUBE_BACKWARD_SPEED, TUBE_SUPPLY, VesicleRun
from pollenpde.vesicles import CALIBRATED_SUPPLY, VesicleParameters, balance, region_density

COARSE = VesicleRun(vesicles=VesicleParameters(spacing=0.4))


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
@pytest.mark.parametrize(
    "geometry, supply, backward",
    [("cartesian", CALIBRATED_SUPPLY, 0.8), ("axisymmetric", TUBE_SUPPLY, TUBE_BACKWARD_SPEED)],
)
def test_documented_calibrations_are_reproduced(geometry, supply, backward):
    """The defaults are what calibrate_vesicles gives at the default grid (to the 4 digits kept)."""
    params = VesicleParameters(geometry=geometry, inflow_density=supply, backward_speed=backward)
    calibration = calibrate_vesicles(VesicleRun(vesicles=params))
    assert calibration.parameters["inflow_density"] == pytest.approx(supply, rel=1e-3)
    assert calibration.achieved["delivered_over_secretion"] == pytest.approx(10, rel=1e-3)


def test_scorecard_rows_are_computed():
    card = scorecard(COARSE)
    model = COARSE.make_model()
    steady = model.steady_state()
    budget = balance(model, steady)
    row = card["delivered / secretion"]
    assert row.value == pytest.approx(budget["delivered"] / budget["secretion"], rel=1e-9)
    cone = region_density(model, steady, "clear_zone") / region_density(model, steady, "shank")
    assert card["V-shaped accumulation: clear zone / shank density"].value == pytest.approx(cone)
    assert card["largest volume fraction"].value <= 0.64
    for claim, entry in card.items():
        assert isinstance(entry.holds, bool) and entry.target, claim
    # the same claims respond to the model: a larger supply delivers more
    richer = dataclasses.replace(
        COARSE, vesicles=dataclasses.replace(COARSE.vesicles, inflow_density=90.0)
    )
    assert scorecard(richer)["delivered / secretion"].value > 1.2 * row.value
    slow_core = dataclasses.replace(COARSE.vesicles, geometry="axisymmetric", backward_speed=3.0,
                                    inflow_density=TUBE_SUPPLY)  # fmt: skip
    tube = scorecard(dataclasses.replace(COARSE, vesicles=slow_core))
    assert tube["backward corridor faster: backward / forward speed"].value > 2
    assert tube["motor speeds (µm/s)"].value == 3.0
