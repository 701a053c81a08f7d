"""The ``pollenpde growth`` command on the public kymograph of Damineli et al. 2017 and on
records that cannot be analysed."""

import csv
import json

import numpy as np
import pytest

from pollenpde.app import cli
from pollenpde.physics.growth import analyse_track, oscillating_path, synthetic_kymograph
from pollenpde.runs.public_data import METAMORPH_TUBES
from pollenpde.runs.records import TipTrackRecord

SCALE = ["--pixel-size", "0.216", "--frame-interval", "4"]


def run(tmp_path, record, *options):
    out = tmp_path / "out"
    return cli.main(["growth", str(record), *options, "--out", str(out)]), out


def test_the_public_kymograph_grows_and_oscillates_as_chuknorris_reports(
    tmp_path, capsys, public_data
):
    """Arab_Col-0_Kymo_190815-A: CHUKNORRIS reports 3.23 µm/min and a periodogram period
    of 0.75 min (measured here: 3.235 µm/min, 0.778 min; the wavelet ridge's 0.82 min)."""
    status, out = run(tmp_path, public_data("kymograph-190815-A"), *SCALE)
    assert status == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["mean_growth_rate_per_min"] == pytest.approx(3.23, rel=0.05)
    assert summary["periodogram_period_min"] == pytest.approx(0.75, rel=0.10)
    assert summary["oscillating"] is True
    assert (summary["frames"], summary["pixels"]) == (351, 506)
    assert summary["pixel_size"] == 0.216 and summary["frame_interval"] == 4.0
    assert summary["tip_end"] == "last column"
    assert sorted(summary["figures"]) == [
        "growth_kymograph.png", "growth_rate.png", "growth_wavelet.png",
    ]  # fmt: skip
    assert all((out / name).stat().st_size > 10_000 for name in summary["figures"])
    assert "mean_growth_rate_per_min" in capsys.readouterr().out


def test_a_tiff_and_a_transposed_record_give_the_same_growth(tmp_path):
    """The same synthetic record as a TIFF, and as a text matrix with time along the columns
    and the tip at the first column (LF line ends)."""
    import tifffile

    data = synthetic_kymograph(oscillating_path(300, 0.8, 20.0, 0.5), 400).astype(np.float32)
    tiff = tmp_path / "kymo.tif"
    tifffile.imwrite(tiff, data)
    text = tmp_path / "kymo.txt"
    np.savetxt(text, data[:, ::-1].T, delimiter=" ")
    means = []
    for record, options in ((tiff, []), (text, ["--config", str(tmp_path / "t.toml")])):
        (tmp_path / "t.toml").write_text('[growth]\ntime_axis = "columns"\n')
        status, out = run(tmp_path, record, *SCALE, *options)
        assert status == 0
        summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        means.append(summary["mean_growth_rate_per_min"])
    assert summary["tip_end"] == "first column"
    assert means[1] == pytest.approx(means[0], rel=1e-6)


@pytest.mark.parametrize(
    "text, options, message",
    [("1\t2\t3\r4\t5\r", SCALE, "ragged rows: row 2 has 2 cells, row 1 has 3"),
     ("1 2 3\n4 x 6\n", SCALE, "row 2, column 2 is 'x', not a number"),
     ("1 2 3 4\n", SCALE, "at least 2 rows and columns"),
     ("5 5 5 5\n" * 8, SCALE, "no tip edge in the record"),
     ("1 2 3 4\n" * 3, SCALE, "3 frames; a growth record needs at least 7"),
     (None, ["--pixel-size", "-0.2", "--frame-interval", "4"], "pixel_size must be"),
     (None, ["--frame-interval", "4"], "give the record's pixel size")],
)  # fmt: skip
def test_a_record_that_cannot_be_analysed_exits_2_with_the_reason(tmp_path, capsys, text,
                                                                   options, message):  # fmt: skip
    record = tmp_path / "bad.txt"
    if text is None:
        np.savetxt(record, synthetic_kymograph(oscillating_path(100, 0.8, 20.0, 0.5), 200))
    else:
        record.write_text(text, encoding="utf-8", newline="")
    status, out = run(tmp_path, record, *options)
    err = capsys.readouterr().err
    assert status == 2
    assert message in err and "Traceback" not in err
    assert not (out / "summary.json").exists()


