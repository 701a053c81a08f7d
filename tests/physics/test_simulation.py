"""Tests of time runs: the health check, Ctrl-C and resuming (the parts' simulation modules)."""

import math
import os
import shlex
import signal
import subprocess
import sys

import numpy as np
import pde
import pytest
from pde.trackers.interrupts import ConstantInterrupts

from pollenpde import (
    ActinParameters,
    UnstableRunError,
    VesicleParameters,
    build_vesicle_model,
    load_config,
    read_run,
    simulate_actin,
    simulate_vesicles,
)
from pollenpde.app import cli
from pollenpde.numerics import time_run
from pollenpde.numerics.time_run import InterruptTracker
from pollenpde.runs.definitions import DEFINITIONS

SMALL_ACTIN = "[actin]\nnum_x = 16\nnum_theta = 18\ndt = 0.02\nt_end = {t_end}\n"
SMALL_VESICLES = "[vesicles]\nspacing = 0.5\ninterval = 100.0\n"
SMALL_GROW = "[vesicles]\nspacing = 0.4\n[dynamics]\nnodes = 40\nt_end = 600.0\n"


def test_unstable_time_step_stops_the_run():
    """Explicit Euler above its stability limit is stopped; backward Euler started with
    the same step is stable (its steps adapt) and reaches the steady state."""
    explicit = build_vesicle_model(VesicleParameters(spacing=0.5, time_stepping="explicit"))
    with pytest.raises(UnstableRunError, match="above the stability limit"):
        simulate_vesicles(explicit, dt=3 * explicit.stable_time_step(), progress=False)
    implicit = build_vesicle_model(VesicleParameters(spacing=0.5))
    final, _ = simulate_vesicles(implicit, dt=3 * implicit.stable_time_step(), progress=False)
    direct = implicit.steady_state()
    assert np.abs(final.data - direct.data).max() < 1e-4 * direct.data.max()


def test_stiff_reactions_are_named():
    """dt within the diffusion limit, but γ dt = 4: the reaction term overshoots."""
    params = ActinParameters(num_x=16, num_theta=18, gamma=200.0, dt=0.02, t_end=2.0,
                             interval=0.1)  # fmt: skip
    assert params.dt < params.stable_time_step()
    with pytest.raises(UnstableRunError, match="stiff reaction terms"):
        simulate_actin(params, progress=False)


def test_no_diffusion_has_no_stability_limit():
    assert ActinParameters(mu1=0.0, mu2=0.0).stable_time_step() == math.inf


class SignalAt(InterruptTracker):
    """Sends SIGINT to this process at a given time, as Ctrl-C would."""

    at = 0.0

    def handle(self, field, t):
        if t >= self.at and not self.requested:
            os.kill(os.getpid(), signal.SIGINT)
        super().handle(field, t)


def _frames(path):
    storage = pde.FileStorage(str(path), write_mode="readonly")
    try:
        return np.array(storage.times), np.array(storage.data)
    finally:
        storage.close()


@pytest.mark.slow
@pytest.mark.parametrize(
    "job, text, other, at, interval, name, agreement",
    [("actin", SMALL_ACTIN.format(t_end=40.0), SMALL_ACTIN.format(t_end=10.0), 21.0, 2.0,
      "actin.h5", 1e-12),
     ("vesicles", SMALL_VESICLES, SMALL_VESICLES + "diffusivity = 0.3\n", 700.0, 100.0,
      "vesicles.h5", 1e-12),
     ("grow", SMALL_GROW, SMALL_GROW + "perturbation_size = 0.2\n", 300.0, 50.0, "grow.h5",
      1e-7)],
)  # fmt: skip
def test_sigint_stops_at_a_frame_and_the_printed_command_resumes(
    tmp_path, monkeypatch, capsys, job, text, other, at, interval, name, agreement
):
    """Ctrl-C in a folder that held another run, then the command the message prints. The
    resumed frames are the unbroken run's to round-off (`agreement`), the tip in time's to
    ten times its tolerance: its BDF keeps its history between records, and starts anew
    where a run resumes."""
    config, earlier = tmp_path / "run.toml", tmp_path / "other.toml"
    config.write_text(text)
    earlier.write_text(other)
    cut, whole = tmp_path / "cut", tmp_path / "whole"
    command = [job, "--config", str(config)]
    assert cli.main([job, "--config", str(earlier), "--out", str(cut)]) == 0
    monkeypatch.setattr(time_run, "InterruptTracker", type("At", (SignalAt,), {"at": at}))
    assert cli.main([*command, "--out", str(cut)]) == 130
    err = capsys.readouterr().err
    assert "interrupted at t = " in err and f"--out {cut}" in err and "--resume" in err
    assert not (cut / "summary.json").exists()  # no result is reported
    times, _ = _frames(cut / name)
    assert at <= times[-1] <= at + interval  # stopped at the next frame, which is stored
    interrupted = DEFINITIONS[job].from_config(load_config(config))
    assert read_run(cut / name)[0] == interrupted  # the file names the run it holds
    monkeypatch.undo()
    printed = shlex.split(err.split("continue with: ", 1)[1].strip())
    assert printed[0] == "pollenpde" and "--resume" in printed
    assert cli.main(printed[1:]) == 0
    assert cli.main([*command, "--out", str(whole)]) == 0
    resumed, reference = _frames(cut / name), _frames(whole / name)
    np.testing.assert_allclose(resumed[0], reference[0], atol=1e-9)  # the same frames ...
    scale = agreement * np.abs(reference[1]).max()  # (... and the same states)
    np.testing.assert_allclose(resumed[1], reference[1], rtol=agreement, atol=scale)


