"""Time to result: what a user waits for, against issue 21's goals.

Run as ``python benchmarks/time_to_result.py [--quick] [--sweep] [--tests]``. Each
command runs in a fresh process into a temporary folder, after one warm-up run of the
same command (so numba's disk cache is warm and the times are those of a second
run); the physics' own times are read from the run's ``summary.json``. It prints
one row per goal of the issue, with the measured value, its baseline where there
is one (measured in the same run) and the goal:

- ``pollenpde actin``: wall time over stepping time; beside it the import floor
  (``import pde, matplotlib.pyplot, h5py`` in a fresh process, best of three) with
  the wall time less that floor over the stepping, and the second of two actin jobs
  run in this process (no imports, kernels loaded) over its stepping;
- the compile time of a second actin run with other parameters (another grid);
- the vesicle time run at 0.2 µm (2-D and 3-D, implicit), its distance from the
  direct steady state, against the explicit run's stepping time;
- ``pollenpde reproduce``, warm (skipped with --quick);
- the 96-run actin claims sweep on 2 workers (only with --sweep: minutes);
- ``python -m pytest`` (only with --tests: minutes);
- one compiled explicit vesicle step per domain cell against a bare numpy
  five-point stencil per grid cell, on the same 0.2 µm grid;
- one frame of the default actin run's movie, drawing only what changes
  (blitting), against drawing each frame whole in the same reused artists (the
  movies before);
- the default vesicle job while two busy processes run, against idle.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from load import busy
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from vesicles import step_cost_per_cell

from pollenpde import ActinRun, NetworkTracker, VesicleParameters, build_vesicle_model, read_run
from pollenpde.app.jobs import execute
from pollenpde.presentation.views import actin_movie_views, movie_frames

ROOT = Path(__file__).parents[1]
EXPLICIT = 'time_stepping = "explicit"\n'
TUBE = 'geometry = "axisymmetric"\n'


def run(command: list[str], config: str = "") -> tuple[float, dict]:
    """(seconds, summary.json or {}) of the second of two runs of a ``pollenpde``
    command in fresh processes."""
    with tempfile.TemporaryDirectory() as where:
        folder = Path(where)
        full = [sys.executable, "-m", "pollenpde", *command, "--out", str(folder / "out")]
        if config:
            (folder / "config.toml").write_text(config)
            full += ["--config", str(folder / "config.toml")]
        elapsed = 0.0
        for _ in range(2):
            start = time.perf_counter()
            subprocess.run(full, check=True, capture_output=True)
            elapsed = time.perf_counter() - start
        summary = folder / "out" / "summary.json"
        return elapsed, json.loads(summary.read_text()) if summary.is_file() else {}


def in_process(definition) -> tuple[float, dict]:
    """(seconds, summary.json) of the second of two runs of a job in this process."""
    elapsed, summary = 0.0, {}
    for _ in range(2):
        with tempfile.TemporaryDirectory() as where:
            start = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):  # (the table is stdout)
                execute(definition, Path(where))
            elapsed = time.perf_counter() - start
            summary = json.loads((Path(where) / "summary.json").read_text())
    return elapsed, summary


def movie_frame_costs() -> tuple[float, float]:
    """(s, s) a frame of the default actin run's movie: drawing only what changes, and
    drawing each frame whole in the same reused artists."""
    with tempfile.TemporaryDirectory() as where:
        with contextlib.redirect_stdout(io.StringIO()):
            execute(ActinRun(), Path(where), draw=False)
        _, storage = read_run(Path(where) / "actin.h5")
        history = NetworkTracker()
        for t, field in storage.items():
            history.handle(field, t)
        views = actin_movie_views(storage, history)
        start = time.perf_counter()
        frames = sum(1 for _ in movie_frames(views, (14, 4)))
        blitted = (time.perf_counter() - start) / frames
        start = time.perf_counter()
        drawn_whole(views, (14, 4))
        return blitted, (time.perf_counter() - start) / frames


def drawn_whole(views, size) -> None:
    """Each view put into the first one's artists and the whole figure drawn."""
    fig = Figure(figsize=size, dpi=80, layout="constrained")
    canvas = FigureCanvasAgg(fig)
    reference = views[0].plot(fig=fig, action="none")
    for view in views:
        view._update_plot(reference)
        canvas.draw()
        np.array(canvas.buffer_rgba())
        fig.set_layout_engine(None)


