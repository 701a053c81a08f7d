"""The examples run (shortened where they are long) and print what they promise."""

import runpy
from pathlib import Path

import pytest

from pollenpde.runs.sweep_spec import load_spec

EXAMPLES = Path(__file__).parents[1] / "examples"

#: Text replacements that shorten an example; each must match, so that an
#: edited example cannot silently stop being shortened.
SHORTER = {
    "actin_network.py": [("num_x=40, num_theta=30, dt=0.01, t_end=600.0",
                          "num_x=16, num_theta=18, dt=0.02, t_end=240.0")],
    "vesicle_flow.py": [("spacing=0.3", "spacing=0.6")],
    "growth_arrest.py": [("spacing=0.2", "spacing=0.6")],
    "tip_in_time.py": [("nodes=100", "nodes=40"),
                       ("gains, times = [1.0, 3.0, 10.0, 30.0], [7.0, 60.0, 200.0]",
                        "gains, times = [3.0, 10.0], [7.0, 200.0]")],
    "tip_pulsing.py": [("NODES = 100", "NODES = 40"),
                       ("widths, rates = [1.0, 1.5, 2.0], [0.04, 0.08, 0.16]",
                        "widths, rates = [1.5, 2.0], [0.08]"),
                       ("gains, times = [3.0, 5.0, 7.0, 10.0, 20.0], [1.0, 2.0, 4.0, 7.0, 11.0]",
                        "gains, times = [5.0, 10.0], [2.0, 7.0]"),
                       ("t_end=4000.0", "t_end=300.0")],
}  # fmt: skip


def test_every_example_is_listed():
    names = {path.name for path in EXAMPLES.glob("*.py")}
    assert set(SHORTER) <= names
    assert {"wall_shape.py", "fringe_front.py"} <= names


@pytest.mark.parametrize("name", sorted(path.name for path in EXAMPLES.glob("*.py")))
def test_example_runs(name, tmp_path, monkeypatch, capsys):
    source = (EXAMPLES / name).read_text(encoding="utf-8")
    for old, new in SHORTER.get(name, []):
        assert old in source, f"{name} no longer contains {old!r}"
        source = source.replace(old, new)
    script = tmp_path / name
    script.write_text(source, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(script), run_name="__main__")
    printed = capsys.readouterr().out
    assert printed.strip(), f"{name} printed nothing"
    pictures = list(tmp_path.glob("*.png"))
    assert pictures and all(picture.stat().st_size > 10_000 for picture in pictures)


@pytest.mark.parametrize("name", sorted(path.name for path in EXAMPLES.glob("*.toml")))
def test_example_sweeps_load(name):
    """Every sweep specification in examples/ is a valid sweep (its points are checked)."""
    spec = load_spec(EXAMPLES / name)
    assert spec.points and len(spec.definitions) == len(spec.points)
