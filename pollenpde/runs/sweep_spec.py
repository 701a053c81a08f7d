"""Sweep specifications: many run definitions of one job, read and checked from TOML.

A specification is a TOML file::

    job = "vesicles"              # any job of pollenpde.runs.definitions.DEFINITIONS

    [base.vesicles]               # configuration applied to every point
    spacing = 0.8

    [product.vesicles]            # Cartesian product of these lists ...
    diffusivity = [0.1, 0.25, 0.5]

    # ... or an explicit list of points instead:
    # [[points]]
    # vesicles.diffusivity = 0.1

    figures = false               # each point's figures (default: on up to 20 points)

Every point is checked when the specification is read: its complete run
definition is built, so a bad value stops the sweep before anything runs.
:mod:`pollenpde.app.sweep` runs the points.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

from ..core.checks import shown
from .config import SECTIONS, Config, ConfigError, read_toml
from .definitions import DEFINITIONS


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep: the job, the base configuration and the points.

    Attributes:
        job: Which job each point runs.
        base: ``{section: {key: value}}`` applied to every point.
        points: One ``{"section.key": value}`` dict per point, with the values
            as the run definition holds them (an int given for a float is a float).
        definitions: The complete run definition of each point, as dicts.
        figures: Whether each point draws its figures (the sweep's own maps are
            always drawn).
    """

    job: str
    base: dict
    points: list
    definitions: list
    figures: bool = True

    @property
    def parameters(self) -> list[str]:
        """The swept keys, ``section.key``, in order of appearance."""
        return list(dict.fromkeys(key for point in self.points for key in point))


#: Most points a sweep may have; a larger product is refused before any is built.
MAX_POINTS = 10_000
#: Sweeps of up to this many points draw each point's figures unless ``figures = false``;
#: larger ones only if ``figures = true`` (a figure costs about as much as a short run).
FIGURE_POINTS = 20


def _table(value, what: str) -> dict:
    """`value` if it is a TOML table, else ConfigError."""
    if not isinstance(value, dict):
        raise ConfigError(f"{what} must be a table, got {shown(value)}")
    return value


def _flatten(table: dict, what: str) -> dict:
    """{"vesicles": {"diffusivity": x}} → {"vesicles.diffusivity": x}."""
    flat = {}
    for section, values in _table(table, what).items():
        if not isinstance(values, dict):
            raise ConfigError(f"{what}: '{section}' must be a table of keys, got {shown(values)}")
        if not values:
            raise ConfigError(f"{what}.{section} has no keys: it would sweep nothing")
        for key, value in values.items():
            flat[f"{section}.{key}"] = value
    return flat


def _points(data: dict, where: str) -> list[dict]:
    """The points of a specification's ``[product]`` or ``[[points]]``, at most
    :data:`MAX_POINTS` of them."""
    if ("product" in data) == ("points" in data):
        raise ConfigError(
            f"{where}give either [product.<section>] lists or [[points]], not both or none"
        )
    if "points" in data:
        points = data["points"]
        if not isinstance(points, list) or not all(isinstance(p, dict) for p in points):
            raise ConfigError(f"{where}points must be a list of tables [[points]], got "
                              f"{shown(points)}")  # fmt: skip
        if len(points) > MAX_POINTS:
            raise ConfigError(f"{where}{len(points)} points, more than {MAX_POINTS}")
        return [_flatten(point, f"{where}[[points]]") for point in points]
    product = _flatten(data["product"], f"{where}[product]")
    for key, values in product.items():
        if not isinstance(values, list) or not values:
            raise ConfigError(f"{where}product value of {key} must be a non-empty list")
    count = math.prod(len(values) for values in product.values())
    if count > MAX_POINTS:
        raise ConfigError(
            f"{where}the product has {count:.3g} points, more than {MAX_POINTS}; sweep fewer "
            f"values or split the sweep"
        )
    return [dict(zip(product, combo)) for combo in itertools.product(*product.values())]


def _base(data: dict, base: str | Path | None, where: str) -> dict:
    """The base configuration: the file `base`, under the spec's own ``[base]`` tables."""
    sections = read_toml(base, "configuration file") if base is not None else {}
    for section, values in _table(data.get("base", {}), f"{where}base").items():
        table = _table(values, f"{where}[base] {section}")
        sections[section] = {**sections.get(section, {}), **table}
    return sections


def _check_keys(job: str, points: list[dict], where: str) -> None:
    """Refuse a swept key that the job does not read: it would sweep nothing."""
    read = DEFINITIONS[job].sections()
    for key in dict.fromkeys(key for point in points for key in point):
        section = key.partition(".")[0]
        if section in SECTIONS and section not in read:
            raise ConfigError(
                f"{where}job {job!r} reads the sections {', '.join(f'[{s}]' for s in read)}; "
                f"sweeping {key} would not change it"
            )


def load_spec(path: str | Path, base: str | Path | None = None) -> SweepSpec:
    """Read and check a sweep specification (see the module docstring).

    Args:
        path: The specification (TOML).
        base: A configuration file applied to every point under the spec's
            own ``[base]`` tables (which win where both set a key).

    Raises:
        ConfigError: for an unknown job, section or key, a bad value at any
            point, a base configuration that does not load, no points or more
            than :data:`MAX_POINTS`, a swept key the job does not read, or two
            points that are the same run.
    """
    where = f"{path}: "
    data = read_toml(path, "sweep specification")
    unknown = set(data) - {"job", "base", "product", "points", "figures"}
    if unknown:
        raise ConfigError(
            f"{where}unknown entries {sorted(unknown)}; allowed: job, base, product, points, "
            "figures"
        )
    figures = data.get("figures")
    if figures is not None and not isinstance(figures, bool):
        raise ConfigError(f"{where}figures must be true or false, got {shown(figures)}")
    job = data.get("job")
    if job not in DEFINITIONS:
        raise ConfigError(f"{where}job must be one of {', '.join(DEFINITIONS)}, got {shown(job)}")
    if DEFINITIONS[job].needs_record:
        raise ConfigError(
            f"{where}job {job!r} analyses a lab's record, which a sweep's points cannot "
            f"carry: run pollenpde {job} on each record"
        )
    sections = _base(data, base, where)
    config = Config().updated(sections, f"{where}[base] ")
    points = _points(data, where)
    if not points:
        raise ConfigError(f"{where}the sweep has no points")
    _check_keys(job, points, where)
    checked, definitions = [], []
    seen: dict[str, int] = {}
    for index, point in enumerate(points):
        label = f"{where}point {index} "
        point_config = config.updated(point, label)
        try:
            definition = DEFINITIONS[job].from_config(point_config)
        except ValueError as err:
            raise ConfigError(f"{label}{err}") from err
        fingerprint = definition.fingerprint()
        if fingerprint in seen:
            first = points[seen[fingerprint]]
            unread = [key for key in point if first.get(key) != point[key]]
            why = (
                f": job {job!r} does not read {', '.join(unread)} here, so its run "
                f"definition holds the same value for both"
                if unread
                else ""
            )
            raise ConfigError(
                f"{where}points {seen[fingerprint]} and {index} are the same run{why}"
            )
        seen[fingerprint] = index
        checked.append({key: _value(point_config, key) for key in point})
        definitions.append(definition.to_dict())
    figures = len(points) <= FIGURE_POINTS if figures is None else figures
    return SweepSpec(job, sections, checked, definitions, figures)


def _value(config: Config, key: str):
    section, _, name = key.partition(".")
    return getattr(getattr(config, section), name)
