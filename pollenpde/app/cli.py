"""The ``pollenpde`` command: one subcommand per job of :data:`pollenpde.app.registry.JOBS`.

Each job subcommand reads ``--config FILE`` (TOML, see :mod:`pollenpde.runs.config`)
and its own options into the job's run definition, claims ``--out`` (default
``./pollenpde-output/<job>/``) and runs. Exit status:

- 0: done;
- 1: the model failed (an unstable run, a supply that cannot meet the secretion);
- 2: bad input, found before anything is computed (configuration, ``--out``
  in use or not writable, a ``--resume`` of another run definition, a
  scheduler out of reach);
- 130: interrupted (Ctrl-C); the message says how to continue.

``pollenpde --help`` and ``pollenpde config --dump`` import no model (no numba,
dask or matplotlib); the jobs import theirs when they run.
"""

from __future__ import annotations

import argparse
import dataclasses
import shlex
import sys
import warnings
from pathlib import Path

from ..runs.config import ConfigError, dump_config, load_config
from .registry import JOBS

OUTPUT = Path("pollenpde-output")


def _add_job(commands, job) -> None:
    """The subcommand of one registered job."""
    sub = commands.add_parser(job.name, help=job.help)
    default = OUTPUT if job.name == "reproduce" else OUTPUT / job.name
    help_out = f"folder for figures and summary.json (default: ./{default}/)"
    sub.add_argument("--out", type=Path, default=default, help=help_out)
    sub.add_argument(
        "--config", type=Path, help="TOML file of parameters (pollenpde config --dump)"
    )
    if job.record is not None:
        sub.add_argument(job.record.flag, type=Path, metavar="RECORD", help=job.record.help)
    for option in job.options:
        optional = {} if option.const is None else {"nargs": "?", "const": option.const}
        sub.add_argument(option.flag, choices=option.choices, help=option.help,
                         type=option.kind, **optional)  # fmt: skip
    for data in job.inputs:
        sub.add_argument(data.flag, type=Path, metavar="FILE", help=data.help)
    if job.resumable:
        help_resume = "continue an interrupted time run from its storage file in --out"
        sub.add_argument("--resume", action="store_true", help=help_resume)
    sub.set_defaults(job=job)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pollenpde`` command."""
    parser = argparse.ArgumentParser(
        prog="pollenpde",
        description="Actin fringe, clear zone and vesicle flow in growing pollen tubes "
        "(Kroeger et al., Biophys. J. 2009).",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    for job in JOBS.values():
        _add_job(commands, job)

    sub = commands.add_parser(
        "replay", help="redraw the figures of a stored run, or write a movie, without recomputing"
    )
    sub.add_argument("file", type=Path, help="storage file of a run (actin.h5 or vesicles.h5)")
    sub.add_argument("--out", type=Path, default=OUTPUT / "replay",
                     help=f"folder for the figures (default: ./{OUTPUT / 'replay'}/)")  # fmt: skip
    sub.add_argument("--movie", type=Path, help="also write a movie (.gif)")
    sub.set_defaults(direct=_run_replay)

    sub = commands.add_parser(
        "sweep", help="a parameter sweep on Dask, gathered into one table (see pollenpde.app.sweep)"
    )
    sub.add_argument("spec", type=Path, help="sweep specification (TOML)")
    where = sub.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=2, help="workers of a local cluster")
    where.add_argument("--scheduler", help="address of an existing Dask scheduler")
    help_out = f"folder for the points, results.csv and plots (default: ./{OUTPUT / 'sweep'}/)"
    sub.add_argument("--out", type=Path, default=OUTPUT / "sweep", help=help_out)
    sub.add_argument(
        "--config", type=Path, help="base configuration (TOML); the spec's [base] wins"
    )
    sub.set_defaults(direct=_run_sweep)

    sub = commands.add_parser("config", help="print the configuration with units and sources")
    sub.add_argument("--dump", action="store_true", help="print all parameters as TOML")
    sub.add_argument("file", nargs="?", type=Path, help="a configuration to merge first")
    sub.set_defaults(direct=_run_config)
    return parser


def definition_of(args):
    """The run definition of a job's arguments: its configuration and options.

    Raises:
        ConfigError: for a bad configuration or a definition that is refused.
    """
    from ..runs.definitions import DEFINITIONS  # lazy: --help imports no model

    config = load_config(args.config)
    changes = {
        option.key: getattr(args, option.flag.lstrip("-").replace("-", "_"))
        for option in args.job.options
    }
    config = config.updated({key: value for key, value in changes.items() if value is not None})
    try:
        definition = DEFINITIONS[args.job.name].from_config(config)
    except ValueError as err:
        where = f"{args.config}: " if args.config else ""
        raise ConfigError(f"{where}{err}") from err
    for data, path in _input_files(args):
        try:
            value = data.read(path, definition)
            definition = dataclasses.replace(definition, **{data.field: value})
        except ValueError as err:
            raise ConfigError(str(err)) from err
    return definition


def _input_files(args) -> list:
    """(data input, path) of each data file given to a job (its record and options)."""
    inputs = args.job.inputs + ((args.job.record,) if args.job.record is not None else ())
    given = [(data, getattr(args, data.flag.lstrip("-").replace("-", "_"))) for data in inputs]
    return [(data, path) for data, path in given if path is not None]


def _check_inputs_outside(args) -> None:
    """Refuse an input file that the run would replace: one in ``--out`` that the earlier
    job there wrote (its summary, report, figures or storage files), such as the growth
    run's own ``summary.json`` given as ``--growth``.

    Raises:
        ConfigError: naming the input, the folder and what to do.
    """
    from .output import result_files  # lazy: --help imports no model

    out = args.out.resolve()
    written = {path.resolve() for path in result_files(args.out)} if args.out.is_dir() else set()
    for data, path in _input_files(args):
        if path.resolve().parent != out:
            continue
        if path.resolve() in written or path.suffix == ".h5" or path.name == "summary.json":
            raise ConfigError(
                f"{data.flag} {path} is in --out {args.out}, whose results this run "
                f"replaces: copy it elsewhere, or choose another --out"
            )


def _run_job(args) -> int:
    from ..runs.storage import check_folder_kind, claim_output  # lazy: --help imports no model
    from .jobs import execute  # lazy: --help imports no model

    definition = definition_of(args)
    _check_inputs_outside(args)
    check_folder_kind(args.out, sweep=False)
    with claim_output(args.out):
        try:
            execute(definition, args.out, getattr(args, "resume", False))
        except ConfigError as err:  # a key found bad once the model is built: name the file
            if args.config is None or str(err).startswith(f"{args.config}:"):
                raise
            raise ConfigError(f"{args.config}: {err}") from err
    return 0


def _check_movie(path: Path | None, out: Path) -> None:
    """Refuse a movie file that cannot be written, before anything is drawn (its folder
    may be --out, which the replay creates)."""
    from ..runs.storage import RunFileError  # lazy: --help imports no model

    if path is None:
        return
    if path.suffix.lower() != ".gif":
        raise RunFileError(f"--movie {path} must be a .gif file (no ffmpeg needed)")
    if not path.parent.is_dir() and path.parent.resolve() != out.resolve():
        raise RunFileError(f"--movie {path}: the folder {path.parent} does not exist")


def _run_replay(args) -> int:
    from ..runs.storage import claim_output  # lazy: --help imports no model
    from .jobs import run_replay  # lazy: --help imports no model

    _check_movie(args.movie, args.out)
    with claim_output(args.out):
        run_replay(args.file, args.out, args.movie).write(args.out)
    return 0


def _run_sweep(args) -> int:
    from ..runs.storage import check_folder_kind, claim_output  # lazy: --help imports no model
    from ..runs.sweep_spec import load_spec  # lazy: --help imports no model
    from .sweep import run_sweep  # lazy: --help imports no model

    spec = load_spec(args.spec, base=args.config)  # a bad one stops here (exit status 2)
    if args.workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {args.workers}")
    check_folder_kind(args.out, sweep=True)
    with claim_output(args.out):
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


def _continue_hint(args, argv) -> str:
    """How to continue an interrupted command: its --resume for a job with time runs, the
    same command for a sweep (its finished points are skipped), nothing otherwise."""
    if getattr(args, "direct", None) is _run_sweep:
        return "; the same command continues the sweep (finished points are skipped)"
    if getattr(args, "job", None) is None or not args.job.resumable:
        return ""
    words = list(sys.argv[1:] if argv is None else argv)
    if "--resume" not in words:
        words.append("--resume")
    return "; continue with: pollenpde " + shlex.join(words)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Print a warning as the command's own line, without the source location."""
    print(f"pollenpde: warning: {message}", file=sys.stderr if file is None else file)


