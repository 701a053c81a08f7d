"""A lab's growth records read from their files: kymographs as text matrices or TIFF
images (:class:`KymographRecord`), checked before anything is computed."""

from __future__ import annotations

import dataclasses
import hashlib
import re
from pathlib import Path

import numpy as np

from ..physics.growth.path import advance_along_path

#: The fewest frames (and pixels) a kymograph may have.
MIN_FRAMES = 2


def digest(*arrays: np.ndarray) -> str:
    """The sha256 of arrays' shapes and bytes (as float64), in hex: what a record's
    fingerprint holds in place of its numbers."""
    hasher = hashlib.sha256()
    for array in arrays:
        data = np.ascontiguousarray(array, dtype=np.float64)
        hasher.update(repr(data.shape).encode())
        hasher.update(data.tobytes())
    return hasher.hexdigest()


class RecordData:
    """A record held by its numbers: its run definition's dict, and so its fingerprint
    and ``summary.json``, carry its source, size and digest, not the numbers."""

    source: str
    sha256: str

    def to_dict(self) -> dict:
        """The record as a run definition holds it (it cannot be rebuilt from it)."""
        return {"source": self.source, "size": self.size, "sha256": self.sha256}

    @property
    def size(self) -> list:
        raise NotImplementedError


@dataclasses.dataclass(frozen=True)
class KymographRecord(RecordData):
    """A kymograph as read: intensities of shape (rows, columns), not yet oriented.

    Attributes:
        intensity: The rows of intensities (compared, and fingerprinted, by `sha256`).
        source: The file's name.
        column_step, row_step: The steps between columns and between rows as the file
            says, (value, "µm" or "s") (an ImageJ TIFF's calibration; None: it does not).
        sha256: The digest of the intensities (set from them).
    """

    intensity: np.ndarray = dataclasses.field(compare=False, repr=False)
    source: str = "record"
    column_step: tuple[float, str] | None = None
    row_step: tuple[float, str] | None = None
    sha256: str = dataclasses.field(default="", init=False)

    def __post_init__(self):
        data = np.array(self.intensity, dtype=float)
        if data.ndim != 2 or min(data.shape) < MIN_FRAMES:
            raise ValueError(
                f"{self.source}: a kymograph needs at least {MIN_FRAMES} rows and columns, "
                f"got shape {data.shape}"
            )
        if not np.all(np.isfinite(data)):
            raise ValueError(f"{self.source}: the kymograph has a cell that is not finite")
        data.setflags(write=False)
        object.__setattr__(self, "intensity", data)
        object.__setattr__(self, "sha256", digest(data))

    @property
    def array(self) -> np.ndarray:
        """The intensities, (rows, columns)."""
        return self.intensity

    @property
    def size(self) -> list:
        """[rows, columns]."""
        return list(self.intensity.shape)

    def to_dict(self) -> dict:
        """:meth:`RecordData.to_dict` with the file's own calibration."""
        return {**super().to_dict(), "column_step": self.column_step,
                "row_step": self.row_step}  # fmt: skip

    def step(self, along: str, unit: str) -> float | None:
        """The file's step between its `along` (``"rows"`` or ``"columns"``) in `unit`
        (``"µm"`` or ``"s"``), or None where it says none in that unit."""
        step = self.row_step if along == "rows" else self.column_step
        return step[0] if step is not None and step[1] == unit else None

    @classmethod
    def read(cls, path) -> KymographRecord:
        """A kymograph file: a TIFF image (``.tif``, ``.tiff``) or a text matrix (cells
        separated by tabs or spaces, lines ended by LF, CRLF or CR).

        Raises:
            ValueError: naming the file and what is wrong (ragged rows, a cell that is
                not a number, a single frame, an image that is not 2-D).

        An ImageJ TIFF's calibration is read (:func:`_read_tiff`).
        """
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"{path}: no such record")
        if path.suffix.lower() in (".tif", ".tiff"):
            data, calibration = _read_tiff(path)
            return cls(data, source=path.name, **calibration)
        return cls(read_matrix(path), source=path.name)


#: Files that are not text records, by their first bytes: what they are, what to do.
NOT_TEXT = {
    b"II*\x00": "a TIFF image: name it .tif or .tiff",
    b"MM\x00*": "a TIFF image: name it .tif or .tiff",
    b"Iout": "an ImageJ outline (.roi): give it as --contour",
    b"PK\x03\x04": "a zip archive (an ImageJ RoiSet.zip?): give an outline as --contour",
}


