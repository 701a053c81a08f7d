"""Parameter sweeps on Dask: many runs of one job, gathered into one table.

A sweep specification is a TOML file::

    job = "vesicles"              # any job of pollenpde.jobs.JOBS

    [base.vesicles]               # configuration applied to every point
    spacing = 0.8

    [product.vesicles]            # Cartesian product of these lists ...
    diffusivity = [0.1, 0.25, 0.5]

    # ... or an explicit list of points instead:
    # [[points]]
    # vesicles.diffusivity = 0.1

Every point is checked when the specification is read: its complete run
definition (:mod:`pollenpde.runs`) is built, so a bad value stops the sweep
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

import csv
import dataclasses
import itertools
import json
import math
import traceback
from pathlib import Path

from threadpoolctl import threadpool_limits

from .config import Config, ConfigError, read_toml


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep: the job, the base configuration and the points.

    Attributes:
        job: Which job each point runs.
        base: ``{section: {key: value}}`` applied to every point.
        points: One ``{"section.key": value}`` dict per point, with the values
            as the run definition holds them (an int given for a float is a float).
        definitions: The complete run definition of each point, as dicts.
    """

    job: str
    base: dict
    points: list
    definitions: list

    @property
    def parameters(self) -> list[str]:
        """The swept keys, ``section.key``, in order of appearance."""
        return list(dict.fromkeys(key for point in self.points for key in point))


def _flatten(table: dict, what: str) -> dict:
    """{"vesicles": {"diffusivity": x}} → {"vesicles.diffusivity": x}."""
    flat = {}
    for section, values in table.items():
        if not isinstance(values, dict):
            raise ConfigError(f"{what}: '{section}' must be a table of keys, got {values!r}")
        for key, value in values.items():
            flat[f"{section}.{key}"] = value
    return flat


def _points(data: dict, where: str) -> list[dict]:
    """The points of a specification's ``[product]`` or ``[[points]]``."""
    if ("product" in data) == ("points" in data):
        raise ConfigError(
            f"{where}give either [product.<section>] lists or [[points]], not both or none"
        )
    if "product" in data:
        product = _flatten(data["product"], f"{where}[product]")
        for key, values in product.items():
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{where}product value of {key} must be a non-empty list")
        return [dict(zip(product, combo)) for combo in itertools.product(*product.values())]
    return [_flatten(point, f"{where}[[points]]") for point in data["points"]]


def load_spec(path: str | Path, base: str | Path | None = None) -> SweepSpec:
    """Read and check a sweep specification (see the module docstring).

    Args:
        path: The specification (TOML).
        base: A configuration file applied to every point under the spec's
            own ``[base]`` tables (which win where both set a key).

    Raises:
        ConfigError: for an unknown job, section or key, a bad value at any
            point, a base configuration that does not load, or no points.
    """
    from .jobs import JOBS

    where = f"{path}: "
    data = read_toml(path, "sweep specification")
    unknown = set(data) - {"job", "base", "product", "points"}
    if unknown:
        raise ConfigError(
            f"{where}unknown entries {sorted(unknown)}; allowed: job, base, product, points"
        )
    job = data.get("job")
    if job not in JOBS:
        raise ConfigError(f"{where}job must be one of {', '.join(JOBS)}, got {job!r}")
    sections = read_toml(base, "configuration file") if base is not None else {}
    for section, values in data.get("base", {}).items():
        sections[section] = {**sections.get(section, {}), **values}
    config = Config().updated(sections, f"{where}[base] ")
    points = _points(data, where)
    if not points:
        raise ConfigError(f"{where}the sweep has no points")
    checked, definitions = [], []
    for index, point in enumerate(points):
        label = f"{where}point {index} "
        point_config = config.updated(point, label)
        try:
            definition = JOBS[job].definition.from_config(point_config)
        except ValueError as err:
            raise ConfigError(f"{label}{err}") from err
        checked.append({key: _value(point_config, key) for key in point})
        definitions.append(definition.to_dict())
    return SweepSpec(job, sections, checked, definitions)


def _value(config: Config, key: str):
    section, _, name = key.partition(".")
    return getattr(getattr(config, section), name)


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
    from .jobs import JOBS
    from .runs import definition_from_dict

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


def _client(workers: int, scheduler: str | None):
    """(client, cluster or None): a local cluster of `workers`, or the scheduler's."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as err:
            raise ConfigError(f"--scheduler {scheduler} cannot be reached: {err}") from err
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
    """
    from distributed import as_completed

    out.mkdir(parents=True, exist_ok=True)
    folders = [str(out / f"point-{index:03d}") for index in range(len(spec.points))]
    client, cluster = _client(workers, scheduler)
    try:
        futures = {
            client.submit(run_point, definition, folder, pure=False): index
            for index, (definition, folder) in enumerate(zip(spec.definitions, folders))
        }
        outcomes: list = [None] * len(futures)
        for done, future in enumerate(as_completed(futures), start=1):
            index = futures[future]
            outcomes[index] = future.result()
            status = outcomes[index]["status"]
            print(f"point {index:3d} {status:<8} ({done}/{len(futures)}) {spec.points[index]}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    rows = [_row(index, point, outcome) for index, (point, outcome) in
            enumerate(zip(spec.points, outcomes))]  # fmt: skip
    write_table(out, rows)
    plot_sweep(out, spec.parameters, rows)
    if any("peclet" in row for row in rows):
        from .plotting import save_regime_map

        save_regime_map(out / "sweep_regime_map.png", rows)
    if any("claims_held" in row for row in rows):
        from .plotting import save_claims_map

        save_claims_map(out / "sweep_claims.png", rows)
    return rows


