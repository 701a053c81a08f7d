"""Tests of configuration files and parameter metadata."""

import dataclasses
import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from pollenpde import Config, ConfigError, load_config
from pollenpde.app import cli
from pollenpde.core.parameters import describe, markdown_table
from pollenpde.runs.config import SECTIONS, dump_config

GUIDE = Path(__file__).parents[2] / "docs" / "guide.md"


def test_config_has_every_section():
    assert [field.name for field in dataclasses.fields(Config)] == list(SECTIONS)
    for section, cls in SECTIONS.items():
        assert type(getattr(Config(), section)) is cls


def test_dump_loads_back_unchanged(tmp_path):
    path = tmp_path / "defaults.toml"
    path.write_text(dump_config())
    assert load_config(path) == Config()
    changed = Config().updated({"actin.length": 60, "vesicles": {"diffusivity": 0.4}})
    path.write_text(dump_config(changed))
    loaded = load_config(path)
    assert loaded == changed
    assert loaded.actin.length == 60.0 and isinstance(loaded.actin.length, float)


def test_every_parameter_has_metadata():
    text = dump_config()
    data = tomllib.loads(text)
    assert set(data) == set(SECTIONS)
    for section, cls in SECTIONS.items():
        described = describe(cls)
        assert [item.name for item in described] == [f.name for f in dataclasses.fields(cls)]
        assert set(data[section]) == {item.name for item in described}
        for item in described:
            assert item.spec.doc and item.spec.source and item.spec.unit
    assert (
        "# Vesicle diffusivity D (none: the geometry's value, 0.25 in 2-D, 0.5 in 3-D; "
        "Stokes–Einstein in water: about 3 for r = 85 nm) [µm²/s] (a finite number in (0, 10])"
        in text
    )
    assert (
        "ρ = v_p / v_MF, tube speed over polymerisation speed [–] (a finite number in (0, 1])"
        in text
    )


def test_guide_tables_come_from_the_metadata():
    guide = GUIDE.read_text(encoding="utf-8")
    for section, cls in SECTIONS.items():
        assert markdown_table(section, cls) in guide, f"the guide's table of [{section}] is stale"


@pytest.mark.parametrize(
    "text, match",
    [
        ("[leaf]\nsize = 1\n", r"bad.toml: unknown section \[leaf\]"),
        ("[wall]\ncolour = 'green'\n", r"bad.toml: \[wall\] has no key 'colour'"),
        # a configuration written before the renames is told the new key
        ("[tip]\nwall = 'orthogonal'\n", r"\[tip\] key 'wall' is renamed: write shape_builder"),
        ("[tip]\nradius = 'held'\n", r"\[tip\] key 'radius' is renamed: write radius_mode"),
        (
            "[tip]\nfluidity = 'zone'\n",
            r"'fluidity' is renamed: write extensibility_law .*"
            r"fluidity_profile = 'zone'",
        ),
        ("[vesicles]\ndiffusivity = 'fast'\n", r"\[vesicles\] diffusivity must be of type float"),
        ("[actin]\nnum_x = 40.5\n", r"\[actin\] num_x must be of type int"),
        ("[actin]\nnum_x = true\n", r"\[actin\] num_x must be of type int"),
        (
            "[vesicles]\ndiffusivity = -0.1\n",
            r"\[vesicles\] diffusivity must be a finite number in \(0, 10\]",
        ),
        ("[wall]\nnu = 'cubic'\n", r"\[wall\] nu must be one of"),
        ("[actin]\ndt = 1.0\n", r"\[actin\] dt = 1.0 exceeds the explicit-Euler stability"),
        ("[actin]\nnum_x = 1000000000\n", r"\[actin\] the actin grid needs about .* GiB"),
        ("[actin]\nmu1 = 0.0\nmu2 = 0.0\n", None),  # no diffusion: no stability limit
        (
            "[fringe]\nspeed_ratio = 1.5\n",
            r"\[fringe\] speed_ratio must be a finite number in \(0, 1\]",
        ),
        ("wall = 3\n", r"'wall' must be a section"),
        ("[wall\n", "not valid TOML"),
    ],
)
def test_bad_configs(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    if match is None:
        load_config(path)
        return
    with pytest.raises(ConfigError, match=match):
        load_config(path)


def test_unreadable_config_files(tmp_path):
    with pytest.raises(ConfigError, match="no configuration file"):
        load_config(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="is a directory"):
        load_config(tmp_path)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"[wall]\nnu = '\xff\xfe'\n")
    with pytest.raises(ConfigError, match="is not UTF-8 text"):
        load_config(binary)


def _run(args, capsys):
    status = cli.main(args)
    return status, capsys.readouterr().err


@pytest.mark.parametrize(
    "job, text, match",
    [
        (
            "fringe",
            "[fringe]\ncapillary_length = 9.0\n",
            r"\[fringe\] capillary_length must be smaller",
        ),
        (
            "vesicles",
            "[vesicles]\nspacing = 1e-5\n",
            r"\[vesicles\] a vesicle grid of .* needs about",
        ),
        ("vesicles", "[vesicles]\nspacing = 3.0\n", r"\[vesicles\] spacing = 3.0 µm is too coarse"),
        ("reproduce", "[vesicles]\nspacing = 3.0\n", r"spacing = 3.0 µm is too coarse"),
        ("actin", "[actin]\nnum_x = 1000000000\n", r"GiB"),
    ],
)
def test_bad_config_stops_the_command_before_it_runs(tmp_path, capsys, job, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out"
    status, err = _run([job, "--config", str(path), "--out", str(out)], capsys)
    assert status == 2
    assert re.search(match, err) and str(path) in err and "Traceback" not in err
    assert not out.exists()  # refused before anything ran or was written


@pytest.mark.slow
def test_bad_config_files_exit_2_without_traceback(tmp_path):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe")
    for config in (tmp_path, binary, tmp_path / "missing.toml"):
        result = subprocess.run(
            [sys.executable, "-m", "pollenpde", "wall", "--config", str(config),
             "--out", str(tmp_path / "out")],
            capture_output=True, text=True,
        )  # fmt: skip
        assert result.returncode == 2, result.stderr
        assert "Traceback" not in result.stderr and str(config) in result.stderr


def test_bad_out_is_found_before_computing(tmp_path, capsys):
    existing = tmp_path / "file.txt"
    existing.write_text("x")
    status, err = _run(["wall", "--out", str(existing)], capsys)
    assert status == 2 and "is a file" in err
    status, err = _run(["wall", "--out", str(existing / "sub")], capsys)  # cannot be created
    assert status == 2 and "cannot write into --out" in err


def test_config_applies_to_a_command(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text("[fringe]\nlength = 4.0\ncapillary_length = 1.0\n")
    assert cli.main(["fringe", "--config", str(path), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["length"] == 4.0
    assert summary["definition"]["fringe"]["length"] == 4.0
    assert len(summary["fingerprint"]) == 16


def test_config_dump_command():
    result = subprocess.run(
        [sys.executable, "-m", "pollenpde", "config", "--dump"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert Config().updated(tomllib.loads(result.stdout)) == Config()
