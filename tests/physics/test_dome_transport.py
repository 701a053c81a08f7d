"""Tests of the tip in time with its transport re-solved on the moving dome (part 8,
pollenpde.physics.tip.dome_transport): its steady tip is its own transport's fixed point,
it stays there, a resumed run takes the unbroken run's steps, and a dome the transport
cannot serve ends the run as an outcome."""

import numpy as np
import pytest
from pde import MemoryStorage

from pollenpde import VesicleParameters, WallParameters
from pollenpde.physics.tip import TipParameters, solve_tip
from pollenpde.physics.tip.dome_transport import COUPLED_TOLERANCE, DomeTransport
from pollenpde.physics.tip.dynamics_parameters import DynamicsParameters
from pollenpde.physics.tip.growing import grow_tip, steady_tip_in_time
from pollenpde.physics.wall.deposition import NoTipError

WALL, COARSE, TIP = WallParameters(), VesicleParameters(spacing=0.4), TipParameters()
#: The grid and balances on which these numbers were measured (the defaults until the
#: rings on the graded grid; docs/model.md, part 8).
EVEN_DIFFERENCED = dict(pole_spacing=1.0, balances="differenced")


@pytest.fixture(scope="module")
def part6():
    """Part 6's default tip and its transport, to be re-solved on the dome in time."""
    solution = solve_tip(WALL, COARSE, TIP)
    return solution, DomeTransport(WALL, COARSE, TIP, solution)


def _setting(part6, **dynamics):
    """The steady tip in time whose transport is re-solved (60 nodes), and its dynamics."""
    solution, transport = part6
    dynamics = DynamicsParameters(**EVEN_DIFFERENCED, nodes=60, deposition="transport", **dynamics)
    return steady_tip_in_time(solution, dynamics, transport), dynamics


@pytest.fixture(scope="module")
def unperturbed(part6):
    """The re-solved tip started on its steady tip, for 10 a/v_g recorded every 100 s."""
    return _setting(part6, perturbation="none", t_end=2700.0, interval=100.0)


@pytest.fixture(scope="module")
def pulsed(part6):
    """The re-solved tip after the default exocytosis pulse, 600 s recorded every 50 s."""
    return _setting(part6, t_end=600.0, interval=50.0)


def test_the_transport_delivers_part_6s_deposition_to_part_6s_dome(part6):
    """The dome of part 6's own meridian, sampled as in time, is part 6's dome, and gets
    part 6's R(s) exactly (the same transport, zone and zone end as part 6's loop)."""
    solution, transport = part6
    shape = solution.shape
    dome = transport.dome(shape.s, shape.phi, shape.r)
    np.testing.assert_array_equal(dome.r, shape.r)
    s = np.linspace(0.0, solution.delivery.wall_end, 300)
    delivered = transport.delivery(dome).deposition(s)
    np.testing.assert_array_equal(delivered, solution.delivery.deposition(s))


def test_the_steady_tip_is_its_own_transports_fixed_point(part6, unperturbed):
    """Under the R(s) its own dome gets, the tip is steady, and that R is the transport's
    on its dome to the tolerance; it stays near part 6's (measured at 60 nodes: a off by
    4.7e-4, v_g by 4.0e-4: the grid's error)."""
    setting, _ = unperturbed
    tip, state, transport = setting.tip, setting.steady, setting.run.transport
    again = transport.deposition(tip, state)
    assert np.abs(again - tip.deposition).max() < 10 * COUPLED_TOLERANCE * again.max()
    assert np.abs(tip.rates(state)).max() < 1e-9 * tip.deposition.max()
    moving = tip.kinematics(state)
    solution = part6[0]
    assert moving["r"][-1] == pytest.approx(solution.mechanics.radius, rel=1e-3)
    assert moving["growth_rate"] == pytest.approx(solution.growth_rate, rel=1e-3)
    # R follows the dome only: the secretion law's thickness scale stays an exact zero mode
    assert abs(setting.spectrum[0]) < 1e-8 and setting.leading_eigenvalue.real < 0


def test_the_transport_answering_the_dome_slows_the_tips_return(part6, unperturbed):
    """R's response to the dome changes the default tip's spectrum (measured at 60 nodes):
    its slowest mode −3.7e-4 1/s against the carried R's −5.8e-3, and a damped pair
    −4.0e-3 ± 0.0116i 1/s (T = 540 s) where the carried spectrum's three rightmost are real."""
    setting, _ = unperturbed
    carried = steady_tip_in_time(
        part6[0], DynamicsParameters(**EVEN_DIFFERENCED, nodes=60, perturbation="none")
    )
    assert carried.leading_eigenvalue.real == pytest.approx(-5.8e-3, rel=0.05)
    assert setting.leading_eigenvalue.real == pytest.approx(-3.7e-4, rel=0.2)
    pairs = setting.spectrum[np.abs(setting.spectrum.imag) > 1e-6]
    slowest = pairs[np.argmax(pairs.real)]
    assert slowest.real == pytest.approx(-4.0e-3, rel=0.1)
    assert abs(slowest.imag) == pytest.approx(0.0116, rel=0.05)
    assert np.all(carried.spectrum[:3].imag == 0)