def _row(index: int, point: dict, outcome: dict) -> dict:
    """One row of the results: the point, its status, fingerprint and numeric outputs."""
    row = {"point": index, "status": outcome["status"], "error": outcome["error"],
           "fingerprint": outcome["fingerprint"]}  # fmt: skip
    row.update(point)
    for key, value in outcome["values"].items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            row[key] = value
    claims = outcome["values"].get("claims", {})  # name → {value, target, holds}
    if claims:
        row["claims_held"] = sum(claim["holds"] for claim in claims.values())
        row.update({CLAIM_COLUMN + name: int(claim["holds"]) for name, claim in claims.items()})
    return row


#: Prefix of the columns that hold each claim's verdict (1 or 0) in a sweep's rows.
CLAIM_COLUMN = "holds: "
#: The value of a key that a sweep did not vary, in :func:`claim_settings`.
NOT_SWEPT = "as configured"


def value_order(value) -> tuple:
    """Sort key of a swept value: numbers by value, anything else after them by its text."""
    return (0, value, "") if isinstance(value, (int, float)) else (1, 0, str(value))


def value_label(value) -> str:
    """A swept value as tables and figures print it."""
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def claim_settings(rows: list[dict], by) -> tuple[list[str], list[tuple]]:
    """The claims of a sweep's finished points, grouped by their values of `by`.

    Args:
        rows: The sweep's rows (``results.csv``); points with ``claims_held``.
        by: The swept keys that make a setting; the points of one setting
            (other keys, e.g. the seeds) are pooled. A key the sweep did not
            vary reads :data:`NOT_SWEPT`.

    Returns:
        (the claim names, [(setting, claims held at each of its points, the
        claims that hold at every one of them)]), numbers in order of value.
    """
    done = [row for row in rows if row["status"] != "failed" and "claims_held" in row]
    columns = dict.fromkeys(key for row in done for key in row)
    names = [key[len(CLAIM_COLUMN) :] for key in columns if key.startswith(CLAIM_COLUMN)]
    groups: dict[tuple, list[dict]] = {}
    for row in done:
        groups.setdefault(tuple(row.get(key, NOT_SWEPT) for key in by), []).append(row)

    settings = []
    for setting in sorted(groups, key=lambda values: [value_order(v) for v in values]):
        cell = groups[setting]
        always = [name for name in names if all(row.get(CLAIM_COLUMN + name) == 1 for row in cell)]
        settings.append((setting, [row["claims_held"] for row in cell], always))
    return names, settings


def write_table(out: Path, rows: list[dict]) -> list[Path]:
    """Write ``results.csv`` (and ``results.parquet`` where pyarrow is installed)."""
    columns = list(dict.fromkeys(key for row in rows for key in row))
    path = out / "results.csv"
    with path.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    written = [path]
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        return written
    table = pyarrow.Table.from_pylist([{c: row.get(c) for c in columns} for row in rows])
    pyarrow.parquet.write_table(table, out / "results.parquet")
    return [*written, out / "results.parquet"]


def plot_sweep(out: Path, parameters: list[str], rows: list[dict]) -> list[Path]:
    """One figure per swept parameter: every numeric output against it (finished points)."""
    import matplotlib.pyplot as plt

    finished = [row for row in rows if row["status"] != "failed"]
    skip = {"point", "status", "error", "fingerprint", *parameters}
    outputs = [key for key in dict.fromkeys(k for row in finished for k in row) if key not in skip]
    paths = []
    for parameter in parameters:
        numeric = [row for row in finished if isinstance(row.get(parameter), (int, float))]
        if not numeric or not outputs:
            continue
        columns = min(5, len(outputs))
        lines = math.ceil(len(outputs) / columns)
        fig, axes = plt.subplots(
            lines, columns, figsize=(3 * columns, 2.4 * lines), layout="constrained", squeeze=False
        )
        order = sorted(numeric, key=lambda row: row[parameter])
        for ax, output in zip(axes.flat, outputs):
            pairs = [(row[parameter], row[output]) for row in order if output in row]
            ax.plot(*zip(*pairs), "o-", ms=4)
            ax.set_xlabel(parameter, fontsize="small")
            ax.set_title(output, fontsize="small")
            ax.tick_params(labelsize="x-small")
        for ax in list(axes.flat)[len(outputs) :]:
            ax.axis("off")
        path = out / f"sweep_{parameter.replace('.', '_')}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths
