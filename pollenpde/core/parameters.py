"""Parameter metadata as data: unit, source, allowed range, written once per field.

Every parameter class of :mod:`pollenpde` (``WallParameters``,
``FringeParameters``, ``ActinParameters``, ``VesicleParameters``) declares
its fields with :func:`parameter`, which stores the field's meaning, unit,
source and allowed values in ``dataclasses.field(metadata=...)``.
:func:`validate` checks an instance against them (called from
``__post_init__``), and :func:`describe` lists them for ``pollenpde config
--dump``, the error messages and the README's parameter tables, so that all
three say the same thing.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from typing import Any

from .checks import shown

#: The key of pollenpde's entry in a dataclass field's metadata.
METADATA_KEY = "pollenpde"


#: How a configuration file writes None (TOML has no null).
NONE = "none"


@dataclasses.dataclass(frozen=True)
class Spec:
    """What a parameter means and which values it allows.

    Attributes:
        doc: One-line meaning, with the symbol of the model.
        unit: Unit of the value ("–" for dimensionless or names).
        source: Where the default comes from ("SI", "choice: ...", ...).
        low, high: Bounds of a number, or None.
        low_open, high_open: Whether the bound itself is excluded.
        choices: The allowed values of a name, or None.
    """

    doc: str
    unit: str
    source: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple | None = None

    def allowed(self, kind: type) -> str:
        """The allowed values in words, as the error messages say them."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(choice) for choice in self.choices)
        if kind is bool or kind is str:
            return f"of type {kind.__name__}"
        noun = "an integer" if kind is int else "a finite number"
        if self.low is not None and self.high is not None:
            left, right = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"{noun} in {left}{self.low:g}, {self.high:g}{right}"
        if self.low is not None:
            return f"{noun} {'>' if self.low_open else '>='} {self.low:g}"
        if self.high is not None:
            return f"{noun} {'<' if self.high_open else '<='} {self.high:g}"
        return noun

    def check(self, name: str, value, kind: type) -> None:
        """Raise ValueError unless `value` is allowed."""
        if value is None:
            return
        if self.choices is not None:
            if value not in self.choices:
                raise ValueError(f"{name} must be {self.allowed(kind)}, got {shown(value)}")
            return
        if kind not in (int, float):
            return
        ok = math.isfinite(value)
        if self.low is not None:
            ok = ok and (value > self.low if self.low_open else value >= self.low)
        if self.high is not None:
            ok = ok and (value < self.high if self.high_open else value <= self.high)
        if not ok:
            raise ValueError(f"{name} must be {self.allowed(kind)}, got {shown(value)}")


def parameter(default, doc: str, *, unit: str = "–", source: str, **allowed) -> Any:
    """A dataclass field with its metadata (see :class:`Spec` for `allowed`)."""
    spec = Spec(doc=doc, unit=unit, source=source, **allowed)
    return dataclasses.field(default=default, metadata={METADATA_KEY: spec})


def positive(default, doc: str, *, unit: str, source: str) -> Any:
    """A field for a finite number > 0."""
    return parameter(default, doc, unit=unit, source=source, low=0.0, low_open=True)


def _kind(annotation) -> tuple[type, bool]:
    """(base type, whether None is allowed) of an annotation such as ``float | None``."""
    args = typing.get_args(annotation)
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        kinds = [arg for arg in args if arg is not type(None)]
        return kinds[0], len(kinds) < len(args)
    return annotation, False


def _coerce(name: str, kind: type, optional: bool, value):
    """The value as the field's type (an int is a float), or ValueError.

    An optional field takes None, or the string "none" (TOML has no null).
    """
    if optional and (value is None or value == NONE):
        return None
    if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind in (str, bool) and isinstance(value, kind):
        return value
    allowed = f"{kind.__name__} or {NONE!r}" if optional else kind.__name__
    raise ValueError(
        f"{name} must be of type {allowed}, got {shown(value)} ({type(value).__name__})"
    )


def validate(obj) -> None:
    """Convert and check every field of a parameter dataclass against its metadata.

    Raises:
        ValueError: naming the field, its value and what is allowed.
    """
    hints = typing.get_type_hints(type(obj))
    for field in dataclasses.fields(obj):
        spec = field.metadata.get(METADATA_KEY)
        if spec is None:
            continue
        kind, optional = _kind(hints[field.name])
        value = _coerce(field.name, kind, optional, getattr(obj, field.name))
        spec.check(field.name, value, kind)
        object.__setattr__(obj, field.name, value)


def with_defaults(obj, keys):
    """The parameter dataclass `obj` with the fields named in `keys` at their defaults (for
    keys a job does not read, so that they change neither its definition nor its
    fingerprint)."""
    defaults = {field.name: field.default for field in dataclasses.fields(obj)}
    return dataclasses.replace(obj, **{key: defaults[key] for key in keys})


@dataclasses.dataclass(frozen=True)
class Described:
    """One parameter as :func:`describe` lists it."""

    name: str
    default: Any
    kind: type
    spec: Spec

    @property
    def allowed(self) -> str:
        """The allowed values in words."""
        return self.spec.allowed(self.kind)


def describe(cls) -> list[Described]:
    """The parameters of a parameter class with their metadata, in field order."""
    hints = typing.get_type_hints(cls)
    return [
        Described(
            field.name, field.default, _kind(hints[field.name])[0], field.metadata[METADATA_KEY]
        )
        for field in dataclasses.fields(cls)
        if METADATA_KEY in field.metadata
    ]


def format_value(value) -> str:
    """A default as the tables print it."""
    if isinstance(value, float):
        return f"{value:.6g}"
    return NONE if value is None else str(value)


def markdown_table(section: str, cls) -> str:
    """The README's parameter table of one configuration section."""
    lines = [
        "| key | default | unit | allowed | meaning | source |",
        "|---|---|---|---|---|---|",
    ]
    for item in describe(cls):
        lines.append(
            f"| `[{section}] {item.name}` | {format_value(item.default)} | {item.spec.unit} "
            f"| {item.allowed} | {item.spec.doc} | {item.spec.source} |"
        )
    return "\n".join(lines)
