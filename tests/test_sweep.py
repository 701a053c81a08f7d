"""Tests of parameter sweeps on Dask and of the reproduction report."""

import csv
import json
import re

import pytest

from pollenpde import cli, sweep
from pollenpde.config import ConfigError
from pollenpde.report import claims_table, number
from pollenpde.sweep import load_spec

SPEC = """
job = "vesicles"

[base.vesicles]
spacing = 0.8
inflow_density = 20.0

[product.vesicles]
diffusivity = [0.1, 0.3, 0.4, 0.5]
"""


@pytest.mark.slow
def test_sweep_on_a_local_cluster(tmp_path):
    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    spec.write_text(SPEC)
    command = ["sweep", str(spec), "--workers", "2", "--out", str(out)]
    assert cli.main(command) == 1  # one point fails: D = 0.1 cannot supply the secretion
    with (out / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [row["status"] for row in rows] == ["failed", "done", "done", "done"]
    assert "prescribed secretion takes more vesicles" in rows[0]["error"]
    assert (out / "point-000" / "error.txt").is_file()
    diffusivities = [float(row["vesicles.diffusivity"]) for row in rows]
    assert diffusivities == [0.1, 0.3, 0.4, 0.5]
    for row in rows[1:]:
        summary = json.loads((out / f"point-{int(row['point']):03d}" / "summary.json").read_text())
        assert float(row["delivered"]) == pytest.approx(summary["delivered"])
    assert (out / "sweep_vesicles_diffusivity.png").stat().st_size > 10_000
    import pyarrow.parquet

    table = pyarrow.parquet.read_table(out / "results.parquet").to_pylist()
    assert [row["status"] for row in table] == [row["status"] for row in rows]
    assert table[1]["delivered"] == pytest.approx(float(rows[1]["delivered"]))
    finished = [(out / f"point-00{k}" / "summary.json").stat().st_mtime_ns for k in (1, 2, 3)]

    assert cli.main(command) == 1  # the rerun skips the finished points, reruns the failed one
    with (out / "results.csv").open() as stream:
        again = list(csv.DictReader(stream))
    assert [row["status"] for row in again] == ["failed", "skipped", "skipped", "skipped"]
    assert [
        (out / f"point-00{k}" / "summary.json").stat().st_mtime_ns for k in (1, 2, 3)
    ] == finished
    assert again[2]["delivered"] == rows[2]["delivered"]
    assert [row["fingerprint"] for row in again] == [row["fingerprint"] for row in rows]
    assert len({row["fingerprint"] for row in rows}) == 4

    spec.write_text(SPEC.replace("spacing = 0.8", "spacing = 0.6"))  # another [base]
    assert cli.main(command) == 1
    with (out / "results.csv").open() as stream:
        changed = list(csv.DictReader(stream))
    assert [row["status"] for row in changed] == ["failed", "done", "done", "done"]
    assert {row["fingerprint"] for row in changed}.isdisjoint(row["fingerprint"] for row in rows)
    assert all(changed[k]["delivered"] != rows[k]["delivered"] for k in (1, 2, 3))
    assert not (out / "point-000" / "summary.json").exists()  # a failure has no stale numbers

    config = tmp_path / "base.toml"
    config.write_text("[vesicles]\nsmoothing = 0.6\n")
    cli.main([*command, "--config", str(config)])  # another --config recomputes
    with (out / "results.csv").open() as stream:
        again = list(csv.DictReader(stream))
    assert [row["status"] for row in again][1:] == ["done"] * 3
    assert {row["fingerprint"] for row in again}.isdisjoint(row["fingerprint"] for row in changed)


@pytest.mark.slow
def test_sweep_on_an_existing_cluster(tmp_path):
    from distributed import LocalCluster

    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    spec.write_text('job = "wall"\n[product.wall]\nradius = [4.0, 6.0]\nnu = ["sine", "linear"]\n')
    with LocalCluster(n_workers=1, processes=True, dashboard_address=None) as cluster:
        command = ["sweep", str(spec), "--scheduler", cluster.scheduler_address, "--out", str(out)]
        assert cli.main(command) == 0
    with (out / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 4 and {row["status"] for row in rows} == {"done"}
    for row in rows:  # the dome scales with the radius squared
        assert float(row["radius"]) == float(row["wall.radius"])
    areas = {(float(r["wall.radius"]), r["wall.nu"]): float(r["dome_area"]) for r in rows}
    assert areas[(6.0, "sine")] / areas[(4.0, "sine")] == pytest.approx(2.25, rel=1e-9)


@pytest.mark.parametrize(
    "text, match",
    [
        ('job = "dance"\n[product.wall]\nradius = [1.0]\n', "job must be one of"),
        ('job = "wall"\n[product.wall]\ncolour = [1.0]\n', r"\[wall\] has no key 'colour'"),
        ('job = "wall"\n[product.leaf]\nsize = [1.0]\n', r"unknown section \[leaf\]"),
        ('job = "wall"\n[product.wall]\nradius = 3.0\n', "must be a non-empty list"),
        ('job = "wall"\n', "either"),
        ('job = "wall"\n[base.wall]\nradius = -1.0\n[product.wall]\nnu = ["sine"]\n', "radius"),
    ],
)
def test_bad_sweep_specs(tmp_path, text, match):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_spec(path)


def test_points_are_checked_and_converted_when_loaded(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text('job = "vesicles"\n[product.vesicles]\ndiffusivity = [1, 0.5]\n')
    spec = load_spec(path)
    assert [point["vesicles.diffusivity"] for point in spec.points] == [1.0, 0.5]
    assert all(isinstance(point["vesicles.diffusivity"], float) for point in spec.points)
    path.write_text('job = "vesicles"\n[product.vesicles]\ndiffusivity = [0.5, "fast"]\n')
    with pytest.raises(
        ConfigError, match=r"point 1 \[vesicles\] diffusivity must be of type float"
    ):
        load_spec(path)
    path.write_text('job = "vesicles"\n[product.vesicles]\nspacing = [0.4, 1e-5]\n')
    with pytest.raises(ConfigError, match=r"point 1 .*GiB"):
        load_spec(path)
    path.write_text(
        'job = "vesicles"\n[product.vesicles]\ngeometry = ["cartesian", "axisymmetric"]\n'
    )
    assert [d["vesicles"]["geometry"] for d in load_spec(path).definitions] == [
        "cartesian",
        "axisymmetric",
    ]


def test_unreachable_scheduler_exits_2(tmp_path, capsys):
    path = tmp_path / "spec.toml"
    path.write_text('job = "wall"\n[product.wall]\nradius = [4.0]\n')
    command = ["sweep", str(path), "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o")]
    assert cli.main(command) == 2
    err = capsys.readouterr().err
    assert "--scheduler tcp://127.0.0.1:9 cannot be reached" in err and "Traceback" not in err


def test_base_configuration_file(tmp_path):
    config, spec = tmp_path / "base.toml", tmp_path / "spec.toml"
    config.write_text("[vesicles]\nspacing = 0.5\nforward_speed = 0.6\n")
    spec.write_text(
        'job = "vesicles"\n[base.vesicles]\nspacing = 0.8\n'
        "[product.vesicles]\ndiffusivity = [0.2]\n"
    )
    loaded = load_spec(spec, base=config)
    assert loaded.base == {"vesicles": {"spacing": 0.8, "forward_speed": 0.6}}  # the spec wins
    config.write_text("[vesicles]\nspeed = 1.0\n")
    with pytest.raises(ConfigError, match="has no key 'speed'"):
        load_spec(spec, base=config)


def test_explicit_points(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(
        'job = "fringe"\n[[points]]\nfringe.length = 4.0\n'
        "[[points]]\nfringe.length = 6.0\nfringe.orientation = 'sigmoid'\n"
    )
    spec = load_spec(path)
    assert spec.points == [
        {"fringe.length": 4.0},
        {"fringe.length": 6.0, "fringe.orientation": "sigmoid"},
    ]
    assert spec.parameters == ["fringe.length", "fringe.orientation"]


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


def test_claims_are_counted_per_point_and_mapped(tmp_path):
    from pollenpde.plotting import save_claims_map

    claims = {"a": {"value": 1.0, "target": "≥ 1", "holds": True},
              "b": {"value": 0.0, "target": "≥ 1", "holds": False}}  # fmt: skip
    rows = []
    for index, (length, seed) in enumerate([(30.0, 1), (30.0, 2), (40.0, 1)]):
        outcome = {"status": "done", "error": "", "fingerprint": "f",
                   "values": {"fringe_time": 1.0, "claims": claims}}  # fmt: skip
        rows.append(sweep._row(index, {"actin.length": length, "actin.seed": seed}, outcome))
    assert rows[0]["claims_held"] == 1 and rows[0]["holds: a"] == 1 and rows[0]["holds: b"] == 0
    assert save_claims_map(tmp_path / "claims.png", rows) == "claims.png"
    assert (tmp_path / "claims.png").stat().st_size > 10_000
    table = claims_table(rows, by=("actin.length",))
    assert table[0].startswith("| length | points |")
    assert table[2:] == ["| 30 | 2 | 1.0 (1–1) | a |", "| 40 | 1 | 1.0 (1–1) | a |"]
