"""Checks of parameter values, with messages that name the parameter.

Every public function and parameter class of :mod:`pollenpde` validates its
input with these helpers, so that a bad value fails early with a
:class:`ValueError` that says which parameter, which value and what is allowed.
"""

from __future__ import annotations

import math

#: Longest value, in characters, that an error message repeats.
SHOWN_LENGTH = 60


def shown(value) -> str:
    """`value` as an error message repeats it: its repr, cut to :data:`SHOWN_LENGTH`."""
    text = repr(value)
    return text if len(text) <= SHOWN_LENGTH else f"{text[: SHOWN_LENGTH - 3]}..."


def check_positive(name: str, value: float) -> float:
    """Return `value` as float if it is finite and > 0, else raise ValueError."""
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {shown(value)}")
    return value


def check_non_negative(name: str, value: float) -> float:
    """Return `value` as float if it is finite and >= 0, else raise ValueError."""
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {shown(value)}")
    return value


def check_count(name: str, value: int, minimum: int) -> int:
    """Return `value` if it is an integer >= `minimum`, else raise ValueError."""
    if isinstance(value, bool) or int(value) != value or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {shown(value)}")
    return int(value)


def check_choice(name: str, value: str, choices) -> str:
    """Return `value` if it is one of `choices`, else raise ValueError."""
    if value not in choices:
        allowed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {allowed}, got {shown(value)}")
    return value
