"""The ``pollenpde`` command: one subcommand per part of the model.

Each subcommand runs a job of :mod:`pollenpde.jobs`, which writes its figures
(PNG) and a ``summary.json`` of its numbers into ``--out`` (default
``./pollenpde-output/<subcommand>/``) and prints a table of the key numbers
with their units. Every job reads its parameters from ``--config FILE``
(TOML, see :mod:`pollenpde.config`); a bad configuration stops it before
anything runs, with exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .config import ConfigError, dump_config, load_config
from .jobs import run_actin, run_fringe, run_replay, run_reproduce, run_vesicles, run_wall
from .trackers import UnstableRunError
from .vesicles import SCENARIOS


def _add_common(parser, name):
    """The options every job has: --out and --config."""
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("pollenpde-output")
        if name == "reproduce"
        else Path("pollenpde-output") / name,
        help="folder for figures and summary.json (default: ./pollenpde-output/"
        + ("" if name == "reproduce" else f"{name}/")
        + ")",
    )
    parser.add_argument(
        "--config", type=Path, help="TOML file of parameters (see `pollenpde config --dump`)"
    )


def _add_resume(parser):
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted time run from its storage file in --out",
    )


def _run_sweep(args) -> int:
    from .sweep import load_spec, run_sweep

    spec = load_spec(args.spec, base=args.config)  # a bad one stops here (exit status 2)
    if args.workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {args.workers}")
    rows = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler)
    failed = [row["point"] for row in rows if row["status"] == "failed"]
    print(f"{len(rows)} points, {len(failed)} failed; results in {args.out / 'results.csv'}")
    return 1 if failed else 0


def _run_config(args) -> int:
    if not args.dump:
        print("nothing to do: use `pollenpde config --dump`", file=sys.stderr)
        return 2
    print(dump_config(load_config(args.file)))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pollenpde`` command."""
    parser = argparse.ArgumentParser(
        prog="pollenpde",
        description="Actin fringe, clear zone and vesicle flow in growing pollen tubes "
        "(Kroeger et al., Biophys. J. 2009).",
    )
    commands = parser.add_subparsers(dest="command", required=True)

    sub = commands.add_parser("wall", help="cell-wall shape, stresses and deposition rate (part 1)")
    _add_common(sub, "wall")
    sub.set_defaults(run=lambda args, config: run_wall(config.wall, args.out).write(args.out))

    sub = commands.add_parser("fringe", help="fringe front with its capillary tail (part 3)")
    _add_common(sub, "fringe")
    sub.set_defaults(run=lambda args, config: run_fringe(config.fringe, args.out).write(args.out))

    sub = commands.add_parser(
        "actin", help="actin network and free filaments over (x, Θ) (part 2, SI Fig. 1)"
    )
    _add_common(sub, "actin")
    sub.set_defaults(
        run=lambda args, config: run_actin(config.actin, args.out, args.resume).write(args.out)
    )
    _add_resume(sub)

    sub = commands.add_parser(
        "vesicles", help="vesicle density and flux in the tube (part 4, main Fig. 4, SI Fig. 2)"
    )
    sub.add_argument("--scenario", choices=SCENARIOS, default="normal")
    sub.add_argument("--geometry", choices=("cartesian", "axisymmetric"), default="cartesian")
    _add_common(sub, "vesicles")
    sub.set_defaults(
        run=lambda args, config: run_vesicles(config, args.scenario, args.geometry, args.out).write(
            args.out
        )
    )

    sub = commands.add_parser(
        "replay", help="redraw the figures of a stored run, or write a movie, without recomputing"
    )
    sub.add_argument("file", type=Path, help="storage file of a run (actin.h5 or vesicles.h5)")
    _add_common(sub, "replay")
    sub.add_argument("--movie", type=Path, help="also write a movie (.gif)")
    sub.set_defaults(
        run=lambda args, config: run_replay(args.file, args.out, args.movie).write(args.out)
    )

    sub = commands.add_parser(
        "reproduce", help="the whole model: every figure, summary.json and report.md"
    )
    _add_common(sub, "reproduce")
    sub.add_argument(
        "--actin-orientation",
        action="store_true",
        help="feed the actin run's Θ̄(x) into the fringe front and the vesicle flow",
    )
    sub.set_defaults(
        run=lambda args, config: run_reproduce(
            config, args.out, args.actin_orientation, args.resume
        )
    )
    _add_resume(sub)

    sub = commands.add_parser(
        "sweep", help="a parameter sweep on Dask, gathered into one table (see pollenpde.sweep)"
    )
    sub.add_argument("spec", type=Path, help="sweep specification (TOML)")
    where = sub.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=2, help="workers of a local cluster")
    where.add_argument("--scheduler", help="address of an existing Dask scheduler")
    sub.add_argument(
        "--out",
        type=Path,
        default=Path("pollenpde-output") / "sweep",
        help="folder for the points, results.csv and plots (default: ./pollenpde-output/sweep/)",
    )
    sub.add_argument(
        "--config", type=Path, help="base configuration (TOML); the spec's [base] goes on top"
    )
    sub.set_defaults(direct=_run_sweep)

    sub = commands.add_parser("config", help="print the configuration with units and sources")
    sub.add_argument("--dump", action="store_true", help="print all parameters as TOML")
    sub.add_argument("file", nargs="?", type=Path, help="a configuration to merge first")
    sub.set_defaults(direct=_run_config)
    return parser


def main(argv=None) -> int:
    """Run the ``pollenpde`` command; returns the exit status."""
    import matplotlib

    matplotlib.use("Agg")
    args = build_parser().parse_args(argv)
    try:
        if hasattr(args, "direct"):
            return args.direct(args)
        config = load_config(args.config)
    except ConfigError as err:
        print(f"pollenpde: configuration error: {err}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        args.run(args, config)
    except (UnstableRunError, ValueError) as err:
        print(f"pollenpde: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
