"""Parameter sweeps on Dask: many runs of one job, gathered into one table.

A sweep specification (:mod:`pollenpde.runs.sweep_spec`) names the job, a base
configuration and the points; every point's complete run definition is built
and checked when it is read, so a bad value stops the sweep
before anything runs. The points run on a ``dask.distributed`` cluster: a
:class:`~distributed.LocalCluster` with N workers, or an existing cluster by
its scheduler address, whose workers need not share a disk with the client.
Each point runs in a temporary folder of its worker, and its files (summary,
figures, storage) come back to the client, which writes them into the
point's folder ``point-NNN/`` of the output folder (the folders of an earlier,
larger sweep beyond this one's points are removed). A point is skipped only
when that folder, on the client, holds a finished summary with the same job
and run-definition fingerprint, so a rerun continues a sweep, and a change of
``[base]``, ``--config`` or ``job`` recomputes every point it touches. A
failing point is recorded with its error (in ``error.txt`` and the table),
never with stale numbers, and does not stop the others. The results go into
``results.csv`` (and ``results.parquet`` where pyarrow is installed), with each
point's fingerprint, and one plot per swept parameter, each output against it.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import signal
import tempfile
import threading
import traceback
from pathlib import Path

from threadpoolctl import threadpool_limits

from ..core.failures import failure_reason
from ..presentation.sweep_maps import (
    plot_sweep,
    save_cargo_map,
    save_claims_map,
    save_regime_map,
    save_tip_map,
)
from ..runs.config import ConfigError
from ..runs.definitions import definition_from_dict
from ..runs.results import result_row, write_table
from ..runs.sweep_spec import SweepSpec
from .jobs import execute


def run_point(definition: dict, draw: bool = True) -> dict:
    """Run one point of a sweep in a temporary folder (on a Dask worker, one BLAS thread),
    with its figures if `draw`, and bring back what it wrote; never raises.

    The worker needs no disk that the client shares: the point's files come
    back in the outcome and the client writes them (:func:`store_point`).

    Returns:
        dict with ``status`` (``"done"`` or ``"failed"``), ``error`` (the message
        of a failure), ``fingerprint``, ``values`` (the summary) and ``files``
        (name → bytes: the summary, figures, storage, ``point.json`` and, for a
        failure, ``error.txt``).
    """
    import matplotlib

    matplotlib.use("Agg")

    run = definition_from_dict(definition)
    outcome = {"status": "done", "error": "", "reason": "", "fingerprint": run.fingerprint(),
               "values": {}}  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="pollenpde-point-") as where:
        folder = Path(where)
        (folder / "point.json").write_text(json.dumps(definition, indent=2) + "\n")
        try:
            # one BLAS thread per worker: the workers already fill the cores
            with threadpool_limits(limits=1, user_api="blas"):
                execute(run, folder, draw=draw)
            outcome["values"] = json.loads((folder / "summary.json").read_text())
        except Exception as err:  # a failing point is recorded, not raised
            (folder / "error.txt").write_text(traceback.format_exc())
            outcome.update(status="failed", error=f"{type(err).__name__}: {err}",
                           reason=failure_reason(err))  # fmt: skip
        outcome["files"] = {
            path.name: path.read_bytes() for path in sorted(folder.iterdir()) if path.is_file()
        }
    return outcome


def finished_point(folder: Path, fingerprint: str, draw: bool = False) -> dict | None:
    """The summary in `folder` if it is a finished run of `fingerprint` (with its figures,
    if `draw`: a point run without them is run again), else None."""
    summary = folder / "summary.json"
    if not summary.is_file() or (folder / "error.txt").is_file():
        return None
    try:
        values = json.loads(summary.read_text(encoding="utf-8"))
    except ValueError:
        return None
    if values.get("fingerprint") != fingerprint:
        return None
    if not draw:
        return values
    figures = values.get("figures")
    return values if figures and all((folder / name).is_file() for name in figures) else None


def store_point(folder: Path, files: dict[str, bytes]) -> None:
    """Replace the point's folder by the files that came back, ``summary.json`` last, so
    that an interruption never leaves a summary beside another run's files."""
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    for name in sorted(files, key=lambda name: name == "summary.json"):
        (folder / name).write_bytes(files[name])


class SweepInterrupted(Exception):
    """A sweep stopped by Ctrl-C; its finished points are in the results table (exit 130)."""


@contextlib.contextmanager
def _sigint_ignored():
    """Ignore SIGINT while the worker processes start, so that they inherit it: Ctrl-C
    then reaches this process alone, which stops the sweep in order."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


#: Seconds to wait for a --scheduler to answer (Dask retries until then).
CONNECT_SECONDS = 10


def _client(workers: int, scheduler: str | None):
    """(client, cluster or None): a local cluster of `workers`, or the scheduler's."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout=f"{CONNECT_SECONDS}s"), None
        except (OSError, TimeoutError) as err:
            raise ConfigError(f"--scheduler {scheduler} cannot be reached: {err}") from err
    with _sigint_ignored():
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
    return Client(cluster), cluster


