"""Tests of remeshing the tip in time (part 8, pollenpde.physics.tip.remeshing): the
graded grid is its spline's map, a tip whose features stay keeps its nodes, a thinned
flank draws nodes to it, the state carried onto new nodes keeps the rings' volumes to
round-off and converges with the nodes, and a remeshed run stores, resumes and replays
on its own nodes."""

import dataclasses

import numpy as np
import pytest
from pde import MemoryStorage

from pollenpde import VesicleParameters, WallParameters
from pollenpde.physics.tip import TipParameters, solve_tip
from pollenpde.physics.tip.dome_transport import DomeTransport
from pollenpde.physics.tip.dynamics import TipInTime, WallLaw
from pollenpde.physics.tip.dynamics_parameters import DynamicsParameters
from pollenpde.physics.tip.growing import GrowingTip, grow_tip, steady_tip_in_time
from pollenpde.physics.tip.remeshing import GridFollower, carried_state
from pollenpde.physics.tip.time_run import RemeshWarning

FRESH = TipParameters(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)
#: The fresh tip whose calcium sets the exocytosis past its Hopf point, whose pulse grows;
#: remeshed as soon as its grid is 0.5 % coarser than the one that follows it (far more
#: often than the runs of part 8 would: to test the remeshing, not the pulse).
GROWING_PULSE = DynamicsParameters(
    nodes=100, t_end=200.0, interval=10.0, regulator="calcium-exocytosis", gain=9.0,
    relaxation_time=2.0, perturbation="calcium-step", perturbation_size=0.3,
    remesh_tolerance=0.005,
)  # fmt: skip


@pytest.fixture(scope="module")
def fresh():
    """Part 6's tip under the fresh law, on the apex zone of 2 µm."""
    return solve_tip(WallParameters(), VesicleParameters(spacing=0.4), FRESH)


def _steady(solution, nodes=200, **grid):
    """The fresh tip in time on `nodes` intervals and its discrete steady state."""
    tip = TipInTime(WallLaw.of(solution.mechanics), solution.delivery.deposition,
                    solution.delivery.wall_end, nodes, **grid)  # fmt: skip
    state, tip = tip.steady_state(tip.state_of(solution.mechanics))
    return tip, state


def _thinned(tip, state, depth=0.6, at=10.0, width=0.8):
    """`state` with its wall (τ and m) thinned by `depth` in a Gaussian at s = `at` (µm)."""
    phi, tau, fresh = tip.split(state)
    factor = 1 - depth * np.exp(-0.5 * ((tip.s - at) / width) ** 2)
    return np.concatenate([phi[1:], tau * factor, fresh * factor])


def test_the_graded_grid_is_its_splines_map(fresh):
    """The odd cubic spline through the graded nodes is the cubic s(ξ) itself: its metric
    is L(ε + 3(1 − ε)ξ²), and the same nodes given as `arc_length` make the same tip."""
    tip, state = _steady(fresh)
    xi = np.linspace(0.0, 1.0, tip.nodes + 1)
    exact = tip.length * (0.25 + 3 * 0.75 * xi**2)
    np.testing.assert_allclose(tip.metric, exact, rtol=1e-12)
    again = tip.on_nodes(tip.s)
    np.testing.assert_array_equal(again.rates(state), tip.rates(state))


def test_nodes_that_do_not_rise_to_the_cut_are_refused(fresh):
    tip, _ = _steady(fresh, 20)
    with pytest.raises(ValueError, match="rise from 0 to the cut"):
        tip.on_nodes(tip.s[::-1])
    with pytest.raises(ValueError, match="rise from 0 to the cut"):
        tip.on_nodes(0.5 * tip.s)
    jumping = np.concatenate([np.linspace(0, 0.01, 15), np.linspace(0.02, tip.length, 6)[1:]])
    with pytest.raises(ValueError, match="too uneven"):  # (spacings 7e-4 µm, then 9 µm)
        tip.on_nodes(jumping)


def test_a_tip_whose_features_stay_keeps_its_nodes(fresh):
    """At the state it started from, the grid is the one that follows the tip (to the
    inversion's 1e-6 of a spacing), and no remesh is due."""
    tip, state = _steady(fresh)
    follower = GridFollower(tip, state, 0.25)
    target = follower.target(tip, state)
    assert np.abs(target - tip.s).max() < 1e-6 * np.diff(tip.s).min()
    assert follower.due(tip, state) is None


