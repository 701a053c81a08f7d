"""Tests of runs that fail or stop: the health check and resuming a killed run."""

import subprocess
import sys
import time

import numpy as np
import pde
import pytest

from pollenpde import cli
from pollenpde.trackers import HealthTracker, UnstableRunError
from pollenpde.vesicles import build_vesicle_model, simulate_vesicles

SMALL_ACTIN = "[actin]\nnum_x = 16\nnum_theta = 18\ndt = 0.02\nt_end = 3000.0\n"


@pytest.mark.parametrize(
    "value, problem", [(np.nan, "NaN"), (np.inf, "infinite"), (-1.0, "negative density")]
)
def test_health_tracker_names_time_step_and_cause(value, problem):
    grid = pde.UnitGrid([4])
    field = pde.ScalarField(grid, [1.0, 2.0, value, 1.0])
    tracker = HealthTracker(dt=0.01, stable_dt=0.02)
    with pytest.raises(UnstableRunError, match=problem) as error:
        tracker.handle(field, 3.5)
    message = str(error.value)
    assert "t = 3.5" in message and "step 350" in message
    assert "dt = 0.01 is too large (stable limit 0.02)" in message
    tracker.handle(pde.ScalarField(grid, 1.0), 3.6)  # a healthy state passes


def test_unstable_time_step_stops_the_run():
    model = build_vesicle_model(spacing=0.5)
    with pytest.raises(UnstableRunError, match="time step dt = .* is too large"):
        simulate_vesicles(model, 2000.0, dt=3 * model.stable_time_step(), progress=False)


def _frames(path):
    storage = pde.FileStorage(str(path), write_mode="read_only")
    try:
        return len(storage)
    finally:
        storage.close()


@pytest.mark.slow
def test_resume_after_a_killed_run(tmp_path):
    config = tmp_path / "long.toml"
    config.write_text(SMALL_ACTIN.replace("3000.0", "6000.0"))
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    command = [sys.executable, "-m", "pollenpde", "actin", "--config", str(config)]
    process = subprocess.Popen(
        [*command, "--out", str(killed)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    storage, deadline, start_size = killed / "actin.h5", time.monotonic() + 120, None
    # wait until the file has grown by some frames (4.6 kB each before compression);
    # os.stat does not open the file that the run writes
    while time.monotonic() < deadline and process.poll() is None:
        if not storage.is_file():
            start_size = None
        elif start_size is None:
            start_size = storage.stat().st_size
        elif storage.stat().st_size > start_size + 20_000:
            break
        time.sleep(0.02)
    process.kill()
    process.wait()
    before = _frames(storage)
    assert 1 <= before < 3001, "the run must be killed part-way"

    assert cli.main([*command[3:], "--out", str(killed), "--resume"]) == 0
    assert cli.main([*command[3:], "--out", str(whole)]) == 0
    resumed = pde.FileStorage(str(storage), write_mode="read_only")
    reference = pde.FileStorage(str(whole / "actin.h5"), write_mode="read_only")
    assert len(resumed) == len(reference) == 3001  # t = 0, 2, ..., 6000 once each
    np.testing.assert_allclose(resumed.times, reference.times, atol=1e-9)
    np.testing.assert_allclose(resumed[-1].data, reference[-1].data, rtol=1e-12)
    np.testing.assert_allclose(resumed[before - 1].data, reference[before - 1].data, rtol=1e-12)


def test_resume_refuses_other_parameters(tmp_path):
    config = tmp_path / "small.toml"
    config.write_text(SMALL_ACTIN.replace("3000.0", "20.0"))
    out = tmp_path / "run"
    assert cli.main(["actin", "--config", str(config), "--out", str(out)]) == 0
    config.write_text(SMALL_ACTIN.replace("3000.0", "20.0") + "seed = 5\n")
    assert cli.main(["actin", "--config", str(config), "--out", str(out), "--resume"]) == 1