def run_sweep(spec: SweepSpec, out: Path, workers: int = 2, scheduler: str | None = None):
    """Run all points of a sweep on Dask and gather the results.

    Args:
        spec: The sweep (from :func:`load_spec`).
        out: Output folder.
        workers: Number of worker processes of the local cluster.
        scheduler: Address of an existing Dask scheduler; then `workers` is unused.

    Returns:
        The rows of the results table (one dict per point).

    Raises:
        ConfigError: if the scheduler cannot be reached.
        SweepInterrupted: after Ctrl-C, once the table of the finished points
            is written (the other points have the status ``"interrupted"``).
    """
    out.mkdir(parents=True, exist_ok=True)
    folders = [out / f"point-{index:03d}" for index in range(len(spec.points))]
    _remove_stale_points(out, len(folders))
    fingerprints = [
        definition_from_dict(definition).fingerprint() for definition in spec.definitions
    ]
    outcomes: list = [None] * len(spec.points)
    for index, (folder, fingerprint) in enumerate(zip(folders, fingerprints)):
        values = finished_point(folder, fingerprint, spec.figures)  # the client's folder
        if values is not None:
            outcomes[index] = {"status": "skipped", "error": "", "fingerprint": fingerprint,
                               "values": values}  # fmt: skip
            _report(spec, outcomes, index)
    pending = [index for index, outcome in enumerate(outcomes) if outcome is None]
    interrupted = False
    if pending:
        try:
            _run_points(spec, pending, folders, outcomes, workers, scheduler)
        except KeyboardInterrupt:  # (at any moment: the table of what finished is written)
            interrupted = True
    rows = [
        result_row(index, point, outcome or _interrupted(fingerprint))
        for index, (point, fingerprint, outcome) in
        enumerate(zip(spec.points, fingerprints, outcomes))
    ]  # fmt: skip
    write_table(out, rows)
    plot_sweep(out, spec.parameters, rows)
    if any("peclet" in row for row in rows):
        save_regime_map(out / "sweep_regime_map.png", rows)
    if any("bound_fraction" in row for row in rows):
        save_cargo_map(out / "sweep_cargo_map.png", rows)
    if any("claims_held" in row for row in rows):
        save_claims_map(out / "sweep_claims.png", rows)
    if spec.job == "tip":
        save_tip_map(out / "sweep_tip_map.png", rows)
    if interrupted:
        finished = sum(outcome is not None for outcome in outcomes)
        raise SweepInterrupted(
            f"interrupted with {finished} of {len(rows)} points finished, which "
            f"{out / 'results.csv'} holds; the same command continues the sweep (finished "
            f"points are skipped)"
        )
    return rows


def _run_points(spec: SweepSpec, pending: list, folders: list, outcomes: list, workers: int,
                scheduler: str | None) -> None:  # fmt: skip
    """Run the `pending` points on Dask, storing each into its folder and its outcome into
    `outcomes` as it finishes; on Ctrl-C the unfinished ones are cancelled."""
    from distributed import as_completed

    client, cluster = _client(workers, scheduler)
    futures: dict = {}
    try:
        futures = {
            client.submit(run_point, spec.definitions[index], spec.figures, pure=False): index
            for index in pending
        }
        for future in as_completed(futures):
            index = futures[future]
            outcome = future.result()
            store_point(folders[index], outcome.pop("files"))
            outcomes[index] = outcome
            _report(spec, outcomes, index)
    except KeyboardInterrupt:
        client.cancel(list(futures))
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _remove_stale_points(out: Path, count: int) -> None:
    """Remove the folders ``point-NNN`` of an earlier, larger sweep into `out` (NNN ≥
    `count`): their summaries belong to no point of this sweep."""
    stale = sorted(
        folder for folder in out.glob("point-*")
        if folder.is_dir() and folder.name[6:].isdigit() and int(folder.name[6:]) >= count
    )  # fmt: skip
    for folder in stale:
        shutil.rmtree(folder)
    if stale:
        names = ", ".join(f"{folder.name}/" for folder in stale)
        print(f"removed {names}: points of an earlier sweep beyond this one's {count}")


def _interrupted(fingerprint: str) -> dict:
    """The outcome of a point that Ctrl-C stopped before it finished."""
    return {"status": "interrupted", "error": "", "fingerprint": fingerprint, "values": {}}


def _report(spec: SweepSpec, outcomes: list, index: int) -> None:
    """Print one point's status and how many points have finished."""
    finished = sum(outcome is not None for outcome in outcomes)
    status = outcomes[index]["status"]
    print(
        f"point {index:3d} {status:<8} ({finished}/{len(outcomes)}) {spec.points[index]}",
        flush=True,
    )  # a progress line: seen at once, also through a pipe
