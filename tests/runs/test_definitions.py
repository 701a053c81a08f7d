"""Tests of run definitions: complete, canonical, fingerprinted (pollenpde.runs.definitions)."""

import dataclasses
import json
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from pollenpde import (
    MeasuredOrientation,
    ReproduceRun,
    TipRun,
    VesicleParameters,
    VesicleRun,
    WallParameters,
)
from pollenpde.app.jobs import RUNNERS, chain_parts
from pollenpde.app.registry import JOBS
from pollenpde.physics.actin import fit_orientation_line
from pollenpde.physics.fringe import cone_branch
from pollenpde.physics.tip import tip_transport
from pollenpde.physics.vesicles import parameters as vesicle_parameters
from pollenpde.runs.config import ReproduceParameters, config_from_tables, dump_config
from pollenpde.runs.definitions import DEFINITIONS, definition_from_dict
from pollenpde.runs.records import MeasuredGrowth

MEASURED = MeasuredOrientation((0.0, 2.0, 5.65), (-1.6, -2.9, -4.6), source="actin run")


def test_every_job_has_a_definition_and_a_runner():
    assert set(JOBS) == set(DEFINITIONS) == set(RUNNERS)
    for name, definition in DEFINITIONS.items():
        assert definition.job == name


@pytest.mark.parametrize("job", sorted(DEFINITIONS))
def test_to_dict_round_trips_through_json_and_toml(job):
    definition = DEFINITIONS[job]()
    data = definition.to_dict()
    assert definition_from_dict(json.loads(json.dumps(data))) == definition
    tables = tomllib.loads(dump_config())  # the configuration file of the defaults
    rebuilt = DEFINITIONS[job].from_config(config_from_tables(tables))
    assert rebuilt == definition and rebuilt.fingerprint() == definition.fingerprint()


def test_measured_orientation_is_part_of_the_definition():
    run = VesicleRun(orientation=MEASURED)
    again = definition_from_dict(json.loads(json.dumps(run.to_dict())))
    assert again == run and again.orientation(1.0) == pytest.approx(MEASURED(1.0))
    assert run.fingerprint() != VesicleRun().fingerprint()
    shifted = dataclasses.replace(MEASURED, angle=(-1.6, -2.9, -4.5))
    assert VesicleRun(orientation=shifted).fingerprint() != run.fingerprint()
    with pytest.raises(ValueError, match="must increase"):
        MeasuredOrientation((0.0, 0.0), (1.0, 2.0))


def test_fingerprint_changes_with_every_key_and_only_then():
    base = VesicleRun()
    assert VesicleRun().fingerprint() == base.fingerprint()
    for field in dataclasses.fields(VesicleParameters):
        value = getattr(base.vesicles, field.name)
        if isinstance(value, bool):
            changed = not value
        elif isinstance(value, (int, float)):
            changed = value * 0.9 if field.name != "time_step_fraction" else 0.5
        else:
            continue
        params = dataclasses.replace(base.vesicles, **{field.name: changed})
        variant = dataclasses.replace(base, vesicles=params)
        assert variant.fingerprint() != base.fingerprint(), field.name
        assert variant.differences(base) == [f"vesicles.{field.name}: {json.dumps(changed)} → "
                                              f"{json.dumps(value)}"]  # fmt: skip
    quadratic = VesicleRun(wall=WallParameters(nu="quadratic"))
    assert quadratic.differences(base) == ['wall.nu: "quadratic" → "sine"']


def test_fingerprint_is_stable_across_processes():
    code = "from pollenpde import ReproduceRun; print(ReproduceRun().fingerprint())"
    printed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout.strip()  # fmt: skip
    assert printed == ReproduceRun().fingerprint()


def test_fingerprint_follows_the_calibration_table(monkeypatch):
    """A value left "none" resolves to CALIBRATIONS: a changed table is another run."""
    before = VesicleRun().fingerprint()
    table = vesicle_parameters.CALIBRATIONS
    changed = dataclasses.replace(table["cartesian"], inflow_density=50.0)
    monkeypatch.setitem(table, "cartesian", changed)
    assert VesicleRun().fingerprint() != before


def test_definitions_refuse_bad_grids_before_computing():
    with pytest.raises(ValueError, match=r"\[vesicles\] spacing = 3.0 µm is too coarse"):
        VesicleRun(vesicles=VesicleParameters(spacing=3.0))
    with pytest.raises(ValueError, match="needs about"):
        ReproduceRun(vesicles=VesicleParameters(spacing=1e-5))


def _actin_profile(theta, length=40.0, cells=40):
    """(x, L, Θ̄(x), its fitted line), as the actin job hands it to reproduce."""
    x = (np.arange(cells) + 0.5) * length / cells
    values = theta(x)
    return x, length, values, fit_orientation_line(x, values)


