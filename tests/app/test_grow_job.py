"""Tests of the grow job: part 6's tip in time from the command line (part 8)."""

import json

import pytest

from pollenpde.app import cli

QUICK = "[vesicles]\nspacing = 0.4\n[dynamics]\nnodes = 40\nt_end = 600.0\ninterval = 50.0\n"


@pytest.mark.slow
def test_the_default_tip_grows_back_to_steady(tmp_path):
    """A pulse of exocytosis on the default tip relaxes (its spectrum says so: the rightmost
    eigenvalue real and negative), and the summary and the time course say so."""
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text(QUICK)
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["outcome"] == "steady" and not summary["oscillating"]
    assert summary["leading_eigenvalue_real"] == pytest.approx(-5.8e-3, rel=0.05)
    assert summary["leading_eigenvalue_imag"] == 0 and summary["period_s"] is None
    assert summary["mean_growth_rate_per_min"] == pytest.approx(1.26, rel=0.1)
    assert summary["definition"]["dynamics"]["nodes"] == 40
    assert (out / "grow_time_course.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "section, message",
    [("[dynamics]\nt_end = 0.0\n", "t_end must be"),
     ("[dynamics]\nrelaxation_time = -4.0\n", "relaxation_time must be"),
     ("[dynamics]\nperturbation_size = 1.5\n", "perturbation_size must be"),
     ("[dynamics]\nt_end = 30.0\ninterval = 50.0\n", "would record no frame"),
     ("[dynamics]\nperturbation = 'calcium-step'\n", "needs a regulator"),
     ("[dynamics]\nregulator = 'calcium-hardening'\n", "set [tip] extensibility_law = 'fresh'"),
     ("[tip]\nshape_builder = 'orthogonal'\n", "the grow job needs 'mechanics'")],
)  # fmt: skip
def test_bad_dynamics_exit_2_before_anything_runs(tmp_path, capsys, section, message):
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text("[vesicles]\nspacing = 0.4\n" + section)
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (out / "summary.json").exists()