def _lines(path: Path) -> list[str]:
    """The lines of a text record, whatever ends them (LF, CRLF or CR), read as UTF-8
    (a byte-order mark dropped) or as UTF-16 where its byte-order mark says so.

    Raises:
        ValueError: for a file that is not text (an image, an outline, binary bytes).
    """
    return _text(path.read_bytes(), path.name).splitlines()


def _text(data: bytes, name: str) -> str:
    """The bytes of a text record (or its first ones) as text (:func:`_lines`).

    Raises:
        ValueError: for bytes that are not text.
    """
    for magic, what in NOT_TEXT.items():
        if data.startswith(magic):
            raise ValueError(f"{name}: not a text record but {what}")
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        return data.decode("utf-16", errors="replace")
    if b"\x00" in data[:4096]:
        raise ValueError(f"{name}: not a text record (it holds binary bytes)")
    return data.decode("utf-8-sig", errors="replace")


#: The separators a record's cells may have, in the order they are tried (a run of
#: spaces last: a cell may hold one).
SEPARATORS = {"\t": re.compile(r"\t"), ";": re.compile(";"), ",": re.compile(","),
              " ": re.compile(r"[ ]+")}  # fmt: skip
#: A number written with a decimal comma (Excel's CSV in most of Europe).
DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d*,\d+(?:[eE][-+]?\d+)?\s*$")


def split_cells(lines: list[str]) -> tuple[list[list[str]], str]:
    """(the non-blank lines split into cells, the separator): the file's own separator,
    the first of :data:`SEPARATORS` that splits every one of the first 20 lines into the
    same number of cells, more than one (as CSV readers detect it), else the one that
    splits the first line most; with ``;``, a tab or spaces between cells, decimal commas
    are read as points."""
    lines = [line.strip() for line in lines if line.strip()]
    if not lines:
        return [], " "
    widest = max(SEPARATORS, key=lambda mark: len(SEPARATORS[mark].split(lines[0])))
    separator = next(
        (mark for mark, pattern in SEPARATORS.items()
         if len({len(pattern.split(line)) for line in lines[:20]}) == 1
         and len(pattern.split(lines[0])) > 1),
        widest,
    )  # fmt: skip
    rows = [[cell.strip() for cell in SEPARATORS[separator].split(line)] for line in lines]
    if separator != "," and any(DECIMAL_COMMA.match(cell) for row in rows[1:3] for cell in row):
        rows = [[cell.replace(",", ".") for cell in row] for row in rows]
    return rows, separator


#: ImageJ's length units that are µm, and its time units with their length in s.
IMAGEJ_MICRONS = ("micron", "microns", "µm", "um", "μm")
IMAGEJ_SECONDS = {"sec": 1.0, "s": 1.0, "second": 1.0, "seconds": 1.0, "min": 60.0}


def _step(resolution, unit) -> tuple[float, str] | None:
    """(the step between pixels, "µm" or "s") of an ImageJ resolution (pixels, per unit)
    in `unit`, or None for another unit."""
    if not resolution or resolution[0] <= 0:
        return None
    step = resolution[1] / resolution[0]
    if unit in IMAGEJ_MICRONS:
        return (step, "µm")
    if unit in IMAGEJ_SECONDS:
        return (step * IMAGEJ_SECONDS[unit], "s")
    return None


def _read_tiff(path: Path) -> tuple[np.ndarray, dict]:
    """(the image, its calibration): the step between its columns and between its rows,
    each (value, "µm" or "s"), from an ImageJ TIFF's x and y resolutions in their units
    (``unit``, ``yunit``: a kymograph has µm along one axis and s along the other), the
    rows' from its ``finterval`` where the y unit is not a time; None where the file does
    not say."""
    import tifffile  # (only where a TIFF is read)

    try:
        with tifffile.TiffFile(path) as tiff:
            data = np.squeeze(tiff.asarray())
            tags, imagej = tiff.pages.first.tags, tiff.imagej_metadata or {}
            x_res = tags["XResolution"].value if "XResolution" in tags else None
            y_res = tags["YResolution"].value if "YResolution" in tags else None
    except (ValueError, OSError, KeyError, tifffile.TiffFileError) as err:
        raise ValueError(f"{path.name}: not a readable TIFF image ({err})") from err
    if data.ndim != 2:
        raise ValueError(f"{path.name}: a kymograph is one 2-D image, got shape {data.shape}")
    steps = {"column_step": _step(x_res, imagej.get("unit")),
             "row_step": _step(y_res, imagej.get("yunit", imagej.get("unit")))}  # fmt: skip
    if steps["row_step"] is None and imagej.get("finterval"):
        steps["row_step"] = (float(imagej["finterval"]), "s")
    return data.astype(float), steps