def seconds_of(command: list[str], cwd: Path = ROOT) -> float:
    """Wall time of one run of `command` (s)."""
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, cwd=cwd)
    return time.perf_counter() - start


def rows(args) -> list[tuple]:
    """(what, value, unit, baseline label, baseline, goal) of each measurement."""
    found = []
    wall, actin = run(["actin"])
    stepping = actin["time_stepping"]
    found.append(("actin: wall time / stepping time", wall / stepping, "", f"{wall:.2f} s wall",
                  None, "≤ 3"))  # fmt: skip
    floor = min(seconds_of([sys.executable, "-c", "import pde, matplotlib.pyplot, h5py"])
                for _ in range(3))  # fmt: skip
    found.append(("  (wall − import floor) / stepping", (wall - floor) / stepping, "",
                  f"floor {floor:.2f} s", None, ""))  # fmt: skip
    inside, summary = in_process(ActinRun())
    found.append(("  in-process second run / stepping", inside / summary["time_stepping"], "",
                  f"{inside:.2f} s wall", None, ""))  # fmt: skip
    _, other = run(["actin"], "[actin]\nnum_x = 48\nnoise_mean = 0.05\n")
    found.append(("actin: compile time, other parameters", other["time_compilation"], "s", "",
                  None, "≤ 0.3 s"))  # fmt: skip
    for name, geometry in (("2-D", ""), ("3-D", TUBE)):
        _, implicit = run(["vesicles"], "[vesicles]\n" + geometry)
        _, explicit = run(["vesicles"], "[vesicles]\n" + geometry + EXPLICIT)
        found.append((f"vesicle time run, {name}, 0.2 µm", implicit["time_stepping"], "s",
                      "explicit", explicit["time_stepping"], "≤ 2 s"))  # fmt: skip
        found.append(("  its distance from the direct state", implicit["time_run_difference"],
                      "", "", None, "≤ 1e-4"))  # fmt: skip
    if not args.quick:
        found.append(("reproduce, warm", run(["reproduce"])[0], "s", "", None, "≤ 12 s"))
    if args.sweep:
        with tempfile.TemporaryDirectory() as where:
            command = [sys.executable, "-m", "pollenpde", "sweep", "examples/actin_claims.toml",
                       "--workers", "2", "--out", str(Path(where) / "sweep")]  # fmt: skip
            found.append(("actin claims sweep, 96 runs, 2 workers", seconds_of(command), "s",
                          "", None, "≤ 100 s"))  # fmt: skip
    if args.tests:
        tests = seconds_of([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"])
        found.append(("python -m pytest", tests, "s", "", None, "≤ 180 s"))
    compiled, bare = step_cost_per_cell(build_vesicle_model(VesicleParameters(time_run=False)))
    found.append(("compiled vesicle step (ns/cell)", compiled, "ns", "numpy stencil", bare,
                  "ratio ≤ 1"))  # fmt: skip
    blitted, whole = movie_frame_costs()
    found.append(("actin movie, one frame", blitted, "s", "drawn whole", whole, "ratio ≤ 1"))
    idle = run(["vesicles"])[0]
    load = [busy(600.0) for _ in range(2)]
    try:
        loaded = run(["vesicles"])[0]
    finally:
        for process in load:
            process.terminate()
    found.append(("vesicles job, 2 busy processes", loaded, "s", "idle", idle, ""))
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="skip reproduce")
    parser.add_argument("--sweep", action="store_true", help="time the 96-run claims sweep")
    parser.add_argument("--tests", action="store_true", help="time python -m pytest")
    args = parser.parse_args()
    print(f"| {'what':<40} | {'value':>9} | {'baseline':>22} | {'ratio':>6} | goal |")
    print(f"|{'-' * 42}|{'-' * 11}|{'-' * 24}|{'-' * 8}|------|")
    for what, value, unit, label, baseline, goal in rows(args):
        shown = f"{value:.3g} {unit}".strip()
        if baseline is None:
            print(f"| {what:<40} | {shown:>9} | {label:>22} | {'':>6} | {goal} |")
        else:
            base = f"{label} {baseline:.3g} {unit}".strip()
            print(f"| {what:<40} | {shown:>9} | {base:>22} | {value / baseline:6.2f} | {goal} |")


if __name__ == "__main__":
    main()
