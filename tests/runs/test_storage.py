"""Tests of runs on disk: complete definitions, replay, resume, one writer per folder."""

import json
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pde
import pytest

from pollenpde import VesicleParameters, VesicleRun, WallParameters, balance, read_run
from pollenpde.app import cli

QUADRATIC = "[wall]\nnu = 'quadratic'\n[vesicles]\nspacing = 0.8\n"


@pytest.fixture(scope="module")
def quadratic_run(tmp_path_factory):
    """A vesicle run with a non-default wall, through the command."""
    out = tmp_path_factory.mktemp("quadratic")
    config = out / "quadratic.toml"
    config.write_text(QUADRATIC)
    assert cli.main(["vesicles", "--config", str(config), "--out", str(out / "run")]) == 0
    return config, out / "run"


def test_storage_records_the_complete_definition(quadratic_run):
    _config, out = quadratic_run
    definition, frames = read_run(out / "vesicles.h5")
    expected = VesicleRun(WallParameters(nu="quadratic"), VesicleParameters(spacing=0.8))
    assert definition == expected
    assert frames.info["fingerprint"] == expected.fingerprint()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["fingerprint"] == expected.fingerprint()


def test_replay_rebuilds_the_stored_model(quadratic_run, tmp_path):
    _, out = quadratic_run
    summary = json.loads((out / "summary.json").read_text())
    assert cli.main(["replay", str(out / "vesicles.h5"), "--out", str(tmp_path)]) == 0
    replayed = json.loads((tmp_path / "summary.json").read_text())
    assert replayed["secretion"] == pytest.approx(summary["secretion"], rel=1e-9)
    default = VesicleRun(vesicles=VesicleParameters(spacing=0.8)).make_model()
    assert balance(default, default.steady_state())["secretion"] > 1.2 * replayed["secretion"]


def test_replay_checks_the_supply_the_run_ran_with(quadratic_run, tmp_path, capsys):
    """The file records the ρ_s its definition calibrated to; a replay whose calibration
    gives another (another pollenpde version) refuses, naming both, and draws nothing."""
    _, out = quadratic_run
    with h5py.File(out / "vesicles.h5") as file:
        supply = json.loads(file.attrs["inflow_density"])
    summary = json.loads((out / "summary.json").read_text())
    assert supply == summary["inflow_density"] and summary["supply_calibration"] == "run"
    copy = tmp_path / "copy.h5"
    shutil.copy(out / "vesicles.h5", copy)
    with h5py.File(copy, "a") as file:
        file.attrs["inflow_density"] = json.dumps(1.5 * supply)
    assert cli.main(["replay", str(copy), "--out", str(tmp_path / "replay")]) == 2
    err = capsys.readouterr().err
    assert f"{1.5 * supply:.10g}" in err and f"{supply:.10g}" in err and "Traceback" not in err
    assert not (tmp_path / "replay" / "summary.json").exists()


def test_replay_takes_no_config(quadratic_run, tmp_path):
    config, out = quadratic_run
    with pytest.raises(SystemExit) as stop:  # argparse: exit status 2
        cli.main(["replay", str(out / "vesicles.h5"), "--config", str(config)])
    assert stop.value.code == 2


def test_resume_with_another_definition_names_the_keys(quadratic_run, tmp_path, capsys):
    _config, out = quadratic_run
    changed = tmp_path / "changed.toml"
    changed.write_text(QUADRATIC.replace("quadratic", "sine"))
    before = (out / "vesicles.h5").stat().st_mtime_ns
    status = cli.main(["vesicles", "--config", str(changed), "--out", str(out), "--resume"])
    err = capsys.readouterr().err
    assert status == 2
    assert 'wall.nu: "quadratic" → "sine"' in err and "Traceback" not in err
    assert (out / "vesicles.h5").stat().st_mtime_ns == before  # untouched
    assert (out / "summary.json").is_file()  # a refused resume removes no result