def read_matrix(path) -> np.ndarray:
    """The numbers of a text matrix (:meth:`KymographRecord.read`).

    Raises:
        ValueError: for ragged rows or a cell that is not a number, naming its row and
            column (from 1).
    """
    path = Path(path)
    rows, _ = split_cells(_lines(path))
    if not rows:
        raise ValueError(f"{path.name}: the record is empty")
    width = len(rows[0])
    for number, row in enumerate(rows, start=1):
        if len(row) != width:
            raise ValueError(
                f"{path.name}: ragged rows: row {number} has {len(row)} cells, row 1 has {width}"
            )
    try:
        return np.array(rows, dtype=float)
    except ValueError:
        for number, row in enumerate(rows, start=1):
            for column, cell in enumerate(row, start=1):
                try:
                    float(cell)
                except ValueError:
                    raise ValueError(
                        f"{path.name}: row {number}, column {column} is {cell!r}, not a number"
                    ) from None
        raise


def is_track(path: Path) -> bool:
    """Whether a record is a tip track: a ``.csv`` file, or a text file whose first line
    is a header (it has a letter; a kymograph's text matrix is numbers only)."""
    if path.suffix.lower() == ".csv":
        return True
    if path.suffix.lower() in (".tif", ".tiff") or not path.is_file():
        return False
    with open(path, "rb") as handle:
        head = handle.read(4096)
    try:
        text = _text(head, path.name)
    except ValueError:  # (not text: read, and named, as a kymograph)
        return False
    first = next((line for line in text.splitlines() if line.strip()), "")
    return bool(re.search(r"[A-DF-Za-df-z]", first))  # (not the e of 1e-3)


#: Time units of a track's header, in min.
TIME_UNITS = {"ms": 1 / 60000, "s": 1 / 60, "sec": 1 / 60, "min": 1.0, "h": 60.0}
#: Length units of a track's header, in µm ("px" takes the pixel size).
LENGTH_UNITS = {"nm": 1e-3, "µm": 1.0, "um": 1.0, "micron": 1.0, "mm": 1e3, "px": None}
#: A header cell: a name and a unit in parentheses or brackets.
HEADER_CELL = re.compile(r"^\s*(.*?)\s*(?:[\(\[]\s*(.*?)\s*[\)\]])?\s*$")
#: The data set's own derived series (Damineli et al. 2017, ``TS_Object_*``): a header
#: ``Time,Growth rate`` without units, in min and µm/min.
DATA_SET_SERIES = ("time", "growth rate")


