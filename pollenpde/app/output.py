"""What a job prints and writes: its table of numbers with units and ``summary.json``."""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

from ..runs.definitions import RunDefinition


@dataclasses.dataclass
class JobResult:
    """What a job computed: its numbers with units and the figures it drew.

    Attributes:
        title: Heading of the printed table.
        values: The computed numbers (and a few labels), by name.
        units: Unit or meaning of each value, by name.
        figures: File names of the figures, in the job's output folder.
        data: Results for other jobs (not written).
    """

    title: str
    values: dict
    units: dict
    figures: list
    data: dict = dataclasses.field(default_factory=dict)

    def write(self, out: Path, definition: RunDefinition | None = None) -> JobResult:
        """Write ``summary.json`` (with the definition's fingerprint) and print the table."""
        write_summary(out, self.values, self.units, self.figures, definition)
        print_table(self.title, self.values, self.units)
        return self


def clear_results(out: Path) -> None:
    """Remove the results of an earlier job from `out`: its ``summary.json`` and the
    figures (and report) it lists, so that no file in `out` outlives the run it describes."""
    summary = out / "summary.json"
    if not summary.is_file():
        return
    try:
        listed = json.loads(summary.read_text(encoding="utf-8")).get("figures", [])
    except (ValueError, UnicodeDecodeError, AttributeError):
        listed = []
    names = [name for name in listed if isinstance(name, str) and Path(name).name == name]
    for name in [*names, "report.md", summary.name]:
        (out / name).unlink(missing_ok=True)


def _finite(value, key: str, undefined: dict):
    """`value` with every NaN or infinity replaced by None, its key noted in `undefined`."""
    if isinstance(value, float) and not math.isfinite(value):
        undefined[key] = f"not finite ({value})"
        return None
    if isinstance(value, dict):
        return {name: _finite(item, f"{key}.{name}" if key else name, undefined)
                for name, item in value.items()}  # fmt: skip
    if isinstance(value, list | tuple):
        return [_finite(item, f"{key}[{index}]", undefined) for index, item in enumerate(value)]
    return value


def write_summary(out: Path, values, units, figures, definition=None) -> Path:
    """Write ``summary.json`` with the values, their units, the figures and the definition.

    The file is strict JSON: a value that is not finite is written as null, and
    its key is listed under ``"undefined"`` with the reason.
    """
    undefined: dict = {}
    summary = _finite(dict(values, units=units, figures=figures), "", undefined)
    if undefined:
        summary["undefined"] = undefined
    if definition is not None:
        summary.update(fingerprint=definition.fingerprint(), definition=definition.to_dict())
    path = out / "summary.json"
    text = json.dumps(summary, indent=2, ensure_ascii=False, allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")
    return path


def print_table(title: str, values: dict, units: dict, file=None) -> None:
    """Print `values` as a two-column table with units."""
    file = sys.stdout if file is None else file
    rows = [
        (key, f"{value:.6g}" if isinstance(value, float) else "–" if value is None else str(value))
        for key, value in values.items()
        if not isinstance(value, dict)
    ]
    width = max(len(key) for key, _ in rows)
    print(title, file=file)
    for key, text in rows:
        print(f"  {key:<{width}}  {text:>14}  {units.get(key, '')}", file=file)
    for key, claims in values.items():  # name → {value, target, holds}
        if isinstance(claims, dict):
            print(f"  {key}:", file=file)
            for name, row in claims.items():
                verdict = "holds" if row["holds"] else "does not hold"
                value = row["value"]
                shown = f"{value:>10.4g}" if isinstance(value, int | float) else f"{'–':>10}"
                print(f"    {name:<44} {shown}  target {row['target']}: {verdict}", file=file)
