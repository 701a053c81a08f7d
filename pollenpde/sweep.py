"""Parameter sweeps on Dask: many runs of one job, gathered into one table.

A sweep specification is a TOML file::

    job = "vesicles"              # wall, fringe, actin or vesicles

    [base.vesicles]               # configuration applied to every point
    spacing = 0.8

    [product.vesicles]            # Cartesian product of these lists ...
    diffusivity = [0.1, 0.25, 0.5]

    # ... or an explicit list of points instead:
    # [[points]]
    # vesicles.diffusivity = 0.1

Every point runs in its own folder ``point-NNN/`` of the output folder (its
``point.json``, the job's figures and ``summary.json``) on a
``dask.distributed`` cluster: a :class:`~distributed.LocalCluster` with N
workers, or an existing cluster by its scheduler address. A point whose
folder already holds a summary of the same point is skipped, so rerunning a
sweep continues it. A failing point is recorded with its error (in
``error.txt`` and the table) and does not stop the others. The results go
into ``results.csv`` (and ``results.parquet`` where pyarrow is installed) and
one plot per swept parameter, each output against it.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import json
import math
import traceback
from pathlib import Path

from .config import SECTIONS, Config, ConfigError, read_toml

JOBS = ("wall", "fringe", "actin", "vesicles")


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep: the job, the base configuration and the points.

    Attributes:
        job: Which job each point runs.
        base: ``{section: {key: value}}`` applied to every point.
        points: One ``{"section.key": value}`` dict per point.
    """

    job: str
    base: dict
    points: list

    @property
    def parameters(self) -> list[str]:
        """The swept keys, ``section.key``, in order of appearance."""
        return list(dict.fromkeys(key for point in self.points for key in point))


def _flatten(table: dict) -> dict:
    """{"vesicles": {"diffusivity": x}} → {"vesicles.diffusivity": x}."""
    flat = {}
    for section, values in table.items():
        if not isinstance(values, dict):
            raise ConfigError(f"'{section}' must be a table of keys, got {values!r}")
        for key, value in values.items():
            flat[f"{section}.{key}"] = value
    return flat


def _check_keys(keys) -> None:
    """Raise ConfigError for a key that names no parameter."""
    for name in keys:
        section, _, key = name.partition(".")
        if section not in SECTIONS:
            raise ConfigError(f"unknown section [{section}]; allowed: {', '.join(SECTIONS)}")
        fields = [field.name for field in dataclasses.fields(SECTIONS[section])]
        if key not in fields:
            raise ConfigError(f"[{section}] has no key '{key}'; allowed: {', '.join(fields)}")


def load_spec(path: str | Path, base: str | Path | None = None) -> SweepSpec:
    """Read and check a sweep specification (see the module docstring).

    Args:
        path: The specification (TOML).
        base: A configuration file applied to every point under the spec's
            own ``[base]`` tables (which win where both set a key).

    Raises:
        ConfigError: for an unknown job, section or key, a base configuration
            that does not load, or no points.
    """
    data = read_toml(path, "sweep specification")
    unknown = set(data) - {"job", "base", "product", "points"}
    if unknown:
        raise ConfigError(f"unknown entries {sorted(unknown)}; allowed: job, base, product, points")
    job = data.get("job")
    if job not in JOBS:
        raise ConfigError(f"job must be one of {', '.join(JOBS)}, got {job!r}")
    sections = read_toml(base, "configuration file") if base is not None else {}
    for section, values in data.get("base", {}).items():
        sections[section] = {**sections.get(section, {}), **values}
    base = sections
    Config().updated(base)  # the base must load on its own
    if ("product" in data) == ("points" in data):
        raise ConfigError("give either [product.<section>] lists or [[points]], not both or none")
    if "product" in data:
        product = _flatten(data["product"])
        for key, values in product.items():
            if not isinstance(values, list) or not values:
                raise ConfigError(f"product value of {key} must be a non-empty list")
        points = [dict(zip(product, combo)) for combo in itertools.product(*product.values())]
    else:
        points = [_flatten(point) for point in data["points"]]
    if not points:
        raise ConfigError("the sweep has no points")
    _check_keys({key for point in points for key in point})
    return SweepSpec(job, base, points)


def run_point(job: str, base: dict, point: dict, folder: str) -> dict:
    """Run one point of a sweep in `folder` (on a Dask worker); never raises.

    Returns:
        dict with ``status`` (``"done"``, ``"skipped"`` or ``"failed"``),
        ``error`` (the message of a failure) and ``values`` (the job's numbers).
    """
    import matplotlib

    matplotlib.use("Agg")
    from . import jobs

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    record = folder / "point.json"
    summary = folder / "summary.json"
    if summary.is_file() and record.is_file() and json.loads(record.read_text()) == point:
        return {"status": "skipped", "error": "", "values": json.loads(summary.read_text())}
    record.write_text(json.dumps(point))
    (folder / "error.txt").unlink(missing_ok=True)
    try:
        config = Config().updated(base).updated(point)
        if job == "wall":
            result = jobs.run_wall(config.wall, folder)
        elif job == "fringe":
            result = jobs.run_fringe(config.fringe, folder)
        elif job == "actin":
            result = jobs.run_actin(config.actin, folder)
        else:
            result = jobs.run_vesicles(config, "normal", "cartesian", folder)
        result.write(folder)
    except Exception as err:  # a failing point is recorded, not raised
        (folder / "error.txt").write_text(traceback.format_exc())
        return {"status": "failed", "error": f"{type(err).__name__}: {err}", "values": {}}
    return {"status": "done", "error": "", "values": json.loads(summary.read_text())}


def run_sweep(spec: SweepSpec, out: Path, workers: int = 2, scheduler: str | None = None):
    """Run all points of a sweep on Dask and gather the results.

    Args:
        spec: The sweep (from :func:`load_spec`).
        out: Output folder.
        workers: Number of worker processes of the local cluster.
        scheduler: Address of an existing Dask scheduler; then `workers` is unused.

    Returns:
        The rows of the results table (one dict per point).
    """
    from distributed import Client, LocalCluster, as_completed

    out.mkdir(parents=True, exist_ok=True)
    folders = [str(out / f"point-{index:03d}") for index in range(len(spec.points))]
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    else:
        cluster, client = None, Client(scheduler)
    try:
        futures = {
            client.submit(run_point, spec.job, spec.base, point, folder, pure=False): index
            for index, (point, folder) in enumerate(zip(spec.points, folders))
        }
        outcomes = [None] * len(futures)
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
    return rows


def _row(index: int, point: dict, outcome: dict) -> dict:
    """One row of the results: the point, its status and its numeric outputs."""
    row = {"point": index, "status": outcome["status"], "error": outcome["error"]}
    row.update(point)
    for key, value in outcome["values"].items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            row[key] = value
    return row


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
    return written + [out / "results.parquet"]


def plot_sweep(out: Path, parameters: list[str], rows: list[dict]) -> list[Path]:
    """One figure per swept parameter: every numeric output against it (finished points)."""
    import matplotlib.pyplot as plt

    finished = [row for row in rows if row["status"] != "failed"]
    skip = {"point", "status", "error", *parameters}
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
