"""Parameter sweeps on Dask: many runs of one job, gathered into one table.

A sweep specification (:mod:`pollenpde.runs.sweep_spec`) names the job, a base
configuration and the points; every point's complete run definition is built
and checked when it is read, so a bad value stops the sweep
before anything runs. Each point runs in its own folder ``point-NNN/`` of
the output folder on a ``dask.distributed`` cluster: a
:class:`~distributed.LocalCluster` with N workers, or an existing cluster by
its scheduler address. A point is skipped only when its folder holds a
finished summary with the same job and run-definition fingerprint, so a
rerun continues a sweep, and a change of ``[base]``, ``--config`` or ``job``
recomputes every point it touches. A failing point is recorded with its error
(in ``error.txt`` and the table), never with stale numbers, and does not stop
the others. The results go into ``results.csv`` (and ``results.parquet``
where pyarrow is installed), with each point's fingerprint, and one plot per
swept parameter, each output against it.
"""

from __future__ import annotations

import contextlib
import json
import signal
import threading
import traceback
from pathlib import Path

from threadpoolctl import threadpool_limits

from ..presentation.sweep_maps import plot_sweep, save_claims_map, save_regime_map
from ..runs.config import ConfigError
from ..runs.definitions import definition_from_dict
from ..runs.results import result_row, write_table
from ..runs.sweep_spec import SweepSpec
from .jobs import JOBS


def run_point(definition: dict, where: str) -> dict:
    """Run one point of a sweep in `folder` (on a Dask worker, one BLAS thread); never raises.

    The point is skipped when the folder's ``summary.json`` is finished and
    carries the same fingerprint; otherwise any old summary is removed first,
    so a failure can never leave stale numbers behind.

    Returns:
        dict with ``status`` (``"done"``, ``"skipped"`` or ``"failed"``),
        ``error`` (the message of a failure), ``fingerprint`` and ``values``.
    """
    import matplotlib

    matplotlib.use("Agg")

    run = definition_from_dict(definition)
    fingerprint = run.fingerprint()
    folder = Path(where)
    folder.mkdir(parents=True, exist_ok=True)
    summary, error = folder / "summary.json", folder / "error.txt"
    outcome = {"status": "skipped", "error": "", "fingerprint": fingerprint, "values": {}}
    if summary.is_file() and not error.is_file():
        values = json.loads(summary.read_text())
        if values.get("fingerprint") == fingerprint:
            return dict(outcome, values=values)
    summary.unlink(missing_ok=True)
    error.unlink(missing_ok=True)
    (folder / "point.json").write_text(json.dumps(definition, indent=2) + "\n")
    try:
        # one BLAS thread per worker: the workers already fill the cores
        with threadpool_limits(limits=1, user_api="blas"):
            JOBS[run.job].execute(run, folder)
    except Exception as err:  # a failing point is recorded, not raised
        error.write_text(traceback.format_exc())
        return dict(outcome, status="failed", error=f"{type(err).__name__}: {err}")
    return dict(outcome, status="done", values=json.loads(summary.read_text()))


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


def _client(workers: int, scheduler: str | None):
    """(client, cluster or None): a local cluster of `workers`, or the scheduler's."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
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
    from distributed import as_completed

    out.mkdir(parents=True, exist_ok=True)
    folders = [str(out / f"point-{index:03d}") for index in range(len(spec.points))]
    client, cluster = _client(workers, scheduler)
    outcomes: list = [None] * len(spec.points)
    interrupted = False
    try:
        futures = {
            client.submit(run_point, definition, folder, pure=False): index
            for index, (definition, folder) in enumerate(zip(spec.definitions, folders))
        }
        try:
            for done, future in enumerate(as_completed(futures), start=1):
                index = futures[future]
                outcomes[index] = future.result()
                status = outcomes[index]["status"]
                print(f"point {index:3d} {status:<8} ({done}/{len(futures)}) {spec.points[index]}")
        except KeyboardInterrupt:
            interrupted = True
            client.cancel(list(futures))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    rows = [
        result_row(index, point, outcome or _interrupted(definition))
        for index, (point, definition, outcome) in
        enumerate(zip(spec.points, spec.definitions, outcomes))
    ]  # fmt: skip
    write_table(out, rows)
    plot_sweep(out, spec.parameters, rows)
    if any("peclet" in row for row in rows):
        save_regime_map(out / "sweep_regime_map.png", rows)
    if any("claims_held" in row for row in rows):
        save_claims_map(out / "sweep_claims.png", rows)
    if interrupted:
        finished = sum(outcome is not None for outcome in outcomes)
        raise SweepInterrupted(
            f"interrupted with {finished} of {len(rows)} points finished, which "
            f"{out / 'results.csv'} holds; the same command continues the sweep (finished "
            f"points are skipped)"
        )
    return rows


def _interrupted(definition: dict) -> dict:
    """The outcome of a point that Ctrl-C stopped before it finished."""
    fingerprint = definition_from_dict(definition).fingerprint()
    return {"status": "interrupted", "error": "", "fingerprint": fingerprint, "values": {}}