def test_a_thinned_flank_draws_nodes_to_it(fresh):
    """A wall thinned by 60 % in 0.8 µm at s = 10 µm (where the graded grid is 3.4 times
    coarser than at the pole) is due a remesh whose nodes there are 2.5 times as close
    (measured 2.46), the pole's spacing 15 % wider (the nodes come from the rest)."""
    tip, state = _steady(fresh)
    follower = GridFollower(tip, state, 0.25)
    thinned = _thinned(tip, state)
    assert follower.coarsening(tip, follower.target(tip, thinned)) > 1.0
    nodes = follower.due(tip, thinned)
    spacing = lambda s, at: np.interp(at, s, np.gradient(s))  # noqa: E731
    assert spacing(tip.s, 10.0) / spacing(nodes, 10.0) == pytest.approx(2.46, abs=0.05)
    assert spacing(nodes, 0.0) / spacing(tip.s, 0.0) == pytest.approx(1.15, abs=0.02)
    assert np.all(np.diff(nodes) > 0) and nodes[-1] == tip.length


def test_the_carried_state_keeps_the_rings_volumes_to_round_off(fresh):
    """On the rings' finite volumes, the wall's volume Σ τ_j A_j and the fresh material's
    are the same on the new nodes as on the old to round-off."""
    tip, state = _steady(fresh)
    thinned = _thinned(tip, state)
    new = tip.on_nodes(GridFollower(tip, state, 0.25).target(tip, thinned))
    carried = carried_state(tip, new, thinned)

    def volumes(grid, values):
        moving = grid.kinematics(values)
        area = grid.volumes.integral(2 * np.pi * moving["r"])
        return np.array([np.sum(moving["thickness"] * area), np.sum(moving["fresh"] * area)])

    np.testing.assert_allclose(volumes(new, carried), volumes(tip, thinned), rtol=1e-13)


@pytest.mark.parametrize("balances", ["conservative", "differenced"])
def test_the_carried_state_converges_with_the_nodes(fresh, balances):
    """The steady tip carried onto the nodes that follow its thinned flank and back is
    off its start by an error that falls at second order in N (measured on 100, 200, 400
    nodes: 1.88–1.97 for τ and m, largest within 0.3 µm of the pole, on the rings'
    volumes and on the splines; an even cubic spline of the cumulative volume, ∝ s² at the
    pole, where a monotone cubic's missed the pole's ring by 1.6 % at every N)."""
    errors = []
    for nodes in (100, 200, 400):
        tip, state = _steady(fresh, nodes, balances=balances)
        follower = GridFollower(tip, state, 0.25)
        new = tip.on_nodes(follower.target(tip, _thinned(tip, state)))
        back = carried_state(new, tip, carried_state(tip, new, state))
        errors.append(np.abs(back - state)[nodes:].max() / state[nodes:].max())
    orders = np.log2(np.array(errors[:-1]) / errors[1:])
    assert orders.min() > 1.8


@pytest.fixture(scope="module")
def pulse(fresh):
    """The growing pulse (:data:`GROWING_PULSE`), stored with its nodes, and the same run
    on fixed nodes."""
    setting = steady_tip_in_time(fresh, GROWING_PULSE)
    storage = MemoryStorage()
    remeshed = grow_tip(setting, GROWING_PULSE, storage=storage)
    fixed = dataclasses.replace(GROWING_PULSE, remesh_tolerance=0.0)
    return setting, storage, remeshed, grow_tip(setting, fixed)


def test_a_remeshed_run_is_the_fixed_one_until_it_remeshes(fresh, pulse):
    """Its records are the run's on fixed nodes, exactly, up to its first remesh; after
    its remeshes (12 in 200 s) they are off that run by less than that run is off the
    fixed run on twice the nodes (its grid's error; measured 6.1e-4 and 2.0e-3 of v_g)."""
    _, _, remeshed, fixed = pulse
    times = np.array(remeshed.record.times)
    assert len(remeshed.record.remeshes) > 5 and remeshed.record.remeshes[0] > 0
    first = np.searchsorted(times, remeshed.record.remeshes[0])
    ours, theirs = np.array(remeshed.record.growth_rate), np.array(fixed.record.growth_rate)
    np.testing.assert_array_equal(ours[: first + 1], theirs[: first + 1])
    finer = dataclasses.replace(GROWING_PULSE, remesh_tolerance=0.0, nodes=200)
    finest = np.array(grow_tip(steady_tip_in_time(fresh, finer), finer).record.growth_rate)
    grid_error = np.abs(theirs / finest - 1).max()
    assert 0 < np.abs(ours / theirs - 1).max() < 0.7 * grid_error