def test_started_on_its_steady_tip_the_re_solved_run_stays(unperturbed):
    """Unperturbed, over 10 a/v_g with R(s) re-solved every 100 s, the shape and v_g stay
    within 1e-4 (measured 6e-8 at 100 nodes over 3000 s)."""
    setting, dynamics = unperturbed
    run = grow_tip(setting, dynamics)
    rates = np.array(run.record.growth_rate)
    assert run.outcome == "steady"
    assert np.abs(rates / setting.growth_rate - 1).max() < 1e-4
    radii = np.array(run.record.radius)
    assert np.abs(radii / radii[0] - 1).max() < 1e-4


def test_a_resumed_run_re_solves_the_same_deposition_and_takes_the_same_steps(pulsed):
    """Resumed from a stored record, the run re-solves R(s) on that record's dome, as the
    unbroken run did there, and continues to its records to 1e-12."""
    setting, dynamics = pulsed
    storage = MemoryStorage()
    whole = grow_tip(setting, dynamics, storage=storage)
    k = 5
    resumed = grow_tip(setting, dynamics, start=(storage.times[k], storage[k]))
    np.testing.assert_allclose(resumed.record.growth_rate, whole.record.growth_rate[k:],
                               rtol=1e-12)  # fmt: skip
    np.testing.assert_allclose(resumed.record.pole_thickness, whole.record.pole_thickness[k:],
                               rtol=1e-12)  # fmt: skip


def test_a_dome_the_transport_cannot_serve_ends_the_run_as_no_tip(pulsed, monkeypatch):
    """A transport that fails at the record of 150 s (jammed, as a dome that outgrew the
    tube would be) ends the run there as the outcome "no tip" with its time."""
    setting, dynamics = pulsed
    solve = DomeTransport.deposition
    calls = []

    def failing(self, tip, state):
        calls.append(1)
        if len(calls) == 4:  # (the records at 0, 50, 100 s are served)
            raise NoTipError("the transport is jammed on this dome", reason="jammed")
        return solve(self, tip, state)

    monkeypatch.setattr(DomeTransport, "deposition", failing)
    run = grow_tip(setting, dynamics)
    assert (run.outcome, run.outcome_time) == ("no tip", 150.0)
    assert run.record.times == [0.0, 50.0, 100.0]


def test_a_tip_with_no_steady_state_under_its_transport_says_so():
    """The fresh law's tip (apex zone of 2 µm) on 60 nodes: on the way to its own
    transport's fixed point the transport jams at packing (measured: φ = 0.636); the run
    is refused with that reason, not a traceback."""
    fresh = TipParameters(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)
    solution = solve_tip(WALL, COARSE, fresh)
    transport = DomeTransport(WALL, COARSE, fresh, solution)
    dynamics = DynamicsParameters(
        **EVEN_DIFFERENCED, nodes=60, deposition="transport", perturbation="none"
    )
    with pytest.raises(NoTipError, match="jammed") as refused:
        steady_tip_in_time(solution, dynamics, transport)
    assert refused.value.reason == "jammed"


def test_a_transport_is_asked_for_or_refused(part6):
    solution, transport = part6
    with pytest.raises(ValueError, match="needs transport"):
        steady_tip_in_time(
            solution, DynamicsParameters(**EVEN_DIFFERENCED, nodes=60, deposition="transport")
        )
    with pytest.raises(ValueError, match="takes no transport"):
        steady_tip_in_time(solution, DynamicsParameters(**EVEN_DIFFERENCED, nodes=60), transport)


@pytest.mark.slow
def test_the_phases_are_those_of_the_mode_the_transport_makes_leading():
    """The fresh tip with calcium setting the exocytosis (χ = 3, τ_C = 2 s) on 100 nodes:
    under the carried R its leading eigenvalue is real (measured +0.00807 1/s), under its
    re-solved transport a pair (+0.01205 ± 0.0538i 1/s). The onset's phases are the pair's,
    its period 2π/Im λ, where they raised an error that the leading eigenvalue is real (the
    regulated tip's own, without the transport's response)."""
    fresh = TipParameters(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)
    solution = solve_tip(WALL, COARSE, fresh)
    transport = DomeTransport(WALL, COARSE, fresh, solution)
    dynamics = DynamicsParameters(**EVEN_DIFFERENCED, nodes=100, deposition="transport", gain=3.0,
                                  regulator="calcium-exocytosis", relaxation_time=2.0)  # fmt: skip
    setting = steady_tip_in_time(solution, dynamics, transport)
    own = setting.regulated.leading_eigenvalue(setting.steady)
    assert own.imag == 0 and setting.leading_eigenvalue.imag != 0
    period = 2 * np.pi / abs(setting.leading_eigenvalue.imag)
    assert setting.phases["period"] == pytest.approx(period, rel=1e-9)
    assert setting.phases["growth_rate_of_eigenvalue"] == pytest.approx(
        setting.leading_eigenvalue.real, rel=1e-9
    )
