"""The ``pollenpde tip`` command: the self-consistent tip's summary, figures and exit status."""

import json

from pollenpde.app import cli

COARSE = "[vesicles]\nspacing = 0.4\n"

KEYS = (
    "radius", "growth_rate_per_min", "dome_length_over_radius", "apex_curvature_times_radius",
    "fixed_point_residual", "iterations", "distance_from_si_shape", "fusion_weighted_position",
    "convergence_history",
)  # fmt: skip


def test_tip_job_writes_its_summary_and_figures(tmp_path, capsys):
    config, out = tmp_path / "tip.toml", tmp_path / "out"
    config.write_text(COARSE)
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    values = summary
    assert all(key in values for key in KEYS)
    assert values["radius"] == 5.65
    assert values["fixed_point_residual"] < 1e-6
    assert values["iterations"] == len(values["convergence_history"])
    assert sorted(summary["figures"]) == [
        "tip_convergence.png", "tip_deposition.png", "tip_mechanics.png", "tip_outline.png",
    ]  # fmt: skip
    assert all((out / name).stat().st_size > 10_000 for name in summary["figures"])
    printed = capsys.readouterr().out
    assert "tip: transport solve 1: change of shape" in printed
    assert "growth_rate_per_min" in printed


def test_a_tip_that_does_not_exist_exits_1_with_the_reason(tmp_path, capsys):
    config, out = tmp_path / "tip.toml", tmp_path / "out"
    config.write_text(
        COARSE + '[tip]\nfusion_zone = "annulus"\nfusion_position = 12.0\nfusion_width = 0.5\n'
    )
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 1
    assert "pollenpde: no convex apex" in capsys.readouterr().err
    config.write_text(COARSE + "[tip]\nmax_iterations = 1\n")
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 1
    assert "did not converge in 1 transport solves" in capsys.readouterr().err
    config.write_text('[vesicles]\nmax_volume_fraction = "none"\n')
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 2
    assert "needs the crowded transport" in capsys.readouterr().err