@dataclasses.dataclass(frozen=True)
class TipTrackRecord(RecordData):
    """A tip track as read: its times in min and either the tip's advance in µm (from a
    position, a distance or x and y) or its growth rate in µm/min.

    Attributes:
        time: min, increasing.
        value: µm (``kind = "position"``) or µm/min (``"rate"``); in pixels (px, px/min)
            if `in_pixels`.
        kind: ``"position"`` or ``"rate"``.
        in_pixels: Whether `value` awaits the pixel size.
        source: The file's name.
        sha256: The digest of the times and values (set from them).
    """

    time: np.ndarray = dataclasses.field(compare=False, repr=False)
    value: np.ndarray = dataclasses.field(compare=False, repr=False)
    kind: str = "position"
    in_pixels: bool = False
    source: str = "track"
    sha256: str = dataclasses.field(default="", init=False)

    def __post_init__(self):
        time, value = np.array(self.time, float), np.array(self.value, float)
        if time.shape != value.shape or time.ndim != 1 or len(time) < MIN_FRAMES:
            raise ValueError(f"{self.source}: a track needs at least {MIN_FRAMES} rows")
        if not (np.all(np.isfinite(time)) and np.all(np.isfinite(value))):
            raise ValueError(f"{self.source}: the track has a cell that is not finite")
        if np.any(np.diff(time) <= 0):
            raise ValueError(f"{self.source}: the track's times must increase")
        for array in (time, value):
            array.setflags(write=False)
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "value", value)
        object.__setattr__(self, "sha256", digest(time, value))

    @property
    def size(self) -> list:
        """[rows]."""
        return [len(self.time)]

    def to_dict(self) -> dict:
        """The track as a run definition holds it: :meth:`RecordData.to_dict` with its
        kind and units."""
        return {**super().to_dict(), "kind": self.kind, "in_pixels": self.in_pixels}

    def values(self, pixel_size: float | None) -> np.ndarray:
        """`value` in µm or µm/min.

        Raises:
            ValueError: for a track in pixels without a pixel size.
        """
        if not self.in_pixels:
            return np.asarray(self.value)
        if pixel_size is None:
            raise ValueError(f"{self.source}: a track in pixels needs --pixel-size")
        return np.asarray(self.value) * pixel_size

    @classmethod
    def read(
        cls, path, frame_interval: float | None = None, time_unit: str | None = None,
        length_unit: str | None = None,
    ) -> TipTrackRecord:  # fmt: skip
        """A CSV track: a header naming time and the tip's position (``x`` and ``y``, a
        ``distance`` or a ``position``) or its ``growth rate`` (or ``velocity``), each
        with its unit in parentheses or brackets (``Time (s)``, ``x [px]``,
        ``Growth rate (µm/min)``); the data set's ``Time,Growth rate`` is read in min and
        µm/min. Cells separated by commas, tabs or semicolons; any line ends.

        A MetaMorph "Track Object" export is read as it is (:func:`_read_metamorph`).

        Args:
            path: The CSV file.
            frame_interval: s between frames, for a MetaMorph export whose time stamps are
                wrong (None: its own "Time Interval").
            time_unit, length_unit: The units of the columns whose header gives none
                (a rate's: length over time).

        Raises:
            ValueError: naming the file and what is missing or wrong.
        """
        path = Path(path)
        lines = _lines(path)
        metamorph = _read_metamorph(path, lines, frame_interval)
        if metamorph is not None:
            return metamorph
        column, units, plain = _read_table(path, lines)
        if plain:  # (the data set's own series)
            time_unit, length_unit = "min", "µm"
        rate = next((n for n in ("growth rate", "velocity", "speed") if n in column), None)
        for name in units:
            if not units[name]:
                both = length_unit is not None and time_unit is not None
                given = length_unit
                if name == rate:
                    given = f"{length_unit}/{time_unit}" if both else None
                units[name] = time_unit if name in ("time", "t", "elapsed time") else given
        time = _column(path, column, units, ("time", "t", "elapsed time"), TIME_UNITS)
        if rate is not None:
            unit = units[rate]
            if unit is None:
                raise ValueError(
                    f"{path.name}: give the unit of {rate!r} in its header, e.g. "
                    f"'{rate} (µm/min)', or as [growth] length_unit and time_unit"
                )
            length, _, per = unit.partition("/")
            if per not in TIME_UNITS:
                raise ValueError(
                    f"{path.name}: the growth rate's unit {unit!r} is not a length over a time"
                )
            scale, pixels = _length_scale(path, length)
            values = column[rate] * scale / TIME_UNITS[per]
            return cls(time, values, "rate", pixels, path.name)
        if "x" in column:  # (x and y, or x alone: the advance along the path)
            scale, pixels = _length_scale(path, units["x"])
            xy = np.c_[column["x"], column.get("y", np.zeros_like(column["x"]))] * scale
            return cls(time, advance_along_path(xy), "position", pixels, path.name)
        name = next((n for n in ("distance", "position") if n in column), None)
        if name is None:
            raise ValueError(
                f"{path.name}: the track's header names no position (x and y, distance, "
                f"position) and no growth rate"
            )
        scale, pixels = _length_scale(path, units[name])
        return cls(time, column[name] * scale, "position", pixels, path.name)


#: The columns of a MetaMorph "Track Object" export that the track takes.
METAMORPH_COLUMNS = ("object #", "frame #", "x", "y", "time interval")


def _read_metamorph(
    path: Path, lines: list[str], frame_interval: float | None
) -> TipTrackRecord | None:
    """A MetaMorph "Track Object" export (its headers quoted twice over, CR line ends;
    one row per object and frame), or None for another file: the first object's
    x and y in pixels (uncalibrated) at the times of its "Time Interval" (s), or of
    `frame_interval`.

    Raises:
        ValueError: for an export without rows of an object, or times that do not grow.
    """
    import csv

    rows = list(csv.reader(line for line in lines if line.strip()))
    if not rows:
        return None
    names = [cell.strip().strip('"').strip().lower() for cell in rows[0]]
    if not all(name in names for name in METAMORPH_COLUMNS):
        return None
    index = {name: names.index(name) for name in METAMORPH_COLUMNS}

    def number(row, name):
        return float(row[index[name]].strip().strip('"'))

    try:
        table = [row for row in rows[1:] if row and number(row, "object #") == 1]
        frames = np.array([number(row, "frame #") for row in table])
        xy = np.array([[number(row, "x"), number(row, "y")] for row in table])
        steps = np.array([number(row, "time interval") for row in table])
    except (ValueError, IndexError) as err:
        raise ValueError(f"{path.name}: a row of the MetaMorph export is not numbers") from err
    if len(table) < MIN_FRAMES:
        raise ValueError(f"{path.name}: the MetaMorph export has no rows of object 1")
    if frame_interval is not None:
        seconds = (frames - frames[0]) * frame_interval
    else:
        seconds = np.cumsum(steps) - steps[0]
    advance = advance_along_path(xy)
    return TipTrackRecord(seconds / 60, advance, "position", True, path.name)


