"""The flow job (part 7) and the vesicle job on the computed flow, from the command line."""

import dataclasses
import json

import pytest

from pollenpde import synthetic_contour
from pollenpde.app import cli


def _flow(tmp_path, *options):
    out = tmp_path / "flow"
    return cli.main(["flow", *options, "--out", str(out)]), out


def test_flow_command_writes_the_calibrated_flow_and_its_figures(tmp_path):
    status, out = _flow(tmp_path, "--geometry", "axisymmetric")
    assert status == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["backward_speed_max"] == pytest.approx(3.0, rel=1e-9)
    assert summary["flow_corridor_width"] == pytest.approx(
        summary["developed_corridor_width"], rel=1e-3
    )
    rows = summary["observations"]
    assert rows["backward speed, calibrated (µm/s)"]["holds"]
    corridor = rows["backward corridor width (µm)"]  # (the fluid's: 6.05 µm measured)
    assert corridor["value"] == pytest.approx(summary["flow_corridor_width"], rel=1e-9)
    assert corridor["holds"] == (1.0 <= corridor["value"] <= 3.0)  # the vSTICS range
    assert summary["units"]["force_per_viscosity"].startswith("f₀/μ")
    for name in ("flow_streamlines.png", "flow_shank_profile.png"):
        assert (out / name).stat().st_size > 10_000


def test_flow_on_a_measured_outline_takes_its_radius(tmp_path):
    r, z, _ = synthetic_contour("sine", radius=6.5, num_points=200)
    source = tmp_path / "tip.csv"
    source.write_text("r,z\n" + "".join(f"{a},{b}\n" for a, b in zip(r, z, strict=True)))
    status, out = _flow(tmp_path, "--contour", str(source))
    assert status == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["core_radius"] == pytest.approx(3.25, rel=1e-3)  # a/2 of the outline


@pytest.mark.parametrize(
    "config, message",
    [
        ("[vesicles]\ncortex_width = 9.0\n", "cortex_width = 9.0 µm must be smaller"),
        ("[vesicles]\nbundles = 'core'\n", "bundles must be one of"),
        ("[vesicles]\nmesh_size = 0.0\n", "mesh_size must be"),
        ("[vesicles]\nmesh_size = 2.0\n", "mesh_size = 2.0 µm is too coarse"),
        ("[vesicles]\nmesh_size = 0.01\n", "triangles (mesh_size 0.01 µm)"),
    ],
)
def test_flow_refuses_bad_layouts_before_computing(tmp_path, capsys, config, message):
    path = tmp_path / "bad.toml"
    path.write_text(config)
    status, _ = _flow(tmp_path, "--config", str(path))
    assert status == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@pytest.mark.slow
def test_vesicle_job_rides_the_computed_flow(tmp_path):
    config = tmp_path / "quick.toml"
    config.write_text("[vesicles]\nspacing = 0.5\nt_end = 2000.0\n")
    out = tmp_path / "vesicles"
    command = ["vesicles", "--flow", "computed", "--config", str(config), "--out", str(out)]
    assert cli.main(command) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["flow"] == "computed"
    assert summary["backward_speed_max"] == pytest.approx(3.0, rel=0.05)
    assert summary["observations"]["motor speeds (µm/s)"]["value"] == pytest.approx(3.0)
    assert abs(summary["residual"]) < 1e-9 * summary["inflow"]


def test_the_flows_wall_moves_at_the_wall_sections_growth_rate(tmp_path):
    """[wall] growth_rate_per_min (which --growth sets) is the computed flow's v_g."""
    from pollenpde import FlowRun, VesicleRun
    from pollenpde.physics.wall import WallParameters

    wall = WallParameters(growth_rate_per_min=3.0)
    assert FlowRun(wall).make_flow().wall_speed == pytest.approx(0.05)
    run = VesicleRun(wall, dataclasses.replace(VesicleRun().vesicles, flow="computed"))
    assert run.make_model().flow.wall_speed == pytest.approx(0.05)
    assert run.make_model("arrest").flow.wall_speed == 0
