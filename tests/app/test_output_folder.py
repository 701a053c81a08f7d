"""A run never destroys what it has not replaced: the earlier results in --out stay until
the new ones are written, come back if the run fails or is interrupted, and an input inside
--out that the run would replace is refused (pollenpde.app.output, issue 36)."""

import json

import numpy as np
import pytest

from pollenpde.app import cli, jobs, output
from pollenpde.physics.growth import oscillating_path, synthetic_kymograph
from pollenpde.runs.storage import RunFileError

SCALE = ["--pixel-size", "0.216", "--frame-interval", "4"]


@pytest.fixture
def finished(tmp_path):
    """An output folder holding a finished growth run: (its folder, its record, the files
    with their bytes)."""
    record = tmp_path / "kymo.txt"
    np.savetxt(record, synthetic_kymograph(oscillating_path(200, 0.8, 20.0, 0.5), 200))
    out = tmp_path / "out"
    assert cli.main(["growth", str(record), *SCALE, "--out", str(out)]) == 0
    files = {path.name: path.read_bytes() for path in out.iterdir() if path.is_file()}
    assert "summary.json" in files and len(files) == 4
    return out, record, files


def _same(out, files):
    now = {path.name: path.read_bytes() for path in out.iterdir() if path.is_file()}
    return now == files


@pytest.mark.parametrize("error", [RuntimeError("the model failed"), KeyboardInterrupt()])
def test_a_run_that_fails_after_drawing_leaves_the_earlier_results(finished, monkeypatch,
                                                                    error):  # fmt: skip
    out, record, files = finished

    def failing(run, folder, resume=False, draw=True):
        (folder / "growth_rate.png").write_bytes(b"half drawn")
        (folder / "summary.json").write_text("{}")
        raise error

    monkeypatch.setitem(jobs.RUNNERS, "growth", failing)
    command = ["growth", str(record), *SCALE, "--out", str(out)]
    if isinstance(error, KeyboardInterrupt):
        assert cli.main(command) == 130
    else:
        with pytest.raises(RuntimeError):  # (a bug's traceback, as the command shows it)
            cli.main(command)
    assert _same(out, files) and not (out / output.PREVIOUS).exists()


def test_a_refused_record_touches_nothing(finished, tmp_path, capsys):
    out, _, files = finished
    short = tmp_path / "short.txt"
    np.savetxt(short, synthetic_kymograph(oscillating_path(3, 0.8, 20.0, 0.5), 200))
    assert cli.main(["growth", str(short), *SCALE, "--out", str(out)]) == 2
    assert "needs at least 7" in capsys.readouterr().err
    assert _same(out, files)


def test_the_growth_summary_given_to_a_run_in_its_own_folder_is_refused(finished, capsys):
    """tip --growth o/summary.json --out o deleted the growth run it was handed."""
    out, _, files = finished
    status = cli.main(["tip", "--growth", str(out / "summary.json"), "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2 and "whose results this run replaces" in err and "Traceback" not in err
    assert _same(out, files)


def test_a_run_killed_mid_way_is_settled_by_the_next(finished):
    """A run killed (SIGKILL) after setting the earlier results aside: the next run puts
    them back before its own start, so nothing is lost, and then replaces them."""
    out, record, files = finished
    stash = out / output.PREVIOUS
    stash.mkdir()
    for name in files:
        (out / name).replace(stash / name)
    (out / "growth_rate.png").write_bytes(b"half drawn by the killed run")
    output.recover_interrupted(out)
    assert _same(out, files) and not stash.exists()
    assert cli.main(["growth", str(record), *SCALE, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert sorted(summary["figures"]) == sorted(set(files) - {"summary.json"})


def test_an_earlier_result_that_cannot_be_set_aside_is_named(finished, monkeypatch):
    out, _, files = finished
    real = type(out).replace

    def stuck(self, target):
        if self.name == "summary.json":
            raise PermissionError(13, "Operation not permitted")
        return real(self, target)

    monkeypatch.setattr(type(out), "replace", stuck)
    refused = pytest.raises(RunFileError, match=r"cannot replace .*summary\.json")
    with refused, output.replacing_results(out):
        pytest.fail("the block must not run")
    monkeypatch.undo()
    assert _same(out, files) and not (out / output.PREVIOUS).exists()
