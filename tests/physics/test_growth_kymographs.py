"""Kymographs whose assumptions used to go unchecked (issue 36): a dark tube on a bright
medium, time running backwards, a tip that leaves the field of view, a tube that stands
(pollenpde.runs.definitions.GrowthRun on synthetic records of 0.2 µm and 2 s)."""

import numpy as np
import pytest

from pollenpde.app import cli
from pollenpde.physics.growth import (
    ReversedRecordError,
    steady_path,
    swept_change,
    synthetic_kymograph,
)
from pollenpde.physics.growth.parameters import GrowthParameters
from pollenpde.runs.definitions import GrowthRun
from pollenpde.runs.records import KymographRecord

RATE = 3.0  # µm/min: 0.5 px a frame


def _analyse(data, contrast="auto"):
    growth = GrowthParameters(pixel_size=0.2, frame_interval=2.0, contrast=contrast)
    return GrowthRun(growth, KymographRecord(data, source="synthetic")).analyse()


BRIGHT = synthetic_kymograph(steady_path(300, 0.5), 200)
DARK = BRIGHT.max() + 100.0 - BRIGHT


@pytest.mark.parametrize(
    "data, dark",
    [(BRIGHT, False), (DARK, True), (DARK[:, ::-1], True), (BRIGHT[:, ::-1], False)],
    ids=["bright", "dark", "dark-flipped", "bright-flipped"],
)  # fmt: skip
def test_a_bright_or_dark_tube_grows_at_its_rate(data, dark):
    """A dark tube on a bright medium read −3.0 µm/min, the whole record one stop."""
    analysis = _analyse(data)
    assert analysis.kymograph.inverted is dark
    assert analysis.rate.mean == pytest.approx(RATE, rel=0.01)
    assert analysis.rate.stops == [] and analysis.rate.retractions == []


def test_time_running_backwards_is_refused_where_the_contrast_is_known():
    """Reversed in time, a bright tube is a dark one growing the other way: with the
    contrast given, the record is refused; found, it is read as the dark tube."""
    with pytest.raises(ReversedRecordError, match="is its time reversed"):
        _analyse(BRIGHT[::-1], contrast="bright")
    assert _analyse(BRIGHT, contrast="bright").rate.mean == pytest.approx(RATE, rel=0.01)
    assert swept_change(BRIGHT) > 0 > swept_change(BRIGHT[::-1])


def test_a_tip_that_leaves_the_field_ends_the_analysed_stretch():
    """The tip crosses the last of 120 pixels at frame 200: it read 1.98 µm/min (3.0) with
    an invented stop."""
    analysis = _analyse(synthetic_kymograph(steady_path(300, 0.5, start=20.0), 120))
    assert analysis.rate.mean == pytest.approx(RATE, rel=0.02)
    assert analysis.rate.stops == []
    assert 100 <= analysis.frames_cut <= 130
    assert analysis.kymograph.frames + analysis.frames_cut == 300


def test_a_standing_tube_is_one_stop():
    """Its stop was split into about 20 pieces (10 % of a median near 0)."""
    rate = _analyse(synthetic_kymograph(steady_path(300, 0.0, start=100.0), 200)).rate
    assert abs(rate.mean) < 0.15
    assert len(rate.stops) == 1 and rate.stops[0][1] - rate.stops[0][0] > 9.0


def test_the_command_says_how_it_read_the_record(tmp_path, capsys):
    record = tmp_path / "dark.txt"
    np.savetxt(record, DARK)
    out = tmp_path / "out"
    command = ["growth", str(record), "--pixel-size", "0.2", "--frame-interval", "2"]
    assert cli.main([*command, "--out", str(out)]) == 0
    assert "darker than its medium" in capsys.readouterr().err
    reversed_record = tmp_path / "reversed.txt"
    np.savetxt(reversed_record, BRIGHT[::-1])
    config = tmp_path / "bright.toml"
    config.write_text('[growth]\ncontrast = "bright"\n')
    command[1] = str(reversed_record)
    assert cli.main([*command, "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "is its time reversed" in err and "Traceback" not in err