def _read_table(path: Path, lines: list[str]) -> tuple[dict, dict, bool]:
    """({name: column}, {name: unit}, whether it is the data set's unit-less
    ``Time,Growth rate``) of a CSV track; names lower case, without their units."""
    rows, _ = split_cells(lines)
    if len(rows) < 1 + MIN_FRAMES:
        raise ValueError(f"{path.name}: a track needs a header and {MIN_FRAMES} rows")
    header = [HEADER_CELL.match(cell.strip().strip('"')).groups() for cell in rows[0]]  # type: ignore[union-attr]
    try:
        table = np.array(rows[1:], dtype=float)
    except ValueError:
        raise ValueError(f"{path.name}: a row of the track is ragged or not numbers") from None
    names = [name.lower() for name, _ in header]
    units = {
        name: (unit or "").replace("μ", "µ") for name, (_, unit) in zip(names, header, strict=True)
    }
    plain = tuple(names[:2]) == DATA_SET_SERIES and not any(units.values())
    return {name: table[:, k] for k, name in enumerate(names)}, units, plain


def _column(path, column, units, names, scales):
    """A column of the first of `names`, in the unit of `scales`."""
    name = next((n for n in names if n in column), None)
    if name is None:
        raise ValueError(f"{path.name}: the track has no {names[0]} column")
    unit = units[name]
    if unit not in scales:
        raise ValueError(
            f"{path.name}: give the unit of {name!r} in its header, e.g. '{name} (s)', or "
            f"as [growth] time_unit; known: {', '.join(scales)}"
        )
    return column[name] * scales[unit]


def _length_scale(path, unit: str) -> tuple[float, bool]:
    """(µm per unit of a length unit, or 1 for a pixel; whether it is a pixel)."""
    if unit not in LENGTH_UNITS:
        raise ValueError(
            f"{path.name}: give a length unit in the header, e.g. 'x (µm)' or 'x (px)', or "
            f"as [growth] length_unit; known: {', '.join(LENGTH_UNITS)}, got {unit!r}"
        )
    scale = LENGTH_UNITS[unit]
    return (1.0, True) if scale is None else (scale, False)


@dataclasses.dataclass(frozen=True)
class MeasuredGrowth:
    """What a growth job measured, for the model to run at: its mean growth rate and the
    period of its oscillation (the growth job's ``summary.json``).

    Attributes:
        rate_per_min: The record's mean growth rate, µm/min.
        period_min: The wavelet ridge's median period, min (None: no oscillation sought).
        oscillating: Whether the record oscillates.
        source: The record's name and the growth run's fingerprint.
    """

    rate_per_min: float
    period_min: float | None = None
    oscillating: bool | None = None
    source: str = "measured"

    def __post_init__(self):
        if not (np.isfinite(self.rate_per_min) and self.rate_per_min > 0):
            raise ValueError(
                f"{self.source}: a measured growth rate must be > 0 µm/min, got {self.rate_per_min}"
            )

    @classmethod
    def read(cls, path) -> MeasuredGrowth:
        """The ``summary.json`` of a ``pollenpde growth`` run.

        Raises:
            ValueError: for a file that is not one.
        """
        import json

        path = Path(path)
        try:
            summary = json.loads(path.read_text(encoding="utf-8"))
            job = summary["definition"]["job"]
            rate = float(summary["mean_growth_rate_per_min"])
        except (OSError, ValueError, KeyError, TypeError) as err:
            raise ValueError(
                f"{path}: not the summary.json of a pollenpde growth run ({err})"
            ) from err
        if job != "growth":
            raise ValueError(f"{path}: the summary of a {job} run, not of a growth run")
        period = summary.get("period_min")
        return cls(
            rate_per_min=rate, period_min=None if period is None else float(period),
            oscillating=summary.get("oscillating"),
            source=f"{summary.get('record', path.name)} (growth run {summary.get('fingerprint')})",
        )  # fmt: skip