def _track(tmp_path, header, columns, newline="\n"):
    path = tmp_path / "track.csv"
    rows = [header] + [",".join(f"{v:.6f}" for v in row) for row in zip(*columns, strict=True)]
    path.write_text(newline.join(rows) + newline, encoding="utf-8", newline="")
    return path


def test_a_tip_track_gives_its_growth_rate_and_period(tmp_path):
    """A tip track in x, y (pixels, seconds), the same as a distance in µm, and its growth
    rate as the data set's unit-less 'Time,Growth rate' (min, µm/min, CR line ends): one
    mean rate and period (20 periods of 20 frames of 4 s)."""
    path = oscillating_path(400, 0.8, 20.0, 0.5)  # px a frame
    seconds = 4.0 * np.arange(400)
    angle = np.deg2rad(30)
    xy = _track(tmp_path, "time (s),x (px),y (px)",
                [seconds, path * np.cos(angle), path * np.sin(angle)])  # fmt: skip
    status, out = run(tmp_path, xy, "--pixel-size", "0.216")
    assert status == 0
    first = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    drawn = (path[-1] - path[0]) * 0.216 / (399 * 4 / 60)
    assert first["mean_growth_rate_per_min"] == pytest.approx(drawn, rel=1e-6)
    assert first["periodogram_period_min"] == pytest.approx(20 * 4 / 60, rel=0.02)
    assert first["oscillating"] and first["frame_interval"] == pytest.approx(4.0)
    assert sorted(first["figures"]) == ["growth_rate.png", "growth_wavelet.png"]
    rate = np.diff(path) * 0.216 / (4 / 60)
    series = _track(tmp_path, "Time,Growth rate", [seconds[1:] / 60, rate], newline="\r")
    status, out = run(tmp_path, series)
    assert status == 0
    second = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert second["mean_growth_rate_per_min"] == pytest.approx(drawn, rel=0.01)
    assert second["period_min"] == pytest.approx(first["period_min"], rel=0.02)


def test_a_track_s_units_may_be_given_instead_of_in_its_header(tmp_path):
    record = _track(tmp_path, "time,x", [4.0 * np.arange(200), 0.8 * np.arange(200)])
    config = tmp_path / "units.toml"
    config.write_text('[growth]\ntime_unit = "s"\nlength_unit = "px"\n')
    status, out = run(tmp_path, record, "--config", str(config), "--pixel-size", "0.216")
    assert status == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["mean_growth_rate_per_min"] == pytest.approx(0.8 * 0.216 * 15, rel=1e-9)


@pytest.mark.parametrize(
    "header, message",
    [("time,x (px)", "give the unit of 'time' in its header"),
     ("time (s),x", "give a length unit in the header"),
     ("time (s),brightness (au)", "names no position"),
     ("time (s),x (px)", "a track in pixels needs --pixel-size")],
)  # fmt: skip
def test_a_track_without_its_units_exits_2_naming_them(tmp_path, capsys, header, message):
    record = _track(tmp_path, header, [np.arange(50.0), np.arange(50.0)])
    status, _ = run(tmp_path, record)
    err = capsys.readouterr().err
    assert status == 2 and message in err and "Traceback" not in err