def _eq22_like(x):
    """Eq. 22, kept below −π/2 at the axis, with a bump that crosses −π/2 mid-band (beyond
    the capillary length, where the tail cannot cover it)."""
    return -np.pi * x / 40 - np.pi / 2 - 0.4 + 2.2 * np.exp(-(((x - 20) / 2) ** 2))


@pytest.mark.parametrize("mirror", [False, True])
def test_the_fitted_source_feeds_the_fitted_line_to_the_fringe(mirror):
    """Parts 3 and 4 get the line fitted to Θ̄(x): its slope and intercept to 1e-12."""

    def smooth(x):  # eq. 22 below −π/2 at the axis, with a ripple: a steady front either way
        return -np.pi * x / 40 - np.pi / 2 - 0.4 + 0.05 * np.sin(x)

    x, length, theta, line = _actin_profile((lambda x: np.pi - smooth(x)) if mirror else smooth)
    run = ReproduceRun(reproduce=ReproduceParameters(actin_orientation="fitted"))
    parts = run.parts((x, length, theta, line))
    half_widths = {"fringe": run.fringe.length, "vesicles": None}
    for name, half_width in half_widths.items():
        orientation = parts[name].orientation
        assert orientation.source == "actin run (fitted)"
        distance, angle = np.array(orientation.distance), np.array(orientation.angle)
        scale = (half_width or distance[-1] / x[-1] * length) / length
        slope, intercept = np.polyfit(distance, angle, 1)
        expected_slope, expected_intercept = line.slope / scale, line.intercept
        if mirror:  # put on the cone's branch: Θ → π − Θ, then shifted by 2π
            expected_slope, expected_intercept = -expected_slope, np.pi - expected_intercept
            expected_intercept -= (
                2 * np.pi * np.round((expected_intercept + np.pi / 2) / (2 * np.pi))
            )
        np.testing.assert_allclose([slope, intercept], [expected_slope, expected_intercept],
                                   rtol=1e-12)  # fmt: skip
    measured = run.parts((x, length, theta, line), "measured")["fringe"].orientation
    assert measured.angle == pytest.approx(tuple(cone_branch(theta)), abs=1e-15)
    assert run.parts((x, length, theta, line), "eq. 22")["fringe"].orientation is None


def test_an_orientation_without_a_steady_front_names_one_that_has_it():
    profile = _actin_profile(_eq22_like)
    measured = ReproduceRun(reproduce=ReproduceParameters(actin_orientation="measured"))
    with pytest.raises(ValueError, match="no steady front") as error:
        chain_parts(measured, profile)
    assert "with 'fitted' there is" in str(error.value)
    fitted = dataclasses.replace(
        measured, reproduce=ReproduceParameters(actin_orientation="fitted")
    )
    parts = chain_parts(fitted, profile)
    assert parts["fringe"].make_front().depth > 0


def test_the_fusion_law_belongs_to_the_tip():
    """[vesicles] secretion = 'fusion' is refused by the vesicle job (its zone is [tip]'s),
    and the tip runs the transport in the 3-D tube with it whatever [vesicles] says."""
    with pytest.raises(ValueError, match="pollenpde tip"):
        VesicleRun(vesicles=VesicleParameters(secretion="fusion"))
    transport = tip_transport(VesicleParameters(geometry="cartesian", scenario="arrest"))
    assert (transport.geometry, transport.secretion, transport.scenario) == (
        "axisymmetric", "fusion", "normal",
    )  # fmt: skip
    run = TipRun()
    assert TipRun.from_dict(run.to_dict()) == run
    assert ReproduceRun().tip_run() == run


def test_a_measured_growth_rate_scales_the_given_deposition_and_rewrites_nothing():
    """reproduce --growth runs its parts at the record's rate v with the [vesicles] R̄
    scaled by v / the [wall] rate (a user's R̄ is kept, not replaced by the SI's), and
    the definition keeps the sections it was given."""
    wall = WallParameters(growth_rate_per_min=10.0)
    vesicles = VesicleParameters(spacing=0.4, mean_fusion_rate_per_min=0.05)
    run = ReproduceRun(wall=wall, vesicles=vesicles, measured_growth=MeasuredGrowth(2.5))
    assert run.wall == wall and run.vesicles == vesicles
    parts = run.parts()
    assert parts["wall"].wall.growth_rate_per_min == 2.5
    assert parts["vesicles"].vesicles.mean_fusion_rate_per_min == pytest.approx(0.05 * 2.5 / 10)
    assert run.tip_run().wall.growth_rate_per_min == 2.5
