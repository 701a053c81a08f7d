"""Time to result: what a user waits for, command by command (issue 21's table).

Run as ``python benchmarks/time_to_result.py [--quick]``. Each command runs in a
fresh process into a temporary folder, after one warm-up run of the same command
(so numba's disk cache is warm and the times are those of a second run). It
prints, for each command, its wall time, the baseline it is held against where
there is one (measured in the same run), and the ratio:

- ``pollenpde vesicles`` (implicit time run, the default) against
  ``--config time_stepping = "explicit"`` (the explicit path);
- the same in the 3-D tube;
- ``pollenpde tip``; ``pollenpde actin``; ``pollenpde reproduce`` (skipped with --quick);
- the default vesicle job while two busy processes run, against idle.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from load import busy

EXPLICIT = '[vesicles]\ntime_stepping = "explicit"\n'
TUBE = '[vesicles]\ngeometry = "axisymmetric"\n'


def wall_time(job: str, config: str = "") -> float:
    """Seconds of ``pollenpde JOB`` in a fresh process (the second of two runs)."""
    with tempfile.TemporaryDirectory() as where:
        folder = Path(where)
        command = [sys.executable, "-m", "pollenpde", job, "--out", str(folder / "out")]
        if config:
            (folder / "config.toml").write_text(config)
            command += ["--config", str(folder / "config.toml")]
        elapsed = 0.0
        for _ in range(2):
            start = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True)
            elapsed = time.perf_counter() - start
        return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="skip reproduce")
    args = parser.parse_args()
    rows = [
        ("vesicles, 2-D (implicit)", wall_time("vesicles"), "explicit",
         wall_time("vesicles", EXPLICIT)),
        ("vesicles, 3-D (implicit)", wall_time("vesicles", TUBE), "explicit",
         wall_time("vesicles", TUBE + 'time_stepping = "explicit"\n')),
        ("tip", wall_time("tip"), "", None),
        ("actin", wall_time("actin"), "", None),
    ]  # fmt: skip
    if not args.quick:
        rows.append(("reproduce", wall_time("reproduce"), "", None))
    idle = rows[0][1]
    load = [busy(600.0) for _ in range(2)]
    try:
        loaded = wall_time("vesicles")
    finally:
        for process in load:
            process.terminate()
    rows.append(("vesicles, 2-D, 2 busy processes", loaded, "idle", idle))
    print(f"{'command':<34} {'time (s)':>9} {'baseline':>10} {'(s)':>8} {'ratio':>6}")
    for name, seconds, label, baseline in rows:
        if baseline is None:
            print(f"{name:<34} {seconds:9.2f}")
        else:
            print(f"{name:<34} {seconds:9.2f} {label:>10} {baseline:8.2f} "
                  f"{seconds / baseline:6.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