@pytest.mark.parametrize(
    "job, first, second",
    [("actin", "[actin]\nnum_x = 16\nnum_theta = 18\nt_end = 12.0\ninterval = 2.0\n",
      "[actin]\nnum_x = 16\nnum_theta = 18\nt_end = 16.0\ninterval = 2.0\nseed = 7\n"),
     ("vesicles", "[vesicles]\nspacing = 0.8\ndiffusivity = 0.3\n",
      "[vesicles]\nspacing = 0.8\ndiffusivity = 0.25\n")],
)  # fmt: skip
def test_a_second_run_into_one_folder_names_itself(tmp_path, job, first, second):
    """The storage, the summary and a replay name the second run, not the first."""
    out = tmp_path / "out"
    for number, text in enumerate((first, second)):
        config = tmp_path / f"run{number}.toml"
        config.write_text(text)
        assert cli.main([job, "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    stored, frames = read_run(out / f"{job}.h5")
    assert stored.fingerprint() == summary["fingerprint"] == frames.info["fingerprint"]
    assert stored.to_dict() == summary["definition"]
    if job == "actin":
        assert stored.actin.seed == 7 and len(frames) == 9
    else:
        assert stored.vesicles.diffusivity == 0.25
    assert cli.main(["replay", str(out / f"{job}.h5"), "--out", str(tmp_path / "replay")]) == 0
    replayed = json.loads((tmp_path / "replay" / "summary.json").read_text())
    assert replayed["fingerprint"] == summary["fingerprint"]


def test_vesicles_resume_continues_the_stored_run(quadratic_run):
    config, out = quadratic_run
    frames = len(read_run(out / "vesicles.h5")[1])
    assert cli.main(["vesicles", "--config", str(config), "--out", str(out), "--resume"]) == 0
    assert len(read_run(out / "vesicles.h5")[1]) >= frames


def test_reproduce_resume_refuses_another_wall_before_computing(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    stored = VesicleRun(WallParameters(nu="quadratic"), VesicleParameters(spacing=0.8))
    from pollenpde.runs.storage import RunStorage

    storage = RunStorage(out / "vesicles.h5", stored, "truncate")
    model = stored.make_model()
    storage.start_writing(model.initial_state())
    storage.append(model.initial_state(), 0.0)
    storage.end_writing()
    config = tmp_path / "run.toml"
    config.write_text("[vesicles]\nspacing = 0.8\n[actin]\nt_end = 50.0\n")
    status = cli.main(["reproduce", "--config", str(config), "--out", str(out), "--resume"])
    assert status == 2
    assert "wall.nu" in capsys.readouterr().err
    assert not (out / "actin.h5").exists()  # refused before the actin run


@pytest.mark.slow
def test_one_writer_per_folder_and_replay_of_a_running_run(tmp_path, capsys, start_and_wait):
    config = tmp_path / "long.toml"
    config.write_text("[actin]\nnum_x = 16\nnum_theta = 18\ndt = 0.02\nt_end = 1500.0\n")
    out = tmp_path / "busy"
    storage = out / "actin.h5"
    command = [sys.executable, "-m", "pollenpde", "actin", "--config", str(config)]
    first = start_and_wait([*command, "--out", str(out)], storage, subprocess.PIPE, 100_000)
    assert first.poll() is None, "the first run must still be running"
    status = cli.main(["actin", "--config", str(config), "--out", str(out)])
    assert status == 2
    assert "in use by a running pollenpde job" in capsys.readouterr().err
    for _ in range(3):  # replays read the file while it is written
        assert cli.main(["replay", str(storage), "--out", str(tmp_path / "replay")]) == 0
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    frames = pde.FileStorage(str(storage), write_mode="readonly")
    assert len(frames) == 751 and np.allclose(np.diff(frames.times), 2.0)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["t_end"] == pytest.approx(1500.0)


def _stored_times(path):
    import h5py

    with h5py.File(path, "r") as file:
        return list(file["times"][:])


def test_frames_are_written_in_chunks(tmp_path, monkeypatch):
    """Frames wait in memory until the first has waited WRITE_SECONDS, then are written
    together; the end of the run writes the rest. The file always holds whole frames."""
    from pollenpde.runs import storage as run_storage

    model = VesicleRun(vesicles=VesicleParameters(spacing=0.8))
    path = tmp_path / "frames.h5"
    stored = run_storage.RunStorage(path, model, "truncate")
    field = pde.ScalarField(pde.CartesianGrid([(0, 1)], 4), 1.0)
    clock = iter([0.0, 0.5, 0.9, 1.2, 1.3])  # the seconds at each frame
    monkeypatch.setattr(run_storage, "monotonic", lambda: next(clock))
    stored.start_writing(field)
    stored.append(field, 0.0)
    stored.append(field, 1.0)
    assert _stored_times(path) == []  # kept: 0.5 s since the first
    stored.append(field, 2.0)
    assert _stored_times(path) == []  # 0.9 s
    stored.append(field, 3.0)  # 1.2 s ≥ WRITE_SECONDS: all four are written
    assert _stored_times(path) == [0.0, 1.0, 2.0, 3.0]
    stored.append(field, 4.0)
    stored.end_writing()
    assert _stored_times(path) == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_a_failed_run_keeps_its_frames(tmp_path):
    """An unstable run stops with an error; its frames up to the failure are on disk."""
    from pollenpde import UnstableRunError, simulate_vesicles
    from pollenpde.runs.storage import RunStorage

    run = VesicleRun(vesicles=VesicleParameters(spacing=0.8, time_stepping="explicit"))
    model = run.make_model()
    stored = RunStorage(tmp_path / "failed.h5", run, "truncate")
    dt = 3 * model.stable_time_step()
    with pytest.raises(UnstableRunError):
        simulate_vesicles(model, [stored.tracker(50 * dt)], progress=False, dt=dt)
    assert len(_stored_times(tmp_path / "failed.h5")) >= 1


def test_a_job_reads_its_own_file_without_the_probe(quadratic_run, monkeypatch):
    """read_run probes a file in a child process unless told that the caller wrote it."""
    from pollenpde.runs import storage as run_storage

    _, out = quadratic_run

    def refuse(copy, path):
        raise run_storage.RunFileError("probed")

    monkeypatch.setattr(run_storage, "_probe", refuse)
    with pytest.raises(run_storage.RunFileError, match="probed"):
        read_run(out / "vesicles.h5")
    definition, frames = read_run(out / "vesicles.h5", probe=False)
    assert definition.vesicles.spacing == 0.8 and len(frames) > 1


def test_a_finished_job_leaves_no_lock_file(quadratic_run):
    _, out = quadratic_run
    assert not list(out.glob("*.lock")) and not list(out.glob(".*.lock"))
    _, frames = read_run(out / "vesicles.h5")
    assert frames.info["finished"] is True


@pytest.fixture
def immutable():
    """Make folders and files immutable (chattr +i; root ignores a missing write bit):
    ``immutable(path, ...)``; undone after the test. Skips where the file system has no
    such flag."""
    made = []

    def make(*paths):
        for path in paths:
            done = subprocess.run(["chattr", "+i", str(path)], capture_output=True)
            if done.returncode != 0:
                pytest.skip(f"chattr +i is not supported here: {done.stderr.decode().strip()}")
            made.append(path)

    yield make
    for path in reversed(made):
        subprocess.run(["chattr", "-i", str(path)], check=True)


def test_replay_of_a_read_only_run_writes_nothing_beside_it(quadratic_run, tmp_path, immutable):
    """Issue 28: replay opened FILE.h5.lock for writing beside the file, an OSError traceback
    in a read-only folder, and left a .lock beside anything it was given."""
    import shutil

    _, out = quadratic_run
    archive = tmp_path / "archive"
    archive.mkdir()
    shutil.copy(out / "vesicles.h5", archive / "vesicles.h5")
    (archive / "notes.txt").write_text("not a run\n")
    immutable(archive / "vesicles.h5", archive)
    before = sorted(archive.iterdir())
    assert cli.main(["replay", str(archive / "vesicles.h5"), "--out", str(tmp_path / "o")]) == 0
    assert cli.main(["replay", str(archive / "notes.txt"), "--out", str(tmp_path / "p")]) == 2
    assert sorted(archive.iterdir()) == before
    assert not list((tmp_path / "o").glob(".*lock"))  # the replay's own --out: released


def test_replay_of_an_unfinished_run_says_so(tmp_path, capsys):
    """A run still being written (or interrupted, or killed) is replayed up to its last
    frame, with a warning and ``finished: false``."""
    from pollenpde.runs.storage import RunStorage

    run = VesicleRun(vesicles=VesicleParameters(spacing=0.8))
    model = run.make_model()
    storage = RunStorage(tmp_path / "vesicles.h5", run, "truncate")
    storage.start_writing(model.initial_state())
    for time in (0.0, 200.0, 400.0):
        storage.append(model.initial_state(), time)
    storage.end_writing()  # as a killed or interrupted run leaves it: not marked finished
    out = tmp_path / "replay"
    assert cli.main(["replay", str(tmp_path / "vesicles.h5"), "--out", str(out)]) == 0
    assert "has not finished: its last frame is at t = 400 of t_end = 30000" in (
        capsys.readouterr().err
    )
    assert json.loads((out / "summary.json").read_text())["finished"] is False
    assert not (tmp_path / "vesicles.h5.lock").exists()


def test_a_movie_may_go_into_the_replay_folder_it_creates(quadratic_run, tmp_path):
    _, out = quadratic_run
    folder = tmp_path / "o" / "M"
    movie = folder / "run.gif"
    status = cli.main(["replay", str(out / "vesicles.h5"), "--out", str(folder), "--movie",
                       str(movie)])  # fmt: skip
    assert status == 0 and movie.stat().st_size > 1000