def test_a_remeshed_run_stores_its_nodes_and_is_replayed_on_them(pulse):
    """Each stored frame holds the nodes it is on (``arc_length``); the record rebuilt from
    the frames is the run's to round-off, remeshes and all."""
    setting, storage, remeshed, _ = pulse
    nodes = {storage[k]["arc_length"].data.tobytes() for k in range(len(storage))}
    assert len(nodes) == len(remeshed.record.remeshes) + 1
    replayed = GrowingTip.of_frames(setting, storage)
    assert replayed.record.remeshes == remeshed.record.remeshes
    np.testing.assert_allclose(replayed.record.growth_rate, remeshed.record.growth_rate,
                               rtol=1e-12)  # fmt: skip


def test_a_remeshed_run_resumes_on_its_stored_nodes(pulse):
    """Resumed from a stored frame after a remesh, the run starts on that frame's nodes
    and agrees with the unbroken run to ten times its tolerance of 1e-8."""
    setting, storage, remeshed, _ = pulse
    k = int(np.searchsorted(storage.times, remeshed.record.remeshes[0])) + 2
    resumed = grow_tip(setting, GROWING_PULSE, start=(storage.times[k], storage[k]))
    assert not np.array_equal(storage[k]["arc_length"].data, setting.tip.s)  # (remeshed)
    assert resumed.record.times[0] == storage.times[k]
    np.testing.assert_allclose(resumed.record.growth_rate[0], remeshed.record.growth_rate[k],
                               rtol=1e-14)  # fmt: skip
    unbroken = np.array(remeshed.record.growth_rate[k:])
    assert np.abs(np.array(resumed.record.growth_rate) / unbroken - 1).max() < 1e-7


def test_a_remeshed_run_re_solves_the_transport_on_its_new_nodes():
    """With the transport re-solved on the dome, a remesh re-solves it on the new nodes
    (the default tip, 40 nodes, remeshed at a coarsening of 0.1 %: 5 times in 200 s): its
    records stay within 1e-4 of v_g of the run on fixed nodes (measured 4.1e-5)."""
    wall, vesicles, tip = WallParameters(), VesicleParameters(spacing=0.4), TipParameters()
    solution = solve_tip(wall, vesicles, tip)
    transport = DomeTransport(wall, vesicles, tip, solution)
    dynamics = DynamicsParameters(nodes=40, t_end=200.0, interval=20.0, deposition="transport",
                                  remesh_tolerance=0.001)  # fmt: skip
    setting = steady_tip_in_time(solution, dynamics, transport)
    remeshed = grow_tip(setting, dynamics)
    fixed = grow_tip(setting, dataclasses.replace(dynamics, remesh_tolerance=0.0))
    ours, theirs = np.array(remeshed.record.growth_rate), np.array(fixed.record.growth_rate)
    assert len(remeshed.record.remeshes) > 2
    assert 0 < np.abs(ours / theirs - 1).max() < 1e-4


def test_nodes_too_uneven_to_follow_are_kept_with_a_warning(fresh, monkeypatch):
    """Where the nodes that follow the tip would make no smooth grid, the run keeps its
    own and says so, instead of failing or running on a map that turns back."""
    setting = steady_tip_in_time(fresh, GROWING_PULSE)
    pde, state = setting.run, setting.start
    tip = pde.tip
    jumping = np.concatenate([np.linspace(0, 0.01, 90), np.linspace(0.02, tip.length, 12)[1:]])
    follower = GridFollower(tip, state[:-1], 0.005)
    monkeypatch.setattr(follower, "due", lambda *_: jumping)
    with pytest.warns(RemeshWarning, match="keeps its nodes: the nodes are too uneven"):
        assert pde.remeshed(follower, state) is None
