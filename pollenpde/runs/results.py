"""The results table of a sweep: one row per point, its claims, ``results.csv``.

:func:`result_row` flattens a point's summary into a row; :func:`claim_settings`
groups the claims of an actin sweep by setting, for the report's table and the
claims map; :func:`write_table` writes ``results.csv`` (and ``results.parquet``
where pyarrow is installed).
"""

from __future__ import annotations

import csv
from pathlib import Path


def result_row(index: int, point: dict, outcome: dict) -> dict:
    """One row of the results: the point, its status, a failure's message and short reason
    (:func:`~pollenpde.core.failures.failure_reason`), its fingerprint and numeric outputs
    (a flag as 1 or 0)."""
    row = {"point": index, "status": outcome["status"], "error": outcome["error"],
           "reason": outcome.get("reason", ""), "fingerprint": outcome["fingerprint"]}  # fmt: skip
    row.update(point)
    for key, value in outcome["values"].items():
        if isinstance(value, bool):
            row[key] = int(value)
        elif isinstance(value, (int, float)):
            row[key] = value
    claims = outcome["values"].get("claims", {})  # name → {value, target, holds}
    if claims:
        row["claims_held"] = sum(claim["holds"] for claim in claims.values())
        row.update({CLAIM_COLUMN + name: int(claim["holds"]) for name, claim in claims.items()})
    return row


#: The statuses of a point whose numbers are in its row (not failed or interrupted).
FINISHED = ("done", "skipped")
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
    done = [row for row in rows if row["status"] in FINISHED and "claims_held" in row]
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
