"""Any pollen tube's outline through the chain (issue 36): the tube's lengths follow its
radius ([vesicles] size_scaling), so outlines of 2–10 µm run at the defaults, and a tube
too deep for its modelled length is refused rather than hung."""

import dataclasses
import json
import time

import numpy as np
import pytest

from pollenpde import VesicleParameters, balance, build_vesicle_model, synthetic_contour
from pollenpde.app import cli
from pollenpde.physics.constants import PACKING_LIMIT
from pollenpde.physics.vesicles.parameters import SCALED_LENGTHS
from pollenpde.runs.measured import MeasuredContour

RADII = (2.0, 3.0, 4.0, 8.0, 10.0)


def _outline(folder, radius):
    r, z, _ = synthetic_contour("sine", radius=radius, num_points=200)
    path = folder / f"outline_{radius:g}.csv"
    path.write_text("r,z\n" + "".join(f"{a:.9f},{b:.9f}\n" for a, b in zip(r, z)))
    return path


@pytest.fixture(scope="module")
def outlines(tmp_path_factory):
    folder = tmp_path_factory.mktemp("outlines")
    return {radius: _outline(folder, radius) for radius in RADII}


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
@pytest.mark.parametrize("radius", RADII)
def test_an_outline_of_any_size_delivers_within_range_at_the_defaults(outlines, radius, geometry):
    """Measured at the defaults: delivered/secretion 8.5–12.1, φ_max ≤ 0.633 (below 0.64)
    from 2 to 10 µm. With lengths in µm a 2–4 µm outline's supply could not meet its
    secretion in the 2-D section (exit 1), and its 3-D tube was jammed."""
    shape = MeasuredContour.read(outlines[radius]).shape()
    model = build_vesicle_model(VesicleParameters(geometry=geometry), wall=shape)
    steady = model.steady_state()
    budget = balance(model, steady)
    ratio = budget["delivered"] / budget["secretion"]
    assert 3.0 <= ratio <= 30.0
    assert float(np.max(steady.data)) * model.params.vesicle_volume < PACKING_LIMIT
    assert model.geometry.shank_length == pytest.approx(40.0 * radius / 5.65)


def test_the_lengths_scale_with_the_radius_once():
    params = VesicleParameters(core_radius=2.0)
    small = params.at_radius(2.825)  # half the SI's tube
    for key in SCALED_LENGTHS:
        value = getattr(params, key)
        assert getattr(small, key) == (None if value is None else pytest.approx(value / 2))
    assert small.at_radius(1.0) == small  # (scaled once: size_scaling is then "none")
    assert params.at_radius(5.65) == dataclasses.replace(params, size_scaling="none")
    fixed = VesicleParameters(size_scaling="none")
    assert fixed.at_radius(2.0) == fixed


@pytest.mark.slow
@pytest.mark.parametrize("radius", RADII)
def test_reproduce_runs_on_outlines_of_any_size(outlines, tmp_path, radius):
    """The whole chain at the defaults, the tip held at the outline's radius and its fixed
    point found to 1e-6 a up to 8 µm (at 10 µm it stalls at 2–6·10⁻⁵ a, the map's jumps
    on its grid, and the report's closure row says so: docs/model.md)."""
    out = tmp_path / "out"
    assert cli.main(["reproduce", "--contour", str(outlines[radius]), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    vesicles = summary["vesicles"]
    assert 3.0 <= vesicles["delivered_over_secretion"] <= 30.0
    assert vesicles["max_volume_fraction"] < PACKING_LIMIT
    assert vesicles["length_scale"] == pytest.approx(radius / 5.65, rel=1e-3)
    if radius <= 8.0:
        tip = summary["tip"]
        assert tip["radius_mode"] == "held" and tip["radius"] == pytest.approx(radius, rel=1e-3)
        assert tip["fixed_point_residual"] < 1e-6
    assert "× a/5.65 µm" in (out / "report.md").read_text(encoding="utf-8")


@pytest.mark.slow
def test_a_twenty_micron_tube_runs_well_under_a_minute(tmp_path):
    """[wall] radius = 18.5 µm (the probe's): the computed flow hung and the prescribed
    field reported a 20 µm corridor. Its tube, in units of its radius, runs."""
    config, out = tmp_path / "big.toml", tmp_path / "out"
    config.write_text("[wall]\nradius = 18.5\n[vesicles]\ntime_run = false\n")
    clock = time.perf_counter()
    assert cli.main(["vesicles", "--config", str(config), "--out", str(out)]) == 0
    assert time.perf_counter() - clock < 45
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["length_scale"] == pytest.approx(18.5 / 5.65)
