"""Tests of the ``pollenpde`` command."""

import json
import subprocess
import sys

import pytest

from pollenpde.app import cli


def test_wall_command(tmp_path, capsys):
    cli.main(["wall", "--out", str(tmp_path)])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["dome_area"] == pytest.approx(415, rel=0.02)
    assert summary["method_difference"] < 1e-6
    assert summary["deposition_balance_error"] < 1e-8
    assert summary["mean_fusion_rate"] == pytest.approx(3939 * 0.0026 / 415)
    assert summary["sigma_theta_equator"] == pytest.approx(summary["laplace_stress"])
    assert summary["units"]["dome_area"] == "µm²"
    for name in summary["figures"]:
        assert (tmp_path / name).stat().st_size > 10_000
    assert len(summary["figures"]) == 4
    table = capsys.readouterr().out
    assert "dome_area" in table and "µm²" in table


def test_fringe_command(tmp_path, capsys):
    cli.main(["fringe", "--out", str(tmp_path)])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["surface_tension"] == pytest.approx(3.7e-5, rel=0.01)
    assert summary["depth_sigmoid"] > summary["depth"] > 0
    assert 0 < summary["x_join"] < 1.5
    assert (tmp_path / "fringe_front.png").stat().st_size > 10_000
    assert "J/m²" in capsys.readouterr().out


@pytest.mark.parametrize("command", [[], ["wall"], ["fringe"], ["actin"], ["vesicles"], ["replay"]])
def test_help(command):
    result = subprocess.run(
        [sys.executable, "-m", "pollenpde", *command, "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "--out" in result.stdout or "wall" in result.stdout


def test_unknown_command_fails():
    result = subprocess.run(
        [sys.executable, "-m", "pollenpde", "leaf"], capture_output=True, text=True
    )
    assert result.returncode != 0
    assert "invalid choice" in result.stderr


@pytest.mark.parametrize(
    "words, source",
    [([], None), (["--actin-orientation"], "fitted"), (["--actin-orientation", "measured"],
                                                      "measured")],
)  # fmt: skip
def test_actin_orientation_option(words, source):
    """The flag alone feeds the fitted line (as the SI did); a value picks the source."""
    args = cli.build_parser().parse_args(["reproduce", *words])
    assert args.actin_orientation == source
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(["reproduce", "--actin-orientation", "guessed"])