LONG_ACTIN = SMALL_ACTIN.format(t_end=15000.0) + "interval = 10.0\n"


@pytest.fixture(scope="module")
def long_run_frames(tmp_path_factory):
    """(times, data) of the frames of an unbroken LONG_ACTIN run."""
    folder = tmp_path_factory.mktemp("long")
    (folder / "long.toml").write_text(LONG_ACTIN)
    command = ["actin", "--config", str(folder / "long.toml"), "--out", str(folder / "whole")]
    assert cli.main(command) == 0
    return _frames(folder / "whole" / "actin.h5")


@pytest.mark.slow
@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGKILL], ids=["sigint", "kill"])
def test_a_stopped_run_resumes_to_the_same_frames(tmp_path, start_and_wait, stop, long_run_frames):
    """A real Ctrl-C (exit 130, with the resume command) or kill -9, then --resume. The
    run steps for about 3 s, so that it is stopped after its first chunk of frames is
    written (RunStorage writes them at most WRITE_SECONDS apart)."""
    config = tmp_path / "long.toml"
    config.write_text(LONG_ACTIN)
    out = tmp_path / "cut"
    command = ["actin", "--config", str(config)]
    storage = out / "actin.h5"
    process = start_and_wait(
        [sys.executable, "-m", "pollenpde", *command, "--out", str(out)], storage, subprocess.PIPE,
        grow=200_000, settle=0.2,  # a whole chunk of frames (4.6 kB each) is written
    )  # fmt: skip
    process.send_signal(stop)
    _, err = process.communicate(timeout=60)
    if stop == signal.SIGINT:
        assert process.returncode == 130, err
        assert "continue with: pollenpde actin" in err and "--resume" in err
    stopped, _ = _frames(storage)
    assert 1 <= len(stopped) < 1501, "the run must stop part-way"
    if stop == signal.SIGINT:
        assert len(stopped) > 1  # the frame at the stop is stored too
    assert cli.main([*command, "--out", str(out), "--resume"]) == 0
    resumed, reference = _frames(storage), long_run_frames
    assert len(resumed[0]) == len(reference[0]) == 1501  # t = 0, 10, ..., 15000 once each
    np.testing.assert_allclose(resumed[0], reference[0], atol=1e-9)
    np.testing.assert_allclose(resumed[1], reference[1], rtol=1e-12, atol=1e-300)


def test_implicit_frames_keep_their_times_whatever_else_interrupts_the_run():
    """A tracker that fires just before every frame (as a progress bar may, on wall-clock
    time) leaves the frames at the multiples of the interval (it moved them by up to half
    an explicit step before)."""
    model = build_vesicle_model(VesicleParameters(spacing=0.5, interval=100.0, t_end=400.0))
    storage = pde.MemoryStorage()
    early = pde.trackers.CallbackTracker(
        lambda state, t: None, interrupts=ConstantInterrupts(100.0, t_start=99.99)
    )
    assert model.time_step() / 2 > 0.01  # (within py-pde's tolerance of the old runs)
    simulate_vesicles(model, [storage.tracker(100.0), early], progress=False)
    np.testing.assert_allclose(storage.times, [0.0, 100.0, 200.0, 300.0, 400.0], atol=1e-9)


def test_implicit_and_explicit_time_runs_agree():
    """Backward Euler and explicit Euler give the same frames to the implicit run's 1 %
    step tolerance and the same steady state as the direct solve to 1e-4; the implicit
    frames do not depend on how py-pde's trackers cut the run (a progress bar fires on
    wall-clock time)."""
    frames = {}
    for stepping in ("implicit", "explicit"):
        model = build_vesicle_model(
            VesicleParameters(spacing=0.5, interval=100.0, t_end=1500.0, time_stepping=stepping)
        )
        storage = pde.MemoryStorage()
        simulate_vesicles(model, [storage.tracker(100.0)], progress=False)
        frames[stepping] = np.array(storage.data)
    implicit, explicit = frames["implicit"], frames["explicit"]
    assert implicit.shape == explicit.shape
    assert np.abs(implicit - explicit).max() < 0.01 * explicit.max()
    model = build_vesicle_model(VesicleParameters(spacing=0.5, interval=100.0, t_end=1500.0))
    cut = pde.MemoryStorage()
    every_second = pde.trackers.CallbackTracker(lambda state, t: None, interrupts=1.0)
    simulate_vesicles(model, [cut.tracker(100.0), every_second], progress=False)
    np.testing.assert_array_equal(np.array(cut.data), implicit)
    model = build_vesicle_model(VesicleParameters(spacing=0.5))
    final, _ = simulate_vesicles(model, progress=False)
    direct = model.steady_state()
    assert np.abs(final.data - direct.data).max() < 1e-4 * direct.data.max()
