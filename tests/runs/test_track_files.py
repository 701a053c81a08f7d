"""Growth records as labs write them: separators and decimal marks of any locale, byte-order
marks, UTF-16, and files that are not records at all (pollenpde.runs.records)."""

import json

import numpy as np
import pytest

from pollenpde.app import cli
from pollenpde.runs.records import KymographRecord, TipTrackRecord, is_track, split_cells

SECONDS = 2.0 * np.arange(300)
X_PX = 0.5 * np.arange(300)  # 0.5 px a frame of 2 s: 3.0 µm/min at 0.2 µm
RATE = 3.0  # µm/min


def _write(path, header, columns, separator=",", decimal=".", encoding="utf-8"):
    rows = [header] + [
        separator.join(f"{value:.6f}".replace(".", decimal) for value in row)
        for row in zip(*columns, strict=True)
    ]
    path.write_text("\r\n".join(rows) + "\r\n", encoding=encoding, newline="")
    return path


@pytest.mark.parametrize(
    "separator, decimal, encoding",
    [(",", ".", "utf-8"), (";", ",", "utf-8"), ("\t", ",", "utf-8"), (";", ",", "utf-8-sig"),
     (",", ".", "utf-8-sig"), ("\t", ".", "utf-16")],
    ids=["plain", "european", "tab-comma", "european-bom", "excel-utf8", "utf16"],
)  # fmt: skip
def test_a_track_is_read_whatever_its_locale(tmp_path, separator, decimal, encoding):
    """A European CSV (';' between cells, ',' as the decimal mark) read 0.0 µm/min before;
    a byte-order mark gave 'no time column'."""
    header = separator.join(["Time (s)", "x (px)", "y (px)"])
    path = _write(tmp_path / "track.csv", header, [SECONDS, X_PX, 0 * X_PX], separator,
                  decimal, encoding)  # fmt: skip
    track = TipTrackRecord.read(path)
    rate = (track.value[-1] - track.value[0]) * 0.2 / (track.time[-1] - track.time[0])
    assert rate == pytest.approx(RATE, rel=1e-6)


def test_the_separator_is_the_file_s_own():
    rows, separator = split_cells(["a;b;c", "1,5;2,5;3", "4;5;6"])
    assert separator == ";" and rows[1] == ["1.5", "2.5", "3"]
    rows, separator = split_cells(["1.5,2,3", "4,5,6"])
    assert separator == "," and rows[0] == ["1.5", "2", "3"]
    rows, separator = split_cells(["1 2  3", "4 5 6"])
    assert separator == " " and rows[0] == ["1", "2", "3"]


def test_a_comma_separated_kymograph_is_read(tmp_path):
    data = np.arange(12.0).reshape(3, 4)
    path = tmp_path / "kymo.txt"
    path.write_text("\n".join(",".join(f"{v:g}" for v in row) for row in data) + "\n")
    np.testing.assert_array_equal(KymographRecord.read(path).array, data)


def test_a_track_saved_as_text_is_read_as_a_track(tmp_path):
    path = _write(tmp_path / "track.txt", "Time (s)\tx (px)", [SECONDS, X_PX], "\t")
    numbers = tmp_path / "kymo.txt"
    numbers.write_text("1e-3 2 3\n4 5 6\n")
    wide = _write(tmp_path / "wide.txt", "Time (s)\tx (px)", [SECONDS, X_PX], "\t",
                  encoding="utf-16")  # fmt: skip
    assert is_track(path) and not is_track(numbers) and is_track(wide)


def test_a_rate_without_its_unit_is_refused_naming_the_column(tmp_path):
    path = _write(tmp_path / "rate.csv", "Time (min),Growth rate", [SECONDS / 60, X_PX])
    with pytest.raises(ValueError, match=r"give the unit of 'growth rate' in its header"):
        TipTrackRecord.read(path)


@pytest.mark.parametrize(
    "head, message",
    [(b"II*\x00" + bytes(100), "a TIFF image: name it .tif"),
     (b"Iout" + bytes(100), "an ImageJ outline (.roi): give it as --contour"),
     (b"\x01\x02\x00\x00junk" * 20, "binary bytes")],
    ids=["tiff", "roi", "junk"],
)  # fmt: skip
def test_a_file_that_is_not_a_text_record_says_what_it_is(tmp_path, capsys, head, message):
    path = tmp_path / "record.txt"
    path.write_bytes(head)
    status = cli.main(["growth", str(path), "--pixel-size", "0.2", "--frame-interval", "2",
                       "--out", str(tmp_path / "out")])  # fmt: skip
    err = capsys.readouterr().err
    assert status == 2 and message in err and "Traceback" not in err


@pytest.mark.parametrize("time_axis", ["rows", "columns"])
def test_an_imagej_tiff_carries_its_own_calibration(tmp_path, time_axis):
    """An ImageJ kymograph calibrated in microns and seconds needs no --pixel-size or
    --frame-interval (it was told that it does not carry them)."""
    tifffile = pytest.importorskip("tifffile")
    from pollenpde.physics.growth import oscillating_path, synthetic_kymograph

    data = synthetic_kymograph(oscillating_path(200, 0.5, 20.0, 0.5), 200).astype(np.float32)
    steps = {"unit": "micron", "yunit": "sec"}
    resolution = (1 / 0.2, 1 / 2.0)
    if time_axis == "columns":
        data, steps, resolution = data.T, {"unit": "sec", "yunit": "micron"}, (1 / 2.0, 1 / 0.2)
    path = tmp_path / "kymo.tif"
    tifffile.imwrite(path, data, imagej=True, resolution=resolution, metadata=steps)
    config = tmp_path / "axis.toml"
    config.write_text(f'[growth]\ntime_axis = "{time_axis}"\n')
    out = tmp_path / "out"
    assert cli.main(["growth", str(path), "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["pixel_size"] == pytest.approx(0.2) and summary["frame_interval"] == 2.0
    assert summary["mean_growth_rate_per_min"] == pytest.approx(3.0, rel=0.02)


@pytest.mark.parametrize(
    "seconds, message",
    [(np.concatenate([np.arange(100) * 1e-6, [100.0]]), "would become 100000001"),
     (np.arange(200_001) * 2.0, "200001 frames; a growth record is analysed in at most")],
    ids=["tiny-steps", "too-long"],
)  # fmt: skip
def test_a_track_too_large_to_analyse_is_refused_at_once(tmp_path, capsys, seconds, message):
    """A track with a tiny time step tried to allocate 7.28 TiB; 400 000 rows hit a
    MemoryError after 87 s."""
    path = tmp_path / "track.csv"
    np.savetxt(path, np.c_[seconds, 0.05 * seconds], delimiter=",", header="time (s),x (µm)",
               comments="")  # fmt: skip
    out = tmp_path / "out"
    assert cli.main(["growth", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and not out.exists()
