"""Tests of run definitions: complete, canonical, fingerprinted (pollenpde.runs.definitions)."""

import dataclasses
import json
import subprocess
import sys
import tomllib

import pytest

from pollenpde import (
    MeasuredOrientation,
    ReproduceRun,
    VesicleParameters,
    VesicleRun,
    WallParameters,
)
from pollenpde.app.jobs import JOBS
from pollenpde.runs.config import config_from_tables, dump_config
from pollenpde.runs.definitions import DEFINITIONS, definition_from_dict

MEASURED = MeasuredOrientation((0.0, 2.0, 5.65), (-1.6, -2.9, -4.6), source="actin run")


def test_every_job_has_a_definition():
    assert set(JOBS) == set(DEFINITIONS)
    for name, job in JOBS.items():
        assert job.definition.job == name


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


def test_definitions_refuse_bad_grids_before_computing():
    with pytest.raises(ValueError, match=r"\[vesicles\] spacing = 3.0 µm is too coarse"):
        VesicleRun(vesicles=VesicleParameters(spacing=3.0))
    with pytest.raises(ValueError, match="needs about"):
        ReproduceRun(vesicles=VesicleParameters(spacing=1e-5))