@pytest.mark.slow
def test_the_model_runs_at_the_measured_growth_rate(tmp_path, capsys, public_data):
    """reproduce --growth: [wall] v_g is the record's mean and R̄ is the SI's scaled by it;
    the report says so; tip --growth sets the measured rate and period beside its own."""
    kymograph = public_data("kymograph-190815-A")
    status, out = run(tmp_path, kymograph, *SCALE)
    assert status == 0
    measured = out / "summary.json"
    rate = json.loads(measured.read_text(encoding="utf-8"))["mean_growth_rate_per_min"]
    config = tmp_path / "quick.toml"
    config.write_text("[actin]\nnum_x = 20\nnum_theta = 18\ndt = 0.02\n[vesicles]\nspacing = 0.5\n")
    model = tmp_path / "model"
    command = ["reproduce", "--config", str(config), "--growth", str(measured), "--out", str(model)]
    assert cli.main(command) == 0
    # the orthogonal comparison's ν < 0 is named as the comparison's, not the tip's
    assert "part 5, orthogonal step (for comparison): the flow coupling" in capsys.readouterr().err
    summary = json.loads((model / "summary.json").read_text(encoding="utf-8"))
    assert summary["measured_growth"]["growth_rate_per_min"] == pytest.approx(rate)
    scaled = summary["measured_growth"]["mean_fusion_rate_per_min"]
    assert scaled == pytest.approx(0.02468 * rate / 7.0, rel=1e-3)  # the SI's R̄ × v / 7
    # the definition keeps what it was given; the parts run at the record's rate
    assert summary["definition"]["wall"]["growth_rate_per_min"] == 7.0
    assert f"measured ({kymograph.name}" in (model / "report.md").read_text()
    tip = summary["tip"]
    assert tip["growth_rate_measured_per_min"] == pytest.approx(rate)
    assert tip["period_measured_min"] == pytest.approx(0.82, rel=0.02) and tip["period_min"] is None
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"definition": {"job": "tip"}, "mean_growth_rate_per_min": 1}))
    assert cli.main(["tip", "--growth", str(wrong), "--out", str(tmp_path / "t")]) == 2


def test_a_metamorph_export_is_read_as_it_is(tmp_path, capsys, public_data):
    """The MetaMorph "Track Object" export of the same tube (Damineli et al. 2017): object
    1's x, y in pixels. Its time stamps are wrong (0.002 s a frame): at them the rate is
    implausible and warns; at the 4 s it was filmed at it oscillates at the kymograph's
    period (0.73 against 0.78 min), growing at 2.78 µm/min along the tube (the path's
    length, noise and all, read 2.87; MetaMorph follows its own region of interest, not the
    edge, and the kymograph reads 3.235)."""
    track = public_data("metamorph-190815-A")
    status, out = run(tmp_path, track, *SCALE)
    assert status == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["frames"] == 352 and summary["frame_interval"] == pytest.approx(4.0)
    assert summary["periodogram_period_min"] == pytest.approx(0.75, rel=0.10)
    assert summary["mean_growth_rate_per_min"] == pytest.approx(2.785, rel=0.01)
    assert summary["oscillating"]
    capsys.readouterr()
    assert run(tmp_path, track, "--pixel-size", "0.216")[0] == 0
    assert "faster than any pollen tube" in capsys.readouterr().err


@pytest.mark.parametrize("tube", sorted(METAMORPH_TUBES))
def test_every_public_metamorph_track_advances_along_its_tube(public_data, tube):
    """The data set's seven MetaMorph exports (4 s a frame, 0.216 µm a pixel): each grows
    at least at the rate of its chord, the net displacement over the duration, and at most
    7 % faster (they bend little; measured 0.6–5.6 %). Orienting the tangents by
    continuity read 260713-A at −1.07 µm/min (its chord: 1.05) and 300713-A at 1.91
    (1.48)."""
    path = public_data(f"metamorph-{tube}")
    track = TipTrackRecord.read(path, frame_interval=4.0)
    rate = analyse_track(track.time, track.values(0.216), track.kind).rate.mean
    rows = [row for row in csv.reader(path.read_text().splitlines()) if row]
    names = [cell.strip().strip('"').lower() for cell in rows[0]]
    column = {name: names.index(name) for name in ("x", "y", "object #")}
    cells = [{name: float(row[k].strip().strip('"')) for name, k in column.items()}
             for row in rows[1:]]  # fmt: skip
    xy = np.array([[row["x"], row["y"]] for row in cells if row["object #"] == 1])
    chord = np.hypot(*(xy[-1] - xy[0])) * 0.216 / (track.time[-1] - track.time[0])
    assert chord <= rate <= 1.07 * chord
