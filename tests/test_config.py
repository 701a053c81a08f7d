"""Tests of configuration files (issue: one job, configuration, sweeps)."""

import json
import subprocess
import sys
import tomllib

import pytest

from pollenpde import cli
from pollenpde.config import Config, ConfigError, dump_config, field_docs, load_config
from pollenpde.vesicles import VesicleParameters


def test_dump_loads_back_unchanged(tmp_path):
    path = tmp_path / "defaults.toml"
    path.write_text(dump_config())
    assert load_config(path) == Config()
    changed = Config().updated({"actin.length": 60, "vesicles": {"diffusivity": 0.4}})
    path.write_text(dump_config(changed))
    loaded = load_config(path)
    assert loaded == changed
    assert loaded.actin.length == 60.0 and isinstance(loaded.actin.length, float)


def test_dump_documents_every_key():
    text = dump_config()
    data = tomllib.loads(text)
    assert set(data) == {"wall", "fringe", "actin", "vesicles"}
    for section, cls in (("actin", type(Config().actin)), ("vesicles", VesicleParameters)):
        docs = field_docs(cls)
        assert set(docs) == set(data[section])  # every field has a comment
    assert "# Vesicle diffusivity D in µm²/s" in text
    assert "(SI: 0.5)" in text


@pytest.mark.parametrize(
    "text, match",
    [
        ("[leaf]\nsize = 1\n", r"unknown section \[leaf\]"),
        ("[wall]\ncolour = 'green'\n", r"\[wall\] has no key 'colour'"),
        ("[vesicles]\ndiffusivity = 'fast'\n", r"\[vesicles\] diffusivity must be of type float"),
        ("[actin]\nnum_x = 40.5\n", r"\[actin\] num_x must be of type int"),
        ("[actin]\nnum_x = true\n", r"\[actin\] num_x must be of type int"),
        ("[vesicles]\ndiffusivity = -0.1\n", r"\[vesicles\] diffusivity must be a finite number > 0"),
        ("[wall]\nnu = 'cubic'\n", r"\[wall\] nu must be one of"),
        ("[actin]\ndt = 1.0\n", r"\[actin\] dt = 1.0 exceeds the explicit-Euler stability"),
        ("wall = 3\n", r"'wall' must be a section"),
        ("[wall\n", "not valid TOML"),
    ],
)
def test_bad_configs(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_config(path)


def test_bad_config_stops_the_command_before_it_runs(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("[fringe]\ncapillary_length = 9.0\n")
    out = tmp_path / "out"
    assert cli.main(["fringe", "--config", str(path), "--out", str(out)]) == 2
    assert "[fringe] capillary_length must be smaller" in capsys.readouterr().err
    assert not out.exists()
    with pytest.raises(ConfigError, match="no configuration file"):
        load_config(tmp_path / "missing.toml")


def test_config_applies_to_a_command(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text("[fringe]\nlength = 4.0\ncapillary_length = 1.0\n")
    assert cli.main(["fringe", "--config", str(path), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["length"] == 4.0


def test_config_dump_command():
    result = subprocess.run(
        [sys.executable, "-m", "pollenpde", "config", "--dump"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert Config().updated(tomllib.loads(result.stdout)) == Config()
