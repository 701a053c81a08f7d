"""Tests of parameter metadata, value checks and the memory guard (pollenpde.core)."""

import dataclasses

import pytest

from pollenpde.core import memory
from pollenpde.core.checks import check_choice, check_count, check_positive
from pollenpde.core.parameters import describe, parameter, positive, validate


@dataclasses.dataclass(frozen=True)
class Example:
    """A parameter class as the physics declares them."""

    length: float = positive(2.0, "Length L", unit="µm", source="choice")
    count: int = parameter(3, "Cells", unit="cells", source="choice", low=1)
    fraction: float | None = parameter(None, "φ", source="choice", low=0.0, high=1.0)
    name: str = parameter("a", "Name", source="choice", choices=("a", "b"))

    def __post_init__(self):
        validate(self)


def test_validate_converts_and_checks():
    example = Example(length=3, fraction="none")
    assert example.length == 3.0 and isinstance(example.length, float)
    assert example.fraction is None
    for change, match in [
        ({"length": 0.0}, r"length must be a finite number > 0, got 0.0"),
        ({"length": float("inf")}, "length must be a finite number > 0"),
        ({"count": 0}, r"count must be an integer >= 1, got 0"),
        ({"count": 2.5}, "count must be of type int"),
        ({"count": True}, "count must be of type int"),
        ({"fraction": 1.5}, r"fraction must be a finite number in \[0, 1\], got 1.5"),
        ({"name": "c"}, "name must be one of 'a', 'b', got 'c'"),
    ]:
        with pytest.raises(ValueError, match=match):
            Example(**change)


def test_describe_lists_the_metadata_in_field_order():
    described = describe(Example)
    assert [item.name for item in described] == ["length", "count", "fraction", "name"]
    assert described[0].spec.unit == "µm" and described[0].default == 2.0
    assert described[2].allowed == "a finite number in [0, 1]"


def test_checks_name_the_parameter():
    assert check_positive("D", 2) == 2.0
    assert check_count("n", 4, 2) == 4
    assert check_choice("law", "x", ("x", "y")) == "x"
    with pytest.raises(ValueError, match=r"D must be a finite number > 0, got -1\.0"):
        check_positive("D", -1)
    with pytest.raises(ValueError, match="n must be an integer >= 2, got 1"):
        check_count("n", 1, 2)


def test_memory_guard_refuses_more_than_half_of_the_machine():
    half = memory.physical_memory() / 2
    memory.check_memory("a grid", 0.9 * half)
    with pytest.raises(ValueError, match=r"a grid needs about .* GiB, more than half"):
        memory.check_memory("a grid", 1.1 * half)
