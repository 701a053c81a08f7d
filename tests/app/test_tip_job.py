"""The ``pollenpde tip`` command: the self-consistent tip's summary, figures and exit status."""

import dataclasses
import json

import pytest

from pollenpde import TipRun, VesicleParameters, WallParameters
from pollenpde.app import cli
from pollenpde.physics.tip import TipParameters, convergence_advice

COARSE = "[vesicles]\nspacing = 0.4\n"

KEYS = (
    "radius", "growth_rate_per_min", "dome_length_over_radius", "apex_curvature_times_radius",
    "fixed_point_residual", "iterations", "distance_from_reference", "fusion_weighted_position",
    "convergence_history",
)  # fmt: skip


def test_tip_job_writes_its_summary_and_figures(tmp_path, capsys):
    config, out = tmp_path / "tip.toml", tmp_path / "out"
    config.write_text(COARSE)
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    values = summary
    assert all(key in values for key in KEYS)
    assert values["radius"] == pytest.approx(5.65, rel=0.1)  # predicted by the mechanics
    assert values["shape_builder"] == "mechanics" and values["wall_physical"]
    assert values["fixed_point_residual"] < 1e-6
    assert values["iterations"] == len(values["convergence_history"])
    assert sorted(summary["figures"]) == [
        "tip_convergence.png", "tip_deposition.png", "tip_outline.png", "tip_wall.png",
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
    err = capsys.readouterr().err  # (issue 36: it was told to lower the mixing)
    assert "did not converge in 1 transport solves" in err
    assert "one solve shows no trend: raise [tip] max_iterations" in err
    config.write_text(COARSE + '[tip]\nextensibility_law = "fresh"\nradius_mode = "held"\n')
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 1
    err = capsys.readouterr().err  # (issue 36: the guide's setting, with no advice)
    assert "set [tip] fusion_zone = 'apex' with fusion_width = 2 µm" in err
    config.write_text('[vesicles]\nmax_volume_fraction = "none"\n')
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 2
    assert "needs the crowded transport" in capsys.readouterr().err


@pytest.mark.parametrize(
    "text, message",
    [("band_width = 40.0\n", "[vesicles] band_width = 40.0 µm with fringe_distance"),
     ("[tip]\ntolerance = 1e-300\n", "[tip] tolerance must be a finite number in [1e-10, 0.1]"),
     ('[tip]\nfusion_zone = "annulus"\nfusion_position = 1000.0\n',
      "[tip] fusion_position = 1000 µm with fusion_width = 2 µm puts the annulus off the dome")],
)  # fmt: skip
def test_tip_inputs_that_cannot_work_exit_2_naming_the_key(tmp_path, capsys, text, message):
    """Issue 28: band_width = 40 stopped the loop with "lengthened the dome to 12.4 µm,
    beyond the modelled tube"; tolerance = 1e-300 ran into round-off; an annulus off the
    dome printed a numpy warning and "R(0) = 0, nan of the peak"."""
    config, out = tmp_path / "tip.toml", tmp_path / "out"
    config.write_text(COARSE + text)
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and "RuntimeWarning" not in err


def test_the_tip_fingerprints_only_what_the_tip_reads():
    """The tip runs the steady 3-D tube with the fusion law: a key it never reads changes
    neither its fingerprint nor the definition's differences; the definition keeps what
    it was given."""
    reference = TipRun(vesicles=VesicleParameters(spacing=0.4))
    other = TipRun(
        WallParameters(growth_rate_per_min=14.0),
        VesicleParameters(spacing=0.4, geometry="cartesian", scenario="arrest", t_end=100.0,
                          interval=10.0, time_stepping="explicit", secretion_profile="shoulder",
                          mean_fusion_rate_per_min=0.1),
        TipParameters(fusion_position=1.0),  # the dome zone does not read its position
    )  # fmt: skip
    assert other.fingerprint() == reference.fingerprint()
    assert other.differences(reference) == []
    read = other.read_dict()
    assert read["vesicles"]["geometry"] == "axisymmetric"
    assert read["vesicles"]["secretion"] == "fusion" and not read["vesicles"]["time_run"]
    assert read["wall"]["growth_rate_per_min"] == 7.0
    # what it was given, unchanged (TipRun(WallParameters(growth_rate_per_min=14)) kept 7.0)
    assert other.wall.growth_rate_per_min == 14.0 and other.vesicles.geometry == "cartesian"
    assert other.tip.fusion_position == 1.0
    assert TipRun.from_dict(other.to_dict()) == other
    apex = TipRun(vesicles=VesicleParameters(spacing=0.4), tip=TipParameters(fusion_zone="apex"))
    wider = dataclasses.replace(apex, tip=dataclasses.replace(apex.tip, fusion_width=3.0))
    assert wider.fingerprint() != apex.fingerprint()  # the apex reads its width
    # the mechanics read the width of the dome zone's fall; the orthogonal step reads
    # neither it nor the mechanics' keys
    for wall, same in (("mechanics", False), ("orthogonal", True)):
        run = TipRun(vesicles=VesicleParameters(spacing=0.4), tip=TipParameters(shape_builder=wall))
        changed = dataclasses.replace(
            run, tip=dataclasses.replace(run.tip, fusion_width=7.0, fluidity_width=3.0)
        )
        assert (changed.fingerprint() == run.fingerprint()) is same


def test_the_si_growth_rate_is_the_sis(tmp_path):
    config, out = tmp_path / "tip.toml", tmp_path / "out"
    config.write_text(COARSE + "[wall]\ngrowth_rate_per_min = 14.0\n")
    assert cli.main(["tip", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["growth_rate_si_per_min"] == 7.0  # not [wall]'s 14, which the tip never reads
    assert summary["definition"]["wall"]["growth_rate_per_min"] == 14.0  # (as given)
    assert summary["fingerprint"] == TipRun(vesicles=VesicleParameters(spacing=0.4)).fingerprint()
    assert summary["reference_dome"] == "the SI's dome ([wall] nu = 'sine')"


@pytest.mark.parametrize(
    "changes, mixing, advice",
    [([1e-2, 5e-3, 2.5e-3, 1.25e-3, 6.25e-4], 1.0, "still shrinking, by 0.5× a solve: raise [tip] "
      "max_iterations"),
     ([1e-2, 9e-3, 8e-3, 7e-3, 6e-3], 1e-6, "raise mixing (β = 1e-06"),
     ([3e-11, 2e-11, 4e-11, 2e-11, 3e-11], 1.0, "stalled at 3e-11 a, the round-off"),
     ([1e-2, 3e-2, 1e-2, 3e-2, 1e-2], 1.0, "does not shrink (it oscillates or grows): lower"),
     ([1e-2, 3e-2, 1e-2, 3e-2, 1e-2], 0.05, "does not shrink (it oscillates or grows): raise "
      "[tip] memory"),
     ([2.7e-5, 2.5e-6, 2.7e-5, 2.4e-6, 2.7e-5], 1.0, "does not shrink below 2.4e-06–2.7e-05 a: "
      "the map jumps there")],
)  # fmt: skip
def test_a_loop_that_runs_out_of_solves_is_told_what_helps(changes, mixing, advice):
    """Issue 28: tolerance = 1e-300 was told to raise max_iterations, mixing = 1e-6 to lower
    mixing."""
    assert advice in convergence_advice(changes, TipParameters(mixing=mixing))


@pytest.mark.slow
def test_a_measured_outline_holds_its_radius_unless_a_prediction_is_asked_for(tmp_path):
    """Issue 36: `tip --contour` of a 6.5 µm outline predicted 5.63 µm. Under radius =
    "auto" (the default) the outline's radius is held, w_Φ solved for it (wider than the
    SI tube's 4.11 µm); "predicted" asks the mechanics, whose tube is the SI-sized one."""
    from pollenpde import synthetic_contour

    r, z, _ = synthetic_contour("sine", radius=6.5, num_points=200)
    outline = tmp_path / "outline.csv"
    outline.write_text("r,z\n" + "".join(f"{a:.9f},{b:.9f}\n" for a, b in zip(r, z)))
    config = tmp_path / "tip.toml"
    results = {}
    for mode in ("auto", "predicted"):
        config.write_text(COARSE + f'[tip]\nradius_mode = "{mode}"\n')
        out = tmp_path / mode
        command = ["tip", "--config", str(config), "--contour", str(outline), "--out", str(out)]
        assert cli.main(command) == 0
        results[mode] = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    held, predicted = results["auto"], results["predicted"]
    assert held["radius_mode"] == "held" and predicted["radius_mode"] == "predicted"
    assert held["radius"] == pytest.approx(6.5, rel=1e-3)  # the outline's fitted radius
    assert held["fluidity_width"] == pytest.approx(4.67, rel=0.02)  # (measured: 4.665 µm)
    assert predicted["radius"] == pytest.approx(5.63, rel=0.02)
