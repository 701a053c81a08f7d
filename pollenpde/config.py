"""Configuration files: every parameter of every part from one TOML file.

A configuration has the sections ``[wall]``, ``[fringe]``, ``[actin]`` and
``[vesicles]``, whose keys are the field names of
:class:`~pollenpde.wall.WallParameters`,
:class:`~pollenpde.fringe.FringeParameters`,
:class:`~pollenpde.actin.ActinParameters` and
:class:`~pollenpde.vesicles.VesicleParameters`. Missing keys keep their
defaults. :func:`dump_config` writes all defaults with their units and sources
as comments, in a form that :func:`load_config` reads back unchanged.

An unknown section or key, a value of the wrong type, or a value out of range
raises :class:`ConfigError`, which names the section, the key and what is
allowed, before anything runs.
"""

from __future__ import annotations

import dataclasses
import json
import re
import tomllib
from pathlib import Path

from .actin import ActinParameters
from .fringe import FringeParameters
from .vesicles import VesicleParameters
from .wall import WallParameters

#: The sections of a configuration and their parameter classes.
SECTIONS = {
    "wall": WallParameters,
    "fringe": FringeParameters,
    "actin": ActinParameters,
    "vesicles": VesicleParameters,
}


class ConfigError(ValueError):
    """A configuration file that cannot be used; the message says where and why."""


@dataclasses.dataclass(frozen=True)
class Config:
    """The parameters of all four parts of the model."""

    wall: WallParameters = WallParameters()
    fringe: FringeParameters = FringeParameters()
    actin: ActinParameters = ActinParameters()
    vesicles: VesicleParameters = VesicleParameters()

    def updated(self, changes: dict) -> Config:
        """A copy with ``{"section.key": value}`` or ``{section: {key: value}}`` changes.

        Raises:
            ConfigError: for unknown sections or keys, wrong types or bad values.
        """
        nested: dict[str, dict] = {}
        for name, value in changes.items():
            if isinstance(value, dict):
                nested.setdefault(name, {}).update(value)
            else:
                section, _, key = name.partition(".")
                if not key:
                    raise ConfigError(f"'{name}' must be written as section.key")
                nested.setdefault(section, {})[key] = value
        parts = {}
        for section, values in nested.items():
            if section not in SECTIONS:
                allowed = ", ".join(SECTIONS)
                raise ConfigError(f"unknown section [{section}]; allowed: {allowed}")
            parts[section] = _build(section, getattr(self, section), values)
        return dataclasses.replace(self, **parts)


def _build(section: str, current, values: dict):
    """Replace fields of one parameter object, checking keys, types and ranges."""
    fields = {f.name: f for f in dataclasses.fields(current)}
    checked = {}
    for key, value in values.items():
        if key not in fields:
            allowed = ", ".join(fields)
            raise ConfigError(f"[{section}] has no key '{key}'; allowed: {allowed}")
        checked[key] = _check_type(section, key, fields[key].type, value)
    try:
        return dataclasses.replace(current, **checked)
    except ValueError as err:
        raise ConfigError(f"[{section}] {err}") from err


def _check_type(section, key, annotation, value):
    """The value converted to the field's type (int → float), or ConfigError."""
    kind = str(annotation)
    if kind == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind == "int" and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind == "str" and isinstance(value, str):
        return value
    if kind == "bool" and isinstance(value, bool):
        return value
    raise ConfigError(
        f"[{section}] {key} must be of type {kind}, got {value!r} ({type(value).__name__})"
    )


def read_toml(path: str | Path, what: str) -> dict:
    """The contents of a TOML file; ConfigError if it is missing or not TOML."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as err:
        raise ConfigError(f"no {what} at {path}") from err
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path} is not valid TOML: {err}") from err


def load_config(path: str | Path | None = None) -> Config:
    """Read a configuration file; None gives the defaults.

    Raises:
        ConfigError: if the file is missing, not TOML, or has bad content.
    """
    if path is None:
        return Config()
    data = read_toml(path, "configuration file")
    for section, values in data.items():
        if not isinstance(values, dict):
            raise ConfigError(f"'{section}' must be a section [{section}], got a value")
    return Config().updated(data)


def field_docs(cls) -> dict[str, str]:
    """One-line descriptions of the fields, from the "Attributes:" part of the docstring."""
    docs, name = {}, None
    text = cls.__doc__ or ""
    block = text.split("Attributes:", 1)[1] if "Attributes:" in text else ""
    for line in block.splitlines():
        match = re.match(r"\s{8}(\w+)(?: \([^)]*\))?: (.*)", line)
        if match:
            name = match.group(1)
            docs[name] = match.group(2).strip()
        elif name and line.strip() and re.match(r"\s{12}", line):
            docs[name] += " " + line.strip()
        elif not line.strip():
            name = None
    return docs


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    return json.dumps(value, ensure_ascii=False)  # a TOML basic string


def dump_config(config: Config | None = None) -> str:
    """The configuration as TOML, each key with its unit and source as a comment."""
    config = Config() if config is None else config
    lines = ["# pollenpde configuration: units and sources in the comments", ""]
    for section, cls in SECTIONS.items():
        docs = field_docs(cls)
        lines.append(f"[{section}]")
        for field in dataclasses.fields(cls):
            doc = docs.get(field.name, "")
            for chunk in _wrap(doc):
                lines.append(f"# {chunk}")
            value = getattr(getattr(config, section), field.name)
            lines.append(f"{field.name} = {_toml_value(value)}")
        lines.append("")
    return "\n".join(lines)


def _wrap(text: str, width: int = 86) -> list[str]:
    words, lines, line = text.split(), [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    return lines + ([line] if line else [])
