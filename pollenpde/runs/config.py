"""Configuration files: every parameter of every part from one TOML file.

A configuration has the sections of :data:`SECTIONS`
(``[wall]``, ``[fringe]``, ``[actin]``, ``[vesicles]``, ``[reproduce]``,
``[actin_claims]``, ``[tip]``), whose
keys are the field names of the parameter classes. Missing keys keep their
defaults. :func:`dump_config` writes all values with their meaning, unit,
allowed range and source (from the fields' metadata,
:mod:`pollenpde.core.parameters`) as comments, in a form that :func:`load_config`
reads back unchanged.

A file that cannot be read, an unknown section or key, a value of the wrong
type, or a value out of range raises :class:`ConfigError`, which names the
file, the section, the key and what is allowed, before anything runs.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

from ..core.parameters import NONE, describe, parameter, validate
from ..physics.actin import ActinParameters
from ..physics.fringe import FringeParameters
from ..physics.growth.parameters import GrowthParameters
from ..physics.tip.dynamics_parameters import DynamicsParameters
from ..physics.tip.parameters import RENAMED_KEYS as RENAMED_TIP_KEYS
from ..physics.tip.parameters import TipParameters
from ..physics.vesicles import VesicleParameters
from ..physics.wall import WallParameters
from .claim_targets import ActinClaimTargets


class ConfigError(ValueError):
    """A configuration that cannot be used; the message says where and why (exit status 2)."""


#: Where the fringe and the vesicle flow of ``reproduce`` take Θ(x) from.
ORIENTATION_SOURCES = ("eq. 22", "fitted", "measured")


@dataclasses.dataclass(frozen=True)
class ReproduceParameters:
    """Options of the whole-model job (``[reproduce]``)."""

    actin_orientation: str = parameter(
        "eq. 22",
        "The Θ(x) of the fringe front and the vesicle flow: SI eq. 22, the line fitted to "
        "the actin run's Θ̄(x) at t_i (as the SI did), or that Θ̄(x) itself",
        source="choice (default: SI eq. 22)",
        choices=ORIENTATION_SOURCES,
    )

    def __post_init__(self):
        validate(self)


@dataclasses.dataclass(frozen=True)
class Config:
    """The parameters of all sections (see :data:`~pollenpde.runs.config.SECTIONS`)."""

    wall: WallParameters = WallParameters()
    fringe: FringeParameters = FringeParameters()
    actin: ActinParameters = ActinParameters()
    vesicles: VesicleParameters = VesicleParameters()
    reproduce: ReproduceParameters = ReproduceParameters()
    actin_claims: ActinClaimTargets = ActinClaimTargets()
    tip: TipParameters = TipParameters()
    growth: GrowthParameters = GrowthParameters()
    dynamics: DynamicsParameters = DynamicsParameters()

    def updated(self, changes: dict, where: str = "") -> Config:
        """A copy with ``{"section.key": value}`` or ``{section: {key: value}}`` changes.

        Args:
            changes: The changes.
            where: Prefix of error messages (e.g. the file name).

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
                    raise ConfigError(f"{where}'{name}' must be a section [{name}] or section.key")
                nested.setdefault(section, {})[key] = value
        parts = {}
        for section, values in nested.items():
            if section not in SECTIONS:
                raise ConfigError(
                    f"{where}unknown section [{section}]; allowed: {', '.join(SECTIONS)}"
                )
            parts[section] = _build(
                f"{where}[{section}]", getattr(self, section), values, RENAMED.get(section, {})
            )
        return dataclasses.replace(self, **parts)


#: The configuration sections and their parameter classes, read off :class:`Config`.
SECTIONS: dict[str, type] = {
    field.name: type(field.default) for field in dataclasses.fields(Config)
}


#: Keys renamed in each section: the old name → what to write instead. A configuration
#: written for an earlier version is refused with that advice, not misread.
RENAMED: dict[str, dict[str, str]] = {"tip": RENAMED_TIP_KEYS}


def _build(where: str, current, values: dict, renamed: dict[str, str]):
    """Replace fields of one parameter object, checking keys, types and ranges."""
    names = [field.name for field in dataclasses.fields(current)]
    for key in values:
        if key in renamed:
            raise ConfigError(f"{where} key '{key}' is renamed: write {renamed[key]}")
        if key not in names:
            raise ConfigError(f"{where} has no key '{key}'; allowed: {', '.join(names)}")
    try:
        return dataclasses.replace(current, **values)
    except ValueError as err:
        raise ConfigError(f"{where} {err}") from err


def read_toml(path: str | Path, what: str) -> dict:
    """The contents of a TOML file; ConfigError if it cannot be read or is not TOML."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as err:
        raise ConfigError(f"no {what} at {path}") from err
    except IsADirectoryError as err:
        raise ConfigError(f"{path} is a directory, not a {what}") from err
    except PermissionError as err:
        raise ConfigError(f"{path}: no permission to read the {what}") from err
    except UnicodeDecodeError as err:
        raise ConfigError(f"{path} is not UTF-8 text: {err.reason} at byte {err.start}") from err
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path} is not valid TOML: {err}") from err
    except OSError as err:
        raise ConfigError(f"{path}: cannot read the {what}: {err.strerror}") from err


def load_config(path: str | Path | None = None) -> Config:
    """Read a configuration file; None gives the defaults.

    Raises:
        ConfigError: if the file cannot be read, is not TOML, or has bad content.
    """
    if path is None:
        return Config()
    data = read_toml(path, "configuration file")
    return config_from_tables(data, f"{path}: ")


def config_from_tables(data: dict, where: str = "") -> Config:
    """The configuration of TOML tables ``{section: {key: value}}``."""
    for section, values in data.items():
        if not isinstance(values, dict):
            raise ConfigError(f"{where}'{section}' must be a section [{section}], got a value")
    return Config().updated(data, where)


def _toml_value(value) -> str:
    if value is None:
        return json.dumps(NONE)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    return json.dumps(value, ensure_ascii=False)  # a TOML basic string


def dump_config(config: Config | None = None) -> str:
    """The configuration as TOML, each key with its meaning, unit, range and source."""
    config = Config() if config is None else config
    lines = ["# pollenpde configuration: meaning [unit] (allowed), source", ""]
    for section, cls in SECTIONS.items():
        lines.append(f"[{section}]")
        for item in describe(cls):
            spec = item.spec
            lines.append(f"# {spec.doc} [{spec.unit}] ({item.allowed}); {spec.source}")
            lines.append(
                f"{item.name} = {_toml_value(getattr(getattr(config, section), item.name))}"
            )
        lines.append("")
    return "\n".join(lines)
