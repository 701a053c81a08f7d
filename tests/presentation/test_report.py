"""Tests of the report and the claims map (pollenpde.presentation)."""

import json
import re

import pytest

from pollenpde.app import cli
from pollenpde.core.failures import failure_reason
from pollenpde.physics.tip import TipNotConverged
from pollenpde.physics.wall import NoTipError
from pollenpde.presentation.report import claims_table, number
from pollenpde.presentation.sweep_maps import (
    cargo_setting,
    save_cargo_map,
    save_claims_map,
    save_tip_map,
)
from pollenpde.runs.results import result_row


@pytest.mark.slow
def test_reproduce_report_matches_summary(tmp_path):
    config = tmp_path / "quick.toml"
    config.write_text("[actin]\nnum_x = 20\nnum_theta = 18\ndt = 0.02\n[vesicles]\nspacing = 0.5\n")
    assert cli.main(["reproduce", "--config", str(config), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    report = (tmp_path / "report.md").read_text()
    computed = {}
    for line in report.splitlines():
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        if len(cells) == 5 and cells[0] not in ("quantity", "---"):
            computed[cells[0]] = cells[1]
    expected = {
        "mean fusion rate R̄ (µm/min)": summary["wall"]["mean_fusion_rate"],
        "surface tension (J/m²)": summary["fringe"]["surface_tension"],
        "fringe time t_i (Δt)": summary["actin"]["fringe_step"],
        "eq. 22 slope × L/π": summary["actin"]["slope_over_pi_per_length"],
        "eq. 22 fit R²": summary["actin"]["r_squared"],
        "eq. 22 fit R², weighted by ∫N dΘ": summary["actin"]["weighted_r_squared"],
        "growth arrest: flux angle (rad)": summary["vesicles"]["arrest_flux_angle"],
        "growth arrest: density L2": summary["vesicles"]["arrest_density_l2"],
        "delivered flux / secretion": summary["vesicles"]["delivered_over_secretion"],
    }
    for quantity, value in expected.items():
        assert computed[quantity] == number(value), quantity
    claims = summary["actin"]["claims"]
    for name, row in claims.items():  # each statement's row: value, target, verdict
        verdict = "yes" if row["holds"] else "**no**"
        assert f"| {name} | {number(row['value'])} | {row['target']} | {verdict} |" in report
    for name in re.findall(r"!\[[^]]*\]\(([^)]+)\)", report):
        assert (tmp_path / name).stat().st_size > 10_000
    assert len(re.findall(r"!\[", report)) >= 10  # main Figs. 2A-C, 4, SI Figs. 1, 2
    # the observations scorecard, in both geometries, in the summary and the report
    assert "## Observations scorecard" in report
    assert set(summary["observations"]) == {"2-D section", "3-D tube"}
    for rows in summary["observations"].values():
        assert len(rows) == 12
        for claim, row in rows.items():
            assert set(row) == {"value", "target", "holds"}
            assert f"| {claim} | {row['target']} |" in report
    assert summary["vesicles"]["max_volume_fraction"] <= 0.64
    assert 0 < summary["vesicles"]["clear_zone_volume_fraction"] < 0.64
    # part 5, the self-consistent tip, with its rows against the SI's dome
    assert "## Part 5: the self-consistent tip against its reference dome" in report
    tip = summary["tip_observations"]
    assert tip["closure: a self-consistent tip exists"]["holds"]
    assert summary["tip"]["fixed_point_residual"] < 1e-6
    for name, row in tip.items():
        assert f"| {name} | {number(row['value'])} | {row['target']} |" in report


def test_claims_are_counted_per_point_and_mapped(tmp_path):
    claims = {"a": {"value": 1.0, "target": "≥ 1", "holds": True},
              "b": {"value": 0.0, "target": "≥ 1", "holds": False}}  # fmt: skip
    rows = []
    for index, (length, seed) in enumerate([(30.0, 1), (30.0, 2), (40.0, 1)]):
        outcome = {"status": "done", "error": "", "fingerprint": "f",
                   "values": {"fringe_time": 1.0, "claims": claims}}  # fmt: skip
        rows.append(result_row(index, {"actin.length": length, "actin.seed": seed}, outcome))
    assert rows[0]["claims_held"] == 1 and rows[0]["holds: a"] == 1 and rows[0]["holds: b"] == 0
    assert save_claims_map(tmp_path / "claims.png", rows) == "claims.png"
    assert (tmp_path / "claims.png").stat().st_size > 10_000
    table = claims_table(rows, by=("actin.length",))
    assert table[0].startswith("| length | points |")
    assert table[2:] == ["| 30 | 2 | 1.0 (1–1) | a |", "| 40 | 1 | 1.0 (1–1) | a |"]


def test_tip_map_draws_the_tips_and_counts_those_that_do_not_exist(tmp_path):
    values = {"apex_curvature_times_radius": 0.7, "apex_curvature_times_radius_reference": 1.27,
              "dome_length_over_radius": 0.6, "dome_length_over_radius_reference": 2.2,
              "growth_rate_per_min": 0.6}  # fmt: skip
    rows = []
    for index, (zone, error) in enumerate([
        ("dome", None), ("annulus", NoTipError("the dome outgrew the tube", "no closure")),
        ("apex", NoTipError("the transport is jammed on this dome", "jammed")),
        ("apex", TipNotConverged("the tip's fixed point did not converge in 40")),
    ]):  # fmt: skip
        outcome = {"status": "failed" if error else "done", "error": str(error or ""),
                   "reason": "" if error is None else failure_reason(error),
                   "fingerprint": "f", "values": {} if error else values}  # fmt: skip
        point = {"tip.fusion_zone": zone, "tip.fusion_width": 2.0,
                 "vesicles.fringe_distance": 5.0, "vesicles.backward_speed": 3.0}  # fmt: skip
        rows.append(result_row(index, point, outcome))
    assert [row["reason"] for row in rows[1:]] == ["no closure", "jammed", "did not converge"]
    assert save_tip_map(tmp_path / "tip.png", rows) == "tip.png"
    assert (tmp_path / "tip.png").stat().st_size > 10_000


def test_the_mechanical_tip_map_colours_by_the_fluidity_width(tmp_path):
    """A sweep of the mechanical tip: a, κ₀a, L99/a and v_g by zone, coloured by w_Φ (Φ ∝ R
    its own colour), marked by d_F, a wall that part 1 cannot build hollow."""
    from pollenpde.presentation.sweep_maps import MECHANICAL_TIP_OUTPUTS, _tip_legend_keys

    values = {"radius": 5.6, "radius_reference": 5.65, "apex_curvature_times_radius": 1.23,
              "apex_curvature_times_radius_reference": 1.27, "length_99_over_radius": 1.47,
              "length_99_over_radius_reference": 1.42, "growth_rate_per_min": 1.3}  # fmt: skip
    rows = []
    for index, (width, physical, error) in enumerate([
        (3.0, True, None), (4.1, False, None), (None, True, None),
        (4.1, True, NoTipError("the fusion zone still fuses at the cut", "zone at the cut")),
        (4.1, True, TipNotConverged("the shots left the tube", "shots failed")),
    ]):  # fmt: skip
        point = {"tip.fusion_zone": "dome", "vesicles.fringe_distance": 5.0}
        point |= {"tip.fluidity_width": width} if width else {"tip.fluidity_profile": "deposition"}
        outcome = {"status": "failed" if error else "done", "error": str(error),
                   "reason": failure_reason(error) if error else "", "fingerprint": "f",
                   "values": {} if error else values | {"wall_physical": physical}}  # fmt: skip
        rows.append(result_row(index, point, outcome))
    assert rows[1]["wall_physical"] == 0 and rows[0]["wall_physical"] == 1
    assert _tip_legend_keys(rows) == ("tip.fluidity_width", "vesicles.fringe_distance")
    assert [row["reason"] for row in rows[3:]] == ["zone at the cut", "shots failed"]
    assert "length_99_over_radius" in MECHANICAL_TIP_OUTPUTS
    assert save_tip_map(tmp_path / "tip.png", rows) == "tip.png"
    assert (tmp_path / "tip.png").stat().st_size > 10_000


def test_the_cargo_map_draws_each_layout_against_the_bound_share(tmp_path):
    """A bound-and-free sweep's rows: one line per (r_c, w_c), its defaults named (a key
    not swept as configured), a jammed tube hollow, a failed point counted; rows without a
    bound fraction are not drawn; k_on/k_off the runs' own (their summaries')."""
    rows = []
    for index, (on, core, jammed) in enumerate([(0.05, None, False), (5.0, None, False),
                                                (0.05, 1.0, False), (5.0, 1.0, True)]):  # fmt: skip
        values = {
            "cargo_corridor_width": 5.6 if core is None else 2.0,
            "jammed": jammed,
            "bound_fraction": on,
            "clear_zone_over_shank": 0.8,
            "apex_over_peak": 0.2,
            "binding_rate": on,
            "unbinding_rate": 0.5,
        }
        point = {"vesicles.binding_rate": on, "vesicles.core_radius": core,
                 "vesicles.cortex_width": None}  # fmt: skip
        outcome = {"status": "done", "error": "", "fingerprint": "f", "values": values}
        rows.append(result_row(index, point, outcome))
    rows.append(
        result_row(
            4,
            {"vesicles.binding_rate": 0.5},
            {"status": "failed", "error": "no steady state", "fingerprint": "f", "values": {}},
        )
    )
    assert cargo_setting(rows[0]) == "r_c = a/2, w_c = a − r_c"
    assert cargo_setting(rows[2]) == "r_c = 1, w_c = a − r_c" and rows[3]["jammed"] == 1
    assert cargo_setting({"vesicles.core_radius": 1.0}) == "r_c = 1, w_c = as configured"
    assert save_cargo_map(tmp_path / "cargo.png", rows) == "cargo.png"
    assert (tmp_path / "cargo.png").stat().st_size > 10_000


@pytest.mark.slow
def test_the_computed_chain_runs_at_the_defaults(tmp_path):
    """`reproduce --actin-orientation`: the fitted line of the actin run feeds the fringe and
    the vesicles, and the report sets that chain's scorecard beside eq. 22's."""
    assert cli.main(["reproduce", "--actin-orientation", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["orientation_source"] == "fitted"
    assert summary["fringe"]["orientation"] == "actin run (fitted)"
    assert set(summary["observations"]) == set(summary["observations_eq22"])
    report = (tmp_path / "report.md").read_text()
    assert "Fringe orientation used downstream: fitted." in report
    assert "Vesicles: the motors' prescribed field (part 4), one population; the vesicle" in report
    assert "(calibration: run; delivered = 10 × secretion)" in report
    assert "2-D section, fitted | holds | 2-D section, eq. 22 | holds" in report
    eq22 = summary["observations_eq22"]["2-D section"]["delivered / secretion"]["value"]
    assert eq22 == pytest.approx(10.0, rel=1e-3)  # eq. 22's flow is the calibrated one


@pytest.mark.slow
def test_the_chain_on_the_computed_flow_runs_at_the_defaults(tmp_path):
    """`reproduce --actin-orientation --flow computed` (issue 31): the actin run's fitted
    orientation sets the fringe's force, the force the flow, the flow moves the vesicles;
    calibrated to 3 µm/s backward. The supply is calibrated for each chain and geometry
    (issue 39): delivered = 10 × secretion to 5 % in the 3-D tube; the 2-D section's
    computed flow delivers at least 10.4 × (eq. 22) and 12.4 × (fitted) its secretion at
    any supply that feeds it, so there the nearest (docs/model.md, part 9)."""
    command = ["reproduce", "--actin-orientation", "--flow", "computed", "--out", str(tmp_path)]
    assert cli.main(command) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    vesicles = summary["vesicles"]
    assert summary["orientation_source"] == "fitted" and vesicles["flow"] == "computed"
    assert vesicles["backward_speed_max"] == pytest.approx(3.0, rel=0.05)
    assert vesicles["max_volume_fraction"] < 0.64
    for geometry in ("2-D section", "3-D tube"):
        for scorecard in ("observations", "observations_eq22"):
            rows = summary[scorecard][geometry]
            assert rows["backward corridor width (µm)"]["value"] > 0
            assert rows["apex depleted: apex / peak density in the dome"]["holds"]
            assert rows["motor speeds (µm/s)"]["holds"]
            assert rows["largest volume fraction"]["holds"]
        for scorecard, nearest in (("observations", 12.5), ("observations_eq22", 10.5)):
            ratio = summary[scorecard][geometry]["delivered / secretion"]["value"]
            if geometry == "3-D tube":
                assert ratio == pytest.approx(10, rel=0.05)
            else:
                assert 10 < ratio < nearest
    assert summary["tip"]["flow"] == "computed"


QUICK = "[actin]\nnum_x = 20\nnum_theta = 18\ndt = 0.02\nt_end = 200.0\n[vesicles]\nspacing = 0.5\n"


@pytest.mark.slow
def test_reproduce_with_a_contour_runs_every_part_on_the_measured_tip(tmp_path):
    """Issue 28: part 5 ran on the [wall] radius (5.65 µm) while parts 1–4 used the
    measured one, and the report explained the dome area by the default ν and radius."""
    from pollenpde import synthetic_contour

    r, z, _ = synthetic_contour("sine", radius=6.5, num_points=200)
    source = tmp_path / "tip.csv"
    source.write_text("r,z\n" + "".join(f"{a},{b}\n" for a, b in zip(r, z, strict=True)))
    config, out = tmp_path / "quick.toml", tmp_path / "out"
    config.write_text(QUICK)
    command = ["reproduce", "--config", str(config), "--contour", str(source), "--out", str(out)]
    assert cli.main(command) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["wall"]["radius"] == pytest.approx(6.5, rel=1e-4)
    # the mechanics predicts the tip's radius; it is set beside the measured one
    assert summary["tip"]["radius_reference"] == pytest.approx(summary["wall"]["radius"], rel=1e-12)
    assert summary["tip"]["reference_dome"] == "the measured outline (tip.csv)"
    report = (out / "report.md").read_text()
    assert "is the measured outline's (tip.csv, a = 6.5 µm)" in report
    assert "The default ν profile and tube radius" not in report


def test_reproduce_interrupted_between_its_parts_says_how_to_continue(tmp_path, monkeypatch,
                                                                      capsys):  # fmt: skip
    """A Ctrl-C after the actin part printed "interrupted" without the --resume that works."""
    from pollenpde.app import jobs

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(jobs, "run_fringe", interrupted)
    config, out = tmp_path / "quick.toml", tmp_path / "out"
    config.write_text(QUICK)
    command = ["reproduce", "--config", str(config), "--out", str(out)]
    assert cli.main(command) == 130
    err = capsys.readouterr().err
    assert f"continue with: pollenpde reproduce --config {config} --out {out} --resume" in err
    assert (out / "actin.h5").is_file()
