"""The computed flow is built once for each distinct key (pollenpde.physics.vesicles.build):
models that differ only in what the flow does not depend on share it, and any change of
what it depends on builds another; flows of one tube at different wall speeds share their
Stokes solves."""

import dataclasses

import numpy as np
import pytest

from pollenpde import VesicleParameters, build_vesicle_model
from pollenpde.physics.vesicles import build

#: A coarse 3-D tube on the computed flow.
TUBE = VesicleParameters(geometry="axisymmetric", spacing=0.5, flow="computed", mesh_size=0.8)


@pytest.fixture
def empty(monkeypatch):
    """No flow built before the test."""
    monkeypatch.setattr(build, "_FLOWS", type(build._FLOWS)())
    monkeypatch.setattr(build, "_PARTS", type(build._PARTS)())


def _flow(**changes):
    return build_vesicle_model(dataclasses.replace(TUBE, **changes)).flow


def test_what_the_flow_does_not_depend_on_shares_it(empty):
    first = _flow()
    for changes in (dict(inflow_density=20.0), dict(secretion_profile="shoulder"),
                    dict(scenario="no-secretion", inflow_density=30.0)):  # fmt: skip
        shared = _flow(**changes)
        assert (shared is first) == (changes.get("scenario") is None)
    assert _flow(scenario="arrest") is _flow(scenario="no-secretion")  # (both: a wall at rest)


@pytest.mark.parametrize(
    "changes", [dict(streaming_speed=2.0), dict(mesh_size=0.7), dict(core_radius=2.0),
                dict(fringe_distance=4.0), dict(bundles="cortex")],
)  # fmt: skip
def test_what_the_flow_depends_on_builds_another(empty, changes):
    assert _flow(**changes) is not _flow()


def test_a_shared_flow_is_the_flow_built_anew(empty, monkeypatch):
    shared = build_vesicle_model(TUBE)
    monkeypatch.setattr(build, "_FLOWS", type(build._FLOWS)())
    monkeypatch.setattr(build, "_PARTS", type(build._PARTS)())
    fresh = build_vesicle_model(TUBE)
    assert fresh.flow is not shared.flow
    np.testing.assert_array_equal(fresh.operator.velocity, shared.operator.velocity)


def test_flows_at_other_wall_speeds_share_their_stokes_solves(empty, monkeypatch):
    """Stokes flow is linear in v_g: the growing tube's flow and the arrested one's (and
    one at the tip's own v_g) are two flows on one set of solves, each equal to the flow
    solved anew at its speed to round-off; another tube solves its own."""
    growing = build_vesicle_model(TUBE)
    arrested = build_vesicle_model(dataclasses.replace(TUBE, scenario="arrest"))
    slower = build_vesicle_model(TUBE, growth_rate=0.02)
    assert len({id(model.flow) for model in (growing, arrested, slower)}) == 3
    assert growing.flow.parts is arrested.flow.parts is slower.flow.parts
    assert _flow(core_radius=2.0).parts is not growing.flow.parts
    for model, changes in ((arrested, dict(scenario="arrest")), (slower, {})):
        monkeypatch.setattr(build, "_PARTS", type(build._PARTS)())
        monkeypatch.setattr(build, "_FLOWS", type(build._FLOWS)())
        rate = None if changes else 0.02
        alone = build_vesicle_model(dataclasses.replace(TUBE, **changes), growth_rate=rate).flow
        assert alone.parts is not model.flow.parts
        scale = np.abs(alone.solution.velocity).max()
        np.testing.assert_allclose(model.flow.solution.velocity, alone.solution.velocity,
                                   rtol=0, atol=1e-12 * scale)  # fmt: skip
        assert model.flow.force_per_viscosity == pytest.approx(alone.force_per_viscosity,
                                                               rel=1e-12)  # fmt: skip


def test_the_flows_kept_are_bounded(empty, monkeypatch):
    """The oldest flow goes first: the most recently used stay."""
    monkeypatch.setattr(build, "FLOWS_KEPT", 2)
    first = _flow(streaming_speed=1.5)
    second = _flow(streaming_speed=2.0)
    assert _flow(streaming_speed=1.5) is first  # (used again: now the newest)
    _flow(streaming_speed=2.5)
    assert len(build._FLOWS) == 2 and _flow(streaming_speed=1.5) is first
    assert _flow(streaming_speed=2.0) is not second  # (dropped, built anew)