def main(argv=None) -> int:
    """Run the ``pollenpde`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    run = getattr(args, "direct", _run_job)
    if run is not _run_config:
        import matplotlib

        matplotlib.use("Agg")
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return run(args)
    except KeyboardInterrupt:  # outside a time run, which stops at its next frame
        print(f"pollenpde: interrupted{_continue_hint(args, argv)}", file=sys.stderr)
        return 130
    except Exception as err:
        return _failure(err, args, argv)


def _failure(err: Exception, args, argv) -> int:
    """Print an error the command knows and return its exit status; re-raise any other
    (a bug, with its traceback)."""
    from ..numerics.health import UnstableRunError  # lazy: --help imports no model
    from ..numerics.time_run import RunInterrupted  # lazy: --help imports no model
    from ..physics.tip import TipNotConverged  # lazy: --help imports no model
    from ..runs.storage import RunFileError  # lazy: --help imports no model
    from .sweep import SweepInterrupted  # lazy: --help imports no model

    if isinstance(err, ConfigError | RunFileError):
        print(f"pollenpde: {err}", file=sys.stderr)
        return 2
    if isinstance(err, RunInterrupted):
        print(f"pollenpde: {err}, every frame up to it is stored in {args.out}"
              f"{_continue_hint(args, argv)}", file=sys.stderr)  # fmt: skip
        return 130
    if isinstance(err, SweepInterrupted):
        print(f"pollenpde: sweep {err}", file=sys.stderr)
        return 130
    if isinstance(err, UnstableRunError | TipNotConverged | ValueError):
        print(f"pollenpde: {err}", file=sys.stderr)
        return 1
    raise err


if __name__ == "__main__":
    sys.exit(main())
