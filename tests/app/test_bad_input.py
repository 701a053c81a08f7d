"""Bad input exits 2 before anything is computed; odd results are refused, flagged or null.

Each case is one of the probe's (issue 18): the command, the configuration, the
exit status and the message that names the file, section and key.
"""

import json
import math
import time

import h5py
import pytest

from pollenpde.app import cli
from pollenpde.physics.vesicles import JAMMED
from pollenpde.runs import storage

VESICLES = "[vesicles]\nspacing = 0.8\ntime_run = false\n"
EXPLICIT = "[vesicles]\nspacing = 0.8\ntime_stepping = 'explicit'\n"
SLOW_FLOW = "[vesicles]\nflow = 'computed'\nstreaming_speed = 0.1\n"


@pytest.mark.parametrize(
    "job, text, message",
    [
        ("actin", "[actin]\ndt = 1e-300\n", r"[actin] dt = 1e-300 needs 6e+302 steps"),
        ("vesicles", EXPLICIT + "time_step_fraction = 1e-300\n",
         "[vesicles] time_step_fraction = 1e-300 gives a time step of"),
        ("vesicles", EXPLICIT + "t_end = 1e-6\ninterval = 1e-6\n",
         "[vesicles] interval = 1e-06 s is shorter than one time step"),
        ("vesicles", "[vesicles]\nspacing = 0.8\ninterval = 1e-6\n",
         "[vesicles] interval = 1e-06 s gives 3e+10 frames to t_end = 30000.0 s, more than"),
        ("vesicles", VESICLES + "diffusivity = 1e9\n",
         "[vesicles] diffusivity must be a finite number in (0, 10]"),
        ("vesicles", VESICLES + "core_radius = 100.0\n",
         "[vesicles] core_radius = 100.0 µm must be smaller than the tube radius"),
        ("vesicles", VESICLES + "fringe_distance = 100.0\n",
         "[vesicles] band_width = 5.0 µm with fringe_distance = 100.0 µm and"),
        ("vesicles", VESICLES + "band_width = 100.0\n",
         "[vesicles] band_width = 100.0 µm with fringe_distance = 5.0 µm"),
        ("vesicles", VESICLES + "fringe_distance = 1e-6\n",
         "[vesicles] fringe_distance = 1e-06 µm puts the front where the dome's radius is"),
        ("wall", "[wall]\nnum_points = 1000000000\n", "[wall] num_points must be an integer in"),
        ("wall", "[wall]\nradius = 1e300\n", "[wall] radius must be a finite number in [0.1, 10"),
        ("wall", "[wall]\nradius = 1e-300\n", "[wall] radius must be a finite number in"),
        ("fringe", "[fringe]\ntemperature = 1e-300\n", "[fringe] temperature must be"),
        ("fringe", "[fringe]\nactin_concentration = 1e300\n", "[fringe] actin_concentration"),
        ("actin", "[actin]\nseed = 100000000000000000000000\n", "[actin] seed must be an integer"),
        ("vesicles", f'[vesicles]\nscenario = "{"x" * 100_000}"\n', "got 'xxxxxxxx"),
        # issue 36: a streaming speed that the wall's own speed reaches (it divided by 0)
        *[(job, SLOW_FLOW, "[vesicles] streaming_speed = 0.1 µm/s is not faster than the wall")
          for job in ("flow", "vesicles", "reproduce", "tip")],
        # issue 36: a dome deeper than the modelled tube (the computed flow hung)
        *[(job, "[wall]\nradius = 18.5\n[vesicles]\nsize_scaling = 'none'\n",
           "[vesicles] the dome (a = 18.5 µm) is 40.65 µm deep: with band_width = 5.0 µm it "
           "does not fit the modelled tube") for job in ("flow", "vesicles", "reproduce", "tip")],
    ],
)  # fmt: skip
def test_bad_values_exit_2_before_anything_runs(tmp_path, capsys, job, text, message):
    config, out = tmp_path / "bad.toml", tmp_path / "out"
    config.write_text(text)
    clock = time.perf_counter()
    assert cli.main([job, "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "bad.toml" in err and "Traceback" not in err
    assert len(err) < 1000  # a huge value is cut, not repeated
    assert not (out / "summary.json").exists() and not list(out.glob("*.h5"))
    assert time.perf_counter() - clock < 20


def test_no_secretion_gives_null_ratios_and_strict_json(tmp_path):
    """0/0 is undefined: null in summary.json (strict JSON), '–' in the table."""
    config, out = tmp_path / "run.toml", tmp_path / "out"
    config.write_text(VESICLES + 'scenario = "no-secretion"\n')
    assert cli.main(["vesicles", "--config", str(config), "--out", str(out)]) == 0
    text = (out / "summary.json").read_text()
    summary = json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in JSON"))
    assert summary["secretion"] == 0 and summary["delivered_over_secretion"] is None


def test_zero_fusion_rate_is_no_division_by_zero(tmp_path, capsys):
    config, out = tmp_path / "run.toml", tmp_path / "out"
    config.write_text(VESICLES + "mean_fusion_rate_per_min = 0.0\n")
    assert cli.main(["vesicles", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["supply_number"] is None and summary["delivered_over_secretion"] is None
    assert "supply_number" in capsys.readouterr().out


def test_a_jammed_tube_warns_and_says_so(tmp_path, capsys):
    """The 3-D tube at v_b = 0.8 µm/s jams (docs/model.md): a warning and a summary flag;
    at its calibrated v_b = 3 µm/s it does not."""
    config, out = tmp_path / "run.toml", tmp_path / "out"
    config.write_text(VESICLES + 'geometry = "axisymmetric"\nbackward_speed = 0.8\n')
    assert cli.main(["vesicles", "--config", str(config), "--out", str(out)]) == 0
    assert "pollenpde: warning: the tube is jammed" in capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["jammed"] is True and summary["max_volume_fraction"] > JAMMED * 0.64
    for calibrated in (VESICLES, VESICLES + 'geometry = "axisymmetric"\n'):
        config.write_text(calibrated)
        assert cli.main(["vesicles", "--config", str(config), "--out", str(out)]) == 0
        assert json.loads((out / "summary.json").read_text())["jammed"] is False


def test_summary_json_has_no_nan(tmp_path):
    """A value that is not finite is written as null and listed under 'undefined'."""
    from pollenpde.app.output import write_summary

    write_summary(tmp_path, {"a": math.nan, "b": {"c": math.inf}, "d": 1.0}, {}, [])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["a"] is None and summary["b"]["c"] is None and summary["d"] == 1.0
    assert set(summary["undefined"]) == {"a", "b.c"}


@pytest.fixture(scope="module")
def stored_run(tmp_path_factory):
    """A small actin run's storage file."""
    out = tmp_path_factory.mktemp("stored")
    config = out / "small.toml"
    config.write_text("[actin]\nnum_x = 16\nnum_theta = 18\nt_end = 12.0\ninterval = 2.0\n")
    assert cli.main(["actin", "--config", str(config), "--out", str(out / "run")]) == 0
    return out / "run" / "actin.h5"


def _damaged(source, path, how):
    data = bytearray(source.read_bytes())
    if how == "truncated":
        data = data[: len(data) // 2]
    elif how == "tail":
        data = data[-100:]
    else:  # zeroed in the middle
        data[len(data) // 2 : len(data) // 2 + 5000] = bytes(5000)
    path.write_bytes(bytes(data))
    return path


@pytest.mark.parametrize("how", ["truncated", "tail", "zeroed"])
@pytest.mark.parametrize("command", ["replay", "resume"])
def test_damaged_storage_files_are_named(stored_run, tmp_path, capsys, how, command):
    folder = tmp_path / "run"
    folder.mkdir()
    damaged = _damaged(stored_run, folder / "actin.h5", how)
    if command == "replay":
        status = cli.main(["replay", str(damaged), "--out", str(tmp_path / "replay")])
    else:
        config = tmp_path / "small.toml"
        config.write_text("[actin]\nnum_x = 16\nnum_theta = 18\nt_end = 12.0\ninterval = 2.0\n")
        status = cli.main(["actin", "--config", str(config), "--out", str(folder), "--resume"])
    err = capsys.readouterr().err
    assert status == 2
    assert f"{damaged} is damaged" in err and "Traceback" not in err
    assert "/tmp/tmp" not in err.replace(str(tmp_path), "")  # no temporary copy's path


def test_a_storage_file_that_hangs_its_reader_is_refused(stored_run, monkeypatch):
    """A probe that does not finish (as h5py on some damaged files) is stopped in time."""
    monkeypatch.setattr(storage, "_PROBE", "import time; time.sleep(60)")
    monkeypatch.setattr(storage, "PROBE_SECONDS", (1.0, 0.0))
    clock = time.perf_counter()
    with pytest.raises(storage.RunFileError, match="did not finish in 1 s"):
        storage.read_run(stored_run)
    assert time.perf_counter() - clock < 10


@pytest.mark.slow
def test_no_corruption_of_the_file_header_hangs_or_passes(stored_run, tmp_path, monkeypatch):
    """5 kB zeroed anywhere in the first 20 kB (h5py hung on some such files): each is
    reported as damaged, in time, or read as the run it is. (A hung read is refused after
    the probe's time, 1 s here; the others fail or pass in 0.1-0.2 s.)"""
    monkeypatch.setattr(storage, "PROBE_SECONDS", (1.0, 0.0))
    data = stored_run.read_bytes()
    definition, frames = storage.read_run(stored_run)
    for offset in range(0, 20_000, 1000):
        damaged = bytearray(data)
        damaged[offset : offset + 5000] = bytes(5000)
        path = tmp_path / f"zeroed-{offset}.h5"
        path.write_bytes(bytes(damaged))
        try:
            read = storage.read_run(path)
        except storage.RunFileError as err:
            assert "is damaged" in str(err) or "no pollenpde run" in str(err), offset
        else:  # the zeros fell where nothing is read: the same run and frames
            assert read[0] == definition and len(read[1]) == len(frames), offset


def test_replay_of_a_definition_with_an_unknown_key(stored_run, tmp_path, capsys):
    path = tmp_path / "odd.h5"
    path.write_bytes(stored_run.read_bytes())
    with h5py.File(path, "a") as file:
        definition = json.loads(file.attrs["definition"])
        definition["actin"]["colour"] = "red"
        file.attrs["definition"] = json.dumps(definition)
    assert cli.main(["replay", str(path), "--out", str(tmp_path / "replay")]) == 2
    err = capsys.readouterr().err
    assert "holds a run definition that cannot be rebuilt" in err and "colour" in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "movie, message", [("missing/run.gif", "does not exist"), ("run.mp4", "must be a .gif")]
)
def test_replay_movie_is_checked_before_drawing(stored_run, tmp_path, capsys, movie, message):
    out = tmp_path / "replay"
    status = cli.main(
        ["replay", str(stored_run), "--out", str(out), "--movie", str(tmp_path / movie)]
    )
    assert status == 2 and message in capsys.readouterr().err
    assert not out.exists()  # refused before any figure
