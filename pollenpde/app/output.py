"""What a job prints and writes: its table of numbers with units and ``summary.json``."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import shutil
import sys
import time
from pathlib import Path

from ..runs.definitions import RunDefinition
from ..runs.storage import RunFileError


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


#: Where a run keeps the results it replaces until its own are written (in --out).
PREVIOUS = ".pollenpde-previous"


def result_files(out: Path) -> list[Path]:
    """The files of the job whose results are in `out`: its ``summary.json``, the figures
    (and report) it lists; none if there is no summary."""
    summary = out / "summary.json"
    if not summary.is_file():
        return []
    try:
        listed = json.loads(summary.read_text(encoding="utf-8")).get("figures", [])
    except (ValueError, UnicodeDecodeError, AttributeError):
        listed = []
    names = [name for name in listed if isinstance(name, str) and Path(name).name == name]
    return [out / name for name in dict.fromkeys([*names, "report.md", summary.name])]


def _move(files: list[Path], into: Path) -> None:
    """Move `files` into the folder `into`; if one cannot be moved, those moved go back.

    Raises:
        RunFileError: naming the file that cannot be moved.
    """
    moved: list[tuple[Path, Path]] = []
    for path in files:
        if not path.exists():
            continue
        try:
            path.replace(into / path.name)
        except OSError as err:
            for source, target in reversed(moved):
                target.replace(source)
            raise RunFileError(
                f"cannot replace {path} ({err.strerror}): the earlier results in its folder "
                f"are left as they were; make it writable or choose another --out"
            ) from err
        moved.append((path, into / path.name))


def _restore(out: Path) -> None:
    """Put back the results set aside in ``PREVIOUS``, over what a failed run left."""
    stash = out / PREVIOUS
    for path in result_files(out):  # (the failed run's own, incomplete)
        path.unlink(missing_ok=True)
    for path in sorted(stash.iterdir()):
        path.replace(out / path.name)
    stash.rmdir()


def recover_interrupted(out: Path) -> None:
    """Settle what a run killed inside :func:`replacing_results` left in `out`: if it had
    written its summary, its results stand and the set-aside ones go; if not, the
    set-aside results are put back over its half-written files."""
    stash = out / PREVIOUS
    if not stash.is_dir():
        return
    if (out / "summary.json").is_file():
        shutil.rmtree(stash, ignore_errors=True)
    else:
        _restore(out)


@contextlib.contextmanager
def replacing_results(out: Path):
    """The block of a fresh run into `out`: the earlier job's results (:func:`result_files`)
    are set aside in ``PREVIOUS`` first, removed when the block ends and put back if it
    fails or is interrupted, so that no file in `out` outlives the run it describes and
    a run that does not finish loses nothing. A time run that fails or is interrupted
    after it has stored frames of its own (a storage file written in the block) has
    replaced the earlier run's storage, which those results described: they are removed,
    and its frames stay for ``--resume``.

    Raises:
        RunFileError: if an earlier result cannot be set aside (nothing is changed).
    """
    recover_interrupted(out)
    stash = out / PREVIOUS
    stash.mkdir()
    try:
        _move(result_files(out), stash)
    except RunFileError:
        stash.rmdir()
        raise
    started = time.time_ns()
    try:
        yield
    except BaseException:
        if any(path.stat().st_mtime_ns >= started for path in out.glob("*.h5")):
            shutil.rmtree(stash)  # (a time run's own frames, to resume: see the docstring)
        else:
            _restore(out)
        raise
    shutil.rmtree(stash, ignore_errors=True)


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
    try:
        path.write_text(text + "\n", encoding="utf-8")
    except OSError as err:
        raise RunFileError(f"cannot write {path}: {err.strerror}") from err
    return path


def _shown(value) -> str:
    """A table's cell of `value`."""
    return f"{value:.6g}" if isinstance(value, float) else "–" if value is None else str(value)


def print_table(title: str, values: dict, units: dict, file=None) -> None:
    """Print `values` as a two-column table with units; a dict of claims (name →
    {value, target, holds}) as their verdicts, another dict (a record's numbers) as its
    numbers and words, indented."""
    file = sys.stdout if file is None else file
    rows = [(key, _shown(value)) for key, value in values.items() if not isinstance(value, dict)]
    width = max(len(key) for key, _ in rows)
    print(title, file=file)
    for key, text in rows:
        print(f"  {key:<{width}}  {text:>14}  {units.get(key, '')}", file=file)
    for key, claims in values.items():  # name → {value, target, holds}
        if isinstance(claims, dict) and not all(isinstance(row, dict) for row in claims.values()):
            print(f"  {key}: {units.get(key, '')}", file=file)
            for name, value in claims.items():
                if not isinstance(value, list | dict):
                    print(f"    {name:<{width - 2}}  {_shown(value):>14}", file=file)
        elif isinstance(claims, dict):
            print(f"  {key}:", file=file)
            for name, row in claims.items():
                verdict = "holds" if row["holds"] else "does not hold"
                value = row["value"]
                shown = f"{value:>10.4g}" if isinstance(value, int | float) else f"{'–':>10}"
                print(f"    {name:<44} {shown}  target {row['target']}: {verdict}", file=file)
