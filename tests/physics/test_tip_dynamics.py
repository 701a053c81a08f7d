"""Tests of the tip in time (part 8, pollenpde.physics.tip.dynamics): its steady limit is
part 6's, its symmetries are exact, the frozen apex is the pole formula's saddle, and
its spectrum says how the tip departs."""

import dataclasses
import itertools
import types

import numpy as np
import pytest
from pde import MemoryStorage
from scipy import linalg

from pollenpde import VesicleParameters, WallParameters
from pollenpde.physics.growth import Kymograph, analyse_growth, growth_summary
from pollenpde.physics.tip import TipParameters, solve_tip
from pollenpde.physics.tip.dynamics import (
    TipInTime,
    WallLaw,
    differenced,
    frozen_apex,
)
from pollenpde.physics.tip.dynamics_parameters import DynamicsParameters
from pollenpde.physics.tip.growing import (
    _course,
    _lag,
    grow_tip,
    growing_summary,
    steady_tip_in_time,
)
from pollenpde.physics.tip.microscope import Microscope
from pollenpde.physics.tip.regulator import RegulatedTip, Regulator, hopf_point, onset_phases
from pollenpde.physics.tip.time_run import DynamicTipPDE, solve_in_time

COARSE = VesicleParameters(spacing=0.4)
#: The fresh law's tip of part 6 (its radius held: the law's predicted one is unstable).
FRESH = TipParameters(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)


def _grid(solution, nodes, pole_spacing=1.0, balances="differenced"):
    """The tip in time on `nodes` intervals to the modelled wall's cut (graded to the
    `pole_spacing`; by default the even grid and the differenced balances, on which the
    numbers of these tests were measured), and part 6's steady state on it."""
    tip = TipInTime(WallLaw.of(solution.mechanics), solution.delivery.deposition,
                    solution.delivery.wall_end, nodes, pole_spacing, balances)  # fmt: skip
    return tip, tip.state_of(solution.mechanics)


@pytest.fixture(scope="module")
def secretion():
    """Part 6's default tip (the secretion law with a fluidity zone)."""
    return solve_tip(WallParameters(), COARSE, TipParameters())


@pytest.fixture(scope="module")
def fresh():
    """Part 6's tip under the fresh law, on the apex zone of 2 µm."""
    return solve_tip(WallParameters(), COARSE, FRESH)


def test_a_start_that_is_steady_to_round_off_is_its_steady_state(fresh):
    """Newton's steps from a discrete steady state leave its rates at round-off, which
    grows as N² (two differences; 1.9e-11 of max R at 200 nodes, where a floor of 1e-11
    called the fresh tip's own steady state 'no steady state', and so broke its transport
    re-solved on the dome)."""
    tip = TipInTime(WallLaw.of(fresh.mechanics), fresh.delivery.deposition,
                    fresh.delivery.wall_end, 200)  # fmt: skip
    state, steady = tip.steady_state(tip.state_of(fresh.mechanics))
    again, _ = steady.steady_state(state)
    np.testing.assert_allclose(again, state, rtol=1e-9)


def test_a_singular_newton_step_is_no_steady_state_with_its_reason(secretion):
    """A start Newton's method cannot step from (here a thickness that is not a number)
    is a RuntimeError that says so, not a linear-algebra error."""
    tip, start = _grid(secretion, 20)
    broken = start.copy()
    broken[tip.nodes + 3] = np.nan
    with pytest.raises(RuntimeError, match="no steady state near its start: Newton's step 1"):
        tip.steady_state(broken)


@pytest.mark.slow
def test_the_steady_limit_is_part_6s_tip_at_second_order(secretion):
    """∂t = 0 gives back part 6: the discrete steady state's radius and the factor on Φ
    (the discrete eigenvalue Π) approach part 6's at order 1.7–1.9 (measured: a off by
    2.1e-4, 6.6e-5 and 2.2e-5 relative at N = 100, 200 and 400; the factor by 8.6e-4,
    2.3e-4 and 5.9e-5)."""
    shape = secretion.mechanics
    errors, factors = [], []
    for nodes in (100, 200):
        tip, start = _grid(secretion, nodes)
        state, steady = tip.steady_state(start)
        assert np.abs(steady.rates(state)).max() < 1e-8 * np.abs(tip.rates(start)).max()
        moving = steady.kinematics(state)
        errors.append(abs(moving["r"][-1] / shape.radius - 1))
        factors.append(abs(steady.law.fluidity_scale - 1))
        assert moving["growth_rate"] == pytest.approx(shape.growth_rate, rel=1e-3)
        # a steady tip's wall does not move along its normal: part 6's V_n = 0, W = V_s
        assert np.abs(moving["normal_speed"]).max() < 1e-9 * shape.growth_rate
    assert errors[1] < 1e-4 and factors[1] < 3e-4
    assert np.log2(errors[0] / errors[1]) > 1.5 and np.log2(factors[0] / factors[1]) > 1.5


def test_a_grid_graded_to_the_pole_converges_faster(secretion):
    """ε = 0.5 (the pole's spacing half the even one, the cut's twice): the steady v_g is
    off part 6's by 6.7e-4 and 1.6e-4 at N = 50 and 100 (even grid: 1.6e-3, 4.3e-4), and
    the leading eigenvalue moves by 4e-4 of itself from 50 to 100 nodes (even: 6e-3)."""
    rows = {}
    for spacing in (1.0, 0.5):
        for nodes in (50, 100):
            tip, start = _grid(secretion, nodes, spacing)
            state, steady = tip.steady_state(start)
            rate = steady.kinematics(state)["growth_rate"]
            rows[spacing, nodes] = (abs(rate / secretion.mechanics.growth_rate - 1),
                                    steady.leading_eigenvalue(state).real)  # fmt: skip
    for nodes in (50, 100):
        assert rows[0.5, nodes][0] < 0.5 * rows[1.0, nodes][0]
    assert rows[0.5, 100][0] < 2e-4
    moved = {
        spacing: abs(rows[spacing, 100][1] / rows[spacing, 50][1] - 1) for spacing in (1.0, 0.5)
    }
    assert moved[0.5] < 1e-3 < moved[1.0]


def test_the_secretion_laws_thickness_scale_is_an_exact_neutral_mode(secretion):
    """τ → λτ, V → V/λ: the rates of φ scale by 1/λ, those of τ not at all; the spectrum
    has the eigenvalue 0 there, with the eigenvector (0, τ)."""
    tip, start = _grid(secretion, 100)
    state, steady = tip.steady_state(start)
    scaled = state.copy()
    scaled[tip.nodes :] *= 1.5
    base, moved = steady.rates(start), steady.rates(np.where(np.arange(len(start)) < tip.nodes,
                                                             start, 1.5 * start))  # fmt: skip
    np.testing.assert_allclose(moved[: tip.nodes], base[: tip.nodes] / 1.5, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(moved[tip.nodes :], base[tip.nodes :], rtol=1e-9, atol=1e-15)
    assert np.abs(steady.rates(scaled)).max() < 1e-8 * np.abs(tip.rates(start)).max()
    values, vectors = linalg.eig(steady.jacobian(state))
    neutral = np.argmin(np.abs(values))
    assert abs(values[neutral]) < 1e-8
    direction = np.concatenate([np.zeros(tip.nodes), state[tip.nodes :]])
    cosine = abs(direction @ vectors[:, neutral]) / np.linalg.norm(direction)
    assert cosine == pytest.approx(1.0, abs=1e-6)


def test_the_wall_budget_closes_to_the_grids_second_order_error(secretion):
    """d/dt ∫τ dA = ∫R dA − the cut's outflow, evaluated on the rates at part 6's steady
    tip: the balances are differenced (upwind), not conserved, so the budget misses by
    the grid's error, 3.4e-4, 9.4e-5, 2.4e-5 of the deposition at 100, 200, 400 nodes
    (order 1.9–2.0); the issue's 1e-8 needs a conservative scheme (docs/model.md)."""
    errors = []
    for nodes in (100, 200):
        tip, start = _grid(secretion, nodes)
        state, steady = tip.steady_state(start)
        wall, fresh = steady.budget_errors(steady.kinematics(state))
        assert fresh is None
        errors.append(wall)
    assert errors[0] == pytest.approx(3.4e-4, rel=0.1)
    assert errors[0] / errors[1] > 3.4  # (order ≥ 1.75)


@pytest.mark.parametrize("balances", ["differenced", "conservative"])
@pytest.mark.parametrize(
    "law, regulator, pole_spacing",
    [("secretion", None, 1.0), ("secretion", "calcium-exocytosis", 0.5), ("fresh", None, 0.3),
     ("fresh", "calcium-exocytosis", 1.0), ("fresh", "calcium-hardening", 0.5)],
)  # fmt: skip
def test_the_compiled_rates_are_the_numpy_references(
    law, regulator, pole_spacing, balances, secretion, fresh
):
    """py-pde's numba backend (make_evolution_rate) gives the numpy reference's rates
    (evolution_rate) to round-off, with the balances differenced and as the rings' finite
    volumes, on even and graded grids, off the steady state (each entry of the state
    moved by 1e-3 of itself), with φ's rate at the pole 0 and the calcium's uniform."""
    solution = fresh if law == "fresh" else secretion
    tip = TipInTime(WallLaw.of(solution.mechanics), solution.delivery.deposition,
                    solution.delivery.wall_end, 60, pole_spacing, balances)  # fmt: skip
    state, steady = tip.steady_state(tip.state_of(solution.mechanics))
    regulated = None
    if regulator:
        setting = Regulator(regulator, gain=9.0, relaxation_time=2.0)
        regulated, state = RegulatedTip.at_steady(steady, state, setting)
    moved = state * (1 + 1e-3 * np.random.default_rng(5).standard_normal(state.shape))
    pde = DynamicTipPDE(steady, regulated)
    fields = pde.state_of(moved)
    reference = pde.evolution_rate(fields).data
    compiled = pde.make_pde_rhs(fields, backend="numba")(fields.data, 0.0)
    assert np.abs(reference).max() > 0
    np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
    assert compiled[0, 0] == 0
    if regulator:
        assert np.all(compiled[-1] == compiled[-1, 0])


def _rings(solution, nodes, pole_spacing=1.0):
    """The tip in time with the rings' finite volumes, and its discrete steady state."""
    tip = TipInTime(WallLaw.of(solution.mechanics), solution.delivery.deposition,
                    solution.delivery.wall_end, nodes, pole_spacing, "conservative")  # fmt: skip
    return tip.steady_state(tip.state_of(solution.mechanics))


def test_the_rings_conserve_the_wall_and_its_fresh_material_to_round_off(fresh):
    """balances = "conservative": over 600 s after a pulse of exocytosis (the fresh tip
    departs along its saddle), both budgets close at every record to round-off (measured
    2.4e-16 and 5.6e-18 of the deposition), where the differenced balances miss them by
    the grid's error (6.7e-3 and 2.0e-3)."""
    errors = {}
    for balances in ("conservative", "differenced"):
        dynamics = DynamicsParameters(nodes=100, t_end=600.0, interval=10.0, balances=balances)
        record = grow_tip(steady_tip_in_time(fresh, dynamics), dynamics).record
        errors[balances] = (record.budget_error(), record.budget_error(fresh=True))
    assert max(errors["conservative"]) < 1e-13
    assert min(errors["differenced"]) > 1e-4


def test_the_rings_converge_at_second_order_to_the_differenced_tip(secretion):
    """The rings' steady tip and spectrum approach part 6's at order 2 (measured: a off by
    7.6e-3, 1.9e-3, 4.8e-4 and the leading eigenvalue −5.6676, −5.7125, −5.7236e-3 1/s at
    N = 50, 100, 200 on the even grid, where the differenced balances' approaches at
    order 1.2), and the two schemes' eigenvalues agree to the grid's error (0.26 % at
    200)."""
    radius, leading = [], []
    for nodes in (50, 100, 200):
        state, tip = _rings(secretion, nodes)
        radius.append(tip.kinematics(state)["r"][-1] / secretion.mechanics.radius - 1)
        leading.append(tip.leading_eigenvalue(state).real)
    for values in (radius, np.diff(leading)):
        orders = np.log2(np.abs(values[:-1]) / np.abs(values[1:]))
        assert np.all((orders > 1.8) & (orders < 2.3))
    differenced, start = _grid(secretion, 200)
    state, steady = differenced.steady_state(start)
    assert leading[-1] == pytest.approx(steady.leading_eigenvalue(state).real, rel=5e-3)


def test_a_scheme_of_the_balances_is_named():
    with pytest.raises(ValueError, match="balances must be one of"):
        TipInTime(WallLaw(0.2, 0.5, lambda s: s), lambda s: s, 10.0, 20, balances="fluxes")


def test_the_fresh_laws_symmetry_is_exact(fresh):
    """(t, k, V, τ, m) → (t/α, αk, αV, τ/α, m/α): at k → 2k and (φ, τ/2, m/2) the rates of
    φ double and those of τ and m stay, so T·k and λ = v̄T do not depend on k."""
    tip, start = _grid(fresh, 100)
    faster = tip.with_law(dataclasses.replace(tip.law, hardening_rate=2 * tip.law.hardening_rate))
    halved = np.concatenate([start[: tip.nodes], 0.5 * start[tip.nodes :]])
    base, moved = tip.rates(start), faster.rates(halved)
    np.testing.assert_allclose(moved[: tip.nodes], 2 * base[: tip.nodes], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(moved[tip.nodes :], base[tip.nodes :], rtol=1e-9, atol=1e-15)
    assert faster.kinematics(halved)["growth_rate"] == pytest.approx(
        2 * tip.kinematics(start)["growth_rate"], rel=1e-12
    )


def test_the_frozen_apex_is_the_pole_formulas_saddle(fresh):
    """With the shape frozen, the rightmost eigenvalue of τ, m is the pole formula's
    (MODEL.md part 8; measured: equal to 1e-10): the pole's equations do not see the rest
    of the wall (nothing is carried past the pole). Its determinant R k²/(R − c) < 0."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    moving = steady.kinematics(state)
    apex = frozen_apex(steady.law, steady.deposition[0], moving["kappa_s"][0])
    assert apex["thickness"] == pytest.approx(moving["thickness"][0], rel=1e-9)
    assert apex["fraction"] == pytest.approx(moving["fresh"][0] / moving["thickness"][0], rel=1e-9)
    rate, k = steady.deposition[0], steady.law.hardening_rate
    c = rate / apex["fraction"]
    assert np.linalg.det(apex["jacobian"]) == pytest.approx(rate * k**2 / (rate - c), rel=1e-9)
    assert apex["eigenvalues"][0] > 0 > apex["eigenvalues"][1]  # a saddle
    rightmost = steady.frozen_spectrum(state)[0]
    assert rightmost.real == pytest.approx(apex["eigenvalues"][0], rel=1e-3)
    assert rightmost.imag == 0


@pytest.mark.slow
def test_the_default_tip_is_stable_and_its_spectrum_converges_in_the_nodes(secretion):
    """The secretion law's steady tip: its rightmost eigenvalue (the neutral thickness scale
    left out) is real and negative, −5.74e-3 1/s at 100 and 200 nodes (to 0.3 %): the tip
    relaxes in 175 s, without oscillating."""
    leading = []
    for nodes in (100, 200):
        tip, start = _grid(secretion, nodes)
        state, steady = tip.steady_state(start)
        leading.append(steady.leading_eigenvalue(state))
    assert leading[1].real < 0 and leading[1].imag == 0
    assert leading[1].real == pytest.approx(leading[0].real, rel=5e-3)
    assert leading[1].real == pytest.approx(-5.74e-3, rel=0.02)


@pytest.mark.parametrize("width, leading", [(3.0, -7.97e-3), (6.0, -1.122e-2)])
def test_the_secretion_laws_tip_is_stable_at_other_fluidity_zones(width, leading):
    """w_Φ = 3 and 6 µm (a = 4.04 and 8.71 µm): part 6's tip relaxes, its rightmost
    eigenvalue real and negative, as at the default 4.1 µm (−5.75e-3 1/s); the map over
    w_Φ = 2.5–6 µm in docs/model.md has no pulse either."""
    parameters = dataclasses.replace(TipParameters(), fluidity_width=width)
    solution = solve_tip(WallParameters(), COARSE, parameters)
    tip, start = _grid(solution, 100)
    state, steady = tip.steady_state(start)
    value = steady.leading_eigenvalue(state)
    assert value.imag == 0 and value.real == pytest.approx(leading, rel=0.02)


def test_the_fresh_tip_is_a_saddle_of_its_own(fresh):
    """Under the fresh law the whole tip is unstable, faster than its frozen apex: the
    shape's response does not stabilise the saddle (leading 0.0155 against 0.0135 1/s at
    100 nodes, 0.0153 against 0.0134 at 200), and the eigenvalue is real: the tip departs
    without pulsing."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    leading = steady.leading_eigenvalue(state)
    frozen = steady.frozen_spectrum(state)[0].real
    assert leading.imag == 0 and leading.real > frozen > 0
    assert leading.real == pytest.approx(0.01545, rel=0.01)


#: The default grid and balances, and those on which part 8 was first measured.
SCHEMES = pytest.mark.parametrize("grid", [(0.25, "conservative"), (1.0, "differenced")])


@pytest.mark.slow
@SCHEMES
def test_an_unstable_tip_departs_at_its_leading_eigenvalue(fresh, grid):
    """Perturbed along its leading eigenvector by 1e-6, the fresh law's tip departs at
    the eigenvalue's rate to 5 % (measured on the even grid: 0.015 %), in time, by the
    implicit method of lines with error control, on the default grid and on the even."""
    tip, start = _grid(fresh, 100, *grid)
    state, steady = tip.steady_state(start)
    values, vectors = linalg.eig(steady.jacobian(state))
    lead = np.argmax(values.real)
    direction = vectors[:, lead].real / np.abs(vectors[:, lead].real).max()
    rate = values[lead].real
    end = 3 / rate
    _, record = solve_in_time(steady, state + 1e-6 * np.abs(state).max() * direction, end,
                              end / 30, tolerance=1e-10)  # fmt: skip
    pole = steady.kinematics(state)["thickness"][0]
    departure = np.abs(np.array(record.pole_thickness) - pole)
    measured = np.polyfit(record.times[5:], np.log(departure[5:]), 1)[0]
    assert measured == pytest.approx(rate, rel=0.05)


@pytest.mark.slow
@SCHEMES
def test_started_on_part_6s_tip_the_stable_tip_stays(secretion, grid):
    """Started on part 6's tip (interpolated on 400 nodes), over 10 a/v_g the radius stays
    within 1e-4 of part 6's and τ∞ v_g (what the neutral thickness scale leaves set: part
    6's thickness × growth rate) within 1e-4 (measured on the even grid: 9.7e-5 and
    6.2e-6), on the default grid and on the even. v_g itself settles 1.06e-4 off on the
    even grid: the start's τ is 1e-4 off part 6's at the meridian's end, and the
    thickness scale keeps what it is given."""
    shape = secretion.mechanics
    tip, start = _grid(secretion, 400, *grid)
    _, steady = tip.steady_state(start)  # (the law's discrete Π)
    end = 10 * shape.radius / shape.growth_rate
    final, record = solve_in_time(steady, start, end, end / 20)
    assert np.max(np.abs(np.array(record.radius) / shape.radius - 1)) < 1e-4
    moving = steady.kinematics(final)
    flux = moving["thickness"][-1] * moving["growth_rate"]
    assert flux == pytest.approx(shape.mass_flux, rel=1e-4)


def test_a_regulator_without_gain_adds_only_its_own_relaxation(fresh):
    """χ = 0: the calcium follows the growth but changes nothing, so the regulated
    spectrum is the tip's and −1/τ_C (exactly: the calcium's column is zero)."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    regulated, augmented = RegulatedTip.at_steady(steady, state, Regulator(gain=0.0))
    assert np.abs(regulated.rates(augmented)).max() < 1e-8 * np.abs(tip.rates(start)).max()
    values = linalg.eigvals(differenced(regulated.rates, augmented))
    assert values.real.max() == pytest.approx(steady.leading_eigenvalue(state).real, rel=1e-6)
    assert np.min(np.abs(values + 1 / 7.0)) < 1e-9


def test_calcium_hardening_stabilises_the_fresh_saddle(fresh):
    """χ = 3, τ_C = 7 s, δ = 0.1: a faster pole raises the calcium, which hardens the wall
    and slows it; the fresh law's saddle (+0.0152 1/s at 100 nodes) becomes a stable node
    (measured −3.3e-3 1/s), without a pulse."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    regulated, augmented = RegulatedTip.at_steady(steady, state, Regulator())
    leading = regulated.leading_eigenvalue(augmented)
    assert leading.imag == 0 and leading.real == pytest.approx(-3.3e-3, rel=0.05)


def test_bad_regulators_are_refused(secretion):
    tip, _ = _grid(secretion, 20)
    with pytest.raises(ValueError, match="the secretion law has none"):
        RegulatedTip(tip, Regulator("calcium-hardening"), 0.01)
    with pytest.raises(ValueError, match="relaxation_time must be"):
        Regulator(relaxation_time=-4.0)
    with pytest.raises(ValueError, match="gain must be > -1"):
        Regulator(gain=-1.0)
    with pytest.raises(ValueError, match="kind must be one of"):
        Regulator(kind="calcium")


def test_the_fresh_laws_symmetry_holds_with_its_calcium(fresh):
    """With the calcium's relaxation τ_C → τ_C/α as well (its switch reads ε̇_A/ε̇*, both
    scaled by α), the regulated tip at αk and (φ, τ/α, m/α) has α times the spectrum: T·k
    and λ stay under any regulator (α = 2; exocytosis, χ = 10, τ_C = 2 s)."""
    tip, start = _grid(fresh, 60)
    state, steady = tip.steady_state(start)
    faster = steady.with_law(
        dataclasses.replace(steady.law, hardening_rate=2 * steady.law.hardening_rate)
    )
    halved, doubled = faster.steady_state(
        np.concatenate([state[: tip.nodes], 0.5 * state[tip.nodes :]])
    )
    np.testing.assert_allclose(halved[tip.nodes :], 0.5 * state[tip.nodes :], rtol=1e-8)
    setting = Regulator("calcium-exocytosis", gain=10.0, relaxation_time=2.0)
    slow = RegulatedTip.at_steady(steady, state, setting)
    fast = RegulatedTip.at_steady(
        doubled, halved, dataclasses.replace(setting, relaxation_time=1.0)
    )
    base, scaled = slow[0].spectrum(slow[1])[:4], fast[0].spectrum(fast[1])[:4]
    np.testing.assert_allclose(np.sort_complex(scaled), 2 * np.sort_complex(base), rtol=1e-5)


def test_calcium_driven_exocytosis_makes_the_fresh_tip_pulse(fresh):
    """τ_C = 2 s, δ = 0.1: calcium that sets the exocytosis stabilises the fresh saddle at
    χ = 5 (on 100 nodes; at 200 it is just unstable there, +4.8e-5 1/s), and at χ_H = 7.62
    a complex pair crosses the axis with the period 195 s at onset; there the calcium
    leads growth by 17 s and the pole's thickness lags it by 18 s (observed: calcium a few
    s behind, the wall ahead)."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    setting = Regulator("calcium-exocytosis", relaxation_time=2.0)
    stable = RegulatedTip.at_steady(steady, state, dataclasses.replace(setting, gain=5.0))
    assert stable[0].leading_eigenvalue(stable[1]).real < 0
    gain, crossing = hopf_point(steady, state, setting, 5.0, 10.0, 16, along="gain")
    assert gain == pytest.approx(7.62, rel=0.01)
    assert 2 * np.pi / abs(crossing.imag) == pytest.approx(195.0, rel=0.01)
    onset = dataclasses.replace(setting, gain=gain)
    phases = onset_phases(*RegulatedTip.at_steady(steady, state, onset))
    assert phases["calcium"] == pytest.approx(-16.7, abs=0.5)
    assert phases["pole_thickness"] == pytest.approx(17.6, abs=0.5)


@pytest.mark.slow
def test_the_fresh_tip_with_slow_calcium_has_a_hopf_point(fresh):
    """χ = 10, δ = 0.1: a complex pair crosses the axis at τ_C = 152 s with the period 497 s
    at onset: the wall and its calcium pulse only with a calcium 15 times slower than
    measured, and then with λ = v̄T = 35 µm a cycle."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    time, crossing = hopf_point(steady, state, Regulator(gain=10.0), 60.0, 200.0, 14)
    assert time == pytest.approx(152.0, rel=0.03)
    assert 2 * np.pi / abs(crossing.imag) == pytest.approx(497.0, rel=0.02)
    with pytest.raises(ValueError, match="no crossing"):
        hopf_point(steady, state, Regulator(gain=10.0), 2.0, 60.0)


@pytest.mark.slow
def test_the_oscillations_phases_follow_from_its_eigenvector(fresh):
    """At χ = 10, τ_C = 200 s the leading pair λ = σ + iω is complex: the calcium relaxes to
    the pole's areal strain rate at τ_C, so along the mode it lags it by exactly
    arg(1 + λτ_C)/ω (arctan(ωτ_C)/ω at onset), and the pole's thickness leads the growth
    (measured at the Hopf point τ_C = 156 s: calcium 107 s behind growth, the pole's
    thickness 190 s ahead, T = 510 s)."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    setting = Regulator(gain=10.0, relaxation_time=200.0)
    regulated, augmented = RegulatedTip.at_steady(steady, state, setting)
    phases = onset_phases(regulated, augmented)
    omega = 2 * np.pi / phases["period"]
    mode = phases["growth_rate_of_eigenvalue"] + 1j * omega
    behind = phases["calcium"] - phases["areal_strain_rate"]
    assert behind == pytest.approx(np.angle(1 + mode * 200.0) / omega, rel=1e-3)
    assert phases["calcium"] > 0 > phases["pole_thickness"]
    with pytest.raises(ValueError, match="is real: no oscillation"):
        onset_phases(*RegulatedTip.at_steady(steady, state, Regulator()))


@pytest.mark.slow
def test_a_regulated_tip_oscillates_in_time_as_its_spectrum_says(fresh):
    """χ = 10, τ_C = 200 s, perturbed along its leading complex pair: in time (the calcium a
    py-pde field beside the wall's) the calcium oscillates with the pair's period and
    grows at its real part, each to 1 % (measured: 618.71 s against 618.67 s, 1.6997e-3
    against 1.7002e-3 1/s over three periods)."""
    tip, start = _grid(fresh, 100)
    state, steady = tip.steady_state(start)
    setting = Regulator(gain=10.0, relaxation_time=200.0)
    regulated, augmented = RegulatedTip.at_steady(steady, state, setting)
    values, vectors = linalg.eig(differenced(regulated.rates, augmented))
    lead = np.argmax(values.real)
    direction = vectors[:, lead].real / np.abs(vectors[:, lead].real).max()
    period = 2 * np.pi / abs(values[lead].imag)
    _, record = solve_in_time(steady, augmented + 1e-5 * np.abs(augmented).max() * direction,
                              2 * period, period / 40, 1e-10, regulated)  # fmt: skip
    calcium, times = np.array(record.calcium) - 1, np.array(record.times)
    turns = np.flatnonzero(np.diff(np.sign(calcium)))
    crossings = times[turns] - calcium[turns] * np.diff(times)[turns] / np.diff(calcium)[turns]
    assert 2 * np.mean(np.diff(crossings)) == pytest.approx(period, rel=0.01)
    peaks = [np.abs(calcium[(times >= a) & (times < b)]).max()
             for a, b in itertools.pairwise(crossings)]  # fmt: skip
    growth = np.log(peaks[-1] / peaks[0]) / (crossings[-2] - crossings[0])
    assert growth == pytest.approx(values[lead].real, rel=0.01)


#: The grid and balances on which part 8's numbers were first measured (the defaults
#: until the rings on the graded grid, docs/model.md, part 8).
EVEN_DIFFERENCED = dict(pole_spacing=1.0, balances="differenced")
#: The fresh tip whose calcium sets the exocytosis, past its Hopf point (χ_H = 7.62).
PULSING = DynamicsParameters(
    nodes=100, t_end=6000.0, interval=10.0, regulator="calcium-exocytosis", gain=9.0,
    relaxation_time=2.0, perturbation="calcium-step", perturbation_size=0.05,
    **EVEN_DIFFERENCED,
)  # fmt: skip


def test_the_runs_error_falls_in_proportion_to_its_tolerance(secretion):
    """From part 6's default tip with a pulse of exocytosis, 600 s on 100 nodes: the pole's
    thickness is off a run at rtol = atol = 1e-11 by a fraction of the tolerance
    (measured 4.3e-7 at 1e-6, 1.0e-9 at 1e-9): order 0.9 in the tolerance."""
    pole = {}
    for tolerance in (1e-11, 1e-6, 1e-9):
        dynamics = DynamicsParameters(nodes=100, t_end=600.0, interval=50.0, tolerance=tolerance,
                                      **EVEN_DIFFERENCED)  # fmt: skip
        run = grow_tip(steady_tip_in_time(secretion, dynamics), dynamics)
        pole[tolerance] = np.array(run.record.pole_thickness)
    errors = {
        tol: np.abs(pole[tol] - pole[1e-11]).max() / pole[1e-11].max() for tol in (1e-6, 1e-9)
    }
    assert 1e-7 < errors[1e-6] < 2e-6 and 1e-10 < errors[1e-9] < 2e-9
    assert np.log10(errors[1e-6] / errors[1e-9]) / 3 == pytest.approx(0.9, abs=0.15)


def test_a_resumed_run_agrees_with_the_unbroken_one_to_its_tolerance(secretion):
    """One BDF steps through a run with the steady profile (numerics.unbroken_implicit);
    resumed from a stored record it starts anew there, and its records agree with the
    unbroken run's to ten times the tolerance of 1e-8 (measured 1.4e-9 in v_g, 1.5e-8 in
    the pole's thickness): not to round-off, because the method's history is not stored."""
    dynamics = DynamicsParameters(nodes=100, t_end=600.0, interval=50.0)
    setting = steady_tip_in_time(secretion, dynamics)
    storage = MemoryStorage()
    whole = grow_tip(setting, dynamics, storage=storage)
    k = 4
    resumed = grow_tip(setting, dynamics, start=(storage.times[k], storage[k]))
    for key in ("growth_rate", "pole_thickness"):
        ours, unbroken = np.array(getattr(resumed.record, key)), getattr(whole.record, key)[k:]
        assert np.abs(ours / unbroken - 1).max() < 1e-7
        assert not np.array_equal(ours, unbroken)


@pytest.mark.parametrize(
    "decay, outcome", [(0.0, "oscillating"), (-1e-4, "oscillating"), (-1e-3, "damped")]
)
def test_a_run_that_oscillates_is_told_from_one_whose_oscillation_dies_out(decay, outcome):
    """v_g = v*(1 + 0.05 e^{γt} sin(2πt/400 s)) over 6000 s: sustained (γ = 0) or slowly
    damped (γ = −1e-4 1/s: its swing falls by e^{−0.15} from the third quarter to the last)
    it oscillates; damped at −1e-3 1/s (e^{−1.5}) it dies out (as the fresh tip with calcium
    hardening does below its Hopf point, χ = 10, τ_C = 120 s)."""
    times = np.arange(0.0, 6000.0 + 5.0, 10.0)
    rates = 1e-2 * (1 + 0.05 * np.exp(decay * times) * np.sin(2 * np.pi * times / 400.0))
    record = types.SimpleNamespace(growth_rate=rates)
    assert _course(record, 1e-2) == outcome


@pytest.mark.parametrize("delay", [13.0, -27.0, 0.0])
def test_a_runs_lag_is_its_cross_correlations_peak(delay):
    """The lag of one oscillation behind another (s), recorded every 10 s: the peak of
    their cross-correlation within half a period, refined by a parabola, to 0.5 s."""
    times, period = np.arange(0.0, 6000.0 + 1e-9, 10.0), 200.0
    growth = 1 + 0.1 * np.sin(2 * np.pi * times / period)
    behind = 2 + np.sin(2 * np.pi * (times - delay) / period)
    assert _lag(times, growth, behind, period) == pytest.approx(delay, abs=0.5)


@pytest.mark.slow
def test_the_calcium_exocytosis_window_closes_at_a_slower_calcium(fresh):
    """On the default grid (the rings, ε = 0.25) at 200 nodes, converged (docs/model.md,
    part 8): calcium that sets the exocytosis holds the fresh tip stable in a window of
    its gain at τ_C = 2 s (Re λ₁ −0.51e-3 1/s at χ = 7), with its high-gain Hopf point at
    χ = 7.435 and T = 199.0 s, but at τ_C = 7 s at no gain (its least Re λ₁ +0.23e-3 1/s,
    at χ = 8), where the even grid with the differenced balances on 100 nodes put a
    window (Re λ₁ −0.55e-3 1/s at χ = 8: its grid error)."""
    tip = TipInTime(WallLaw.of(fresh.mechanics), fresh.delivery.deposition,
                    fresh.delivery.wall_end, 200)  # fmt: skip
    state, steady = tip.steady_state(tip.state_of(fresh.mechanics))

    def leading(gain, relaxation_time, on=(steady, state)):
        setting = Regulator("calcium-exocytosis", gain=gain, relaxation_time=relaxation_time)
        regulated, start = RegulatedTip.at_steady(*on, setting)
        return regulated.leading_eigenvalue(start)

    assert leading(7.0, 2.0).real == pytest.approx(-0.51e-3, rel=0.05)
    slow = [leading(gain, 7.0).real for gain in (7.0, 8.0, 9.0)]
    assert min(slow) == pytest.approx(0.23e-3, rel=0.05) and min(slow) == slow[1]
    even, start = _grid(fresh, 100)
    on_even = leading(8.0, 7.0, even.steady_state(start)[::-1])
    assert on_even.real == pytest.approx(-0.55e-3, rel=0.05)
    setting = Regulator("calcium-exocytosis", relaxation_time=2.0)
    gain, crossing = hopf_point(steady, state, setting, 7.4, 7.5, 7, along="gain")
    assert gain == pytest.approx(7.435, abs=0.002)
    assert 2 * np.pi / abs(crossing.imag) == pytest.approx(199.0, rel=2e-3)


@pytest.mark.slow
def test_the_pulsing_tip_is_seen_by_a_microscope_as_it_pulses(fresh):
    """χ = 9, τ_C = 2 s on 100 nodes: the tip pulses for 6000 s without bursting, v_g
    varying by 6.5 % with the period 196.5 s (the onset's 194 s) and λ = v̄T = 14.2 µm,
    the calcium 16.5 s ahead of growth and the pole's thickness 17 s behind it; the
    growth job's analysis of its microscope record (0.216-µm pixels, 4-s frames) finds it
    oscillating with that period and that mean rate, each to 2 % (measured: the
    periodogram's 193.5 s, the wavelet's 197.4 s; 4.326 µm/min against 4.324)."""
    run = grow_tip(steady_tip_in_time(fresh, PULSING), PULSING)
    values, _ = growing_summary(run, PULSING)
    assert values["outcome"] == "oscillating"
    assert values["period_s"] == pytest.approx(196.5, rel=0.02)
    assert 1.04 < values["growth_ratio_max_min"] < 1.1
    # of the run itself: the calcium leads growth by 16.5 s, the pole's thickness lags it
    assert values["calcium_lag_s"] == pytest.approx(-16.5, abs=1.0)
    assert values["pole_thickness_lead_s"] == pytest.approx(-17.1, abs=1.0)
    record, scope = run.record, Microscope()
    image = scope.kymograph(record.times, record.advance, record.growth_rate)
    seen, _ = growth_summary(analyse_growth(Kymograph(image, 0.216, 4.0)))
    assert seen["oscillating"]
    assert 60 * seen["periodogram_period_min"] == pytest.approx(values["period_s"], rel=0.02)
    assert 60 * seen["period_min"] == pytest.approx(values["period_s"], rel=0.02)
    assert seen["mean_growth_rate_per_min"] == pytest.approx(
        values["mean_growth_rate_per_min"], rel=0.02
    )


@pytest.mark.slow
def test_the_pulse_at_twice_k_is_twice_as_fast_and_as_long(fresh):
    """The fresh law's symmetry in time: with k → 2k and τ_C → τ_C/2 the pulsing tip (60
    nodes, from the same calcium step) has half the period and twice the mean rate, and
    the same advance per cycle λ = v̄T, each to 1 %."""
    slow = dataclasses.replace(PULSING, nodes=60, t_end=4000.0)
    fast = dataclasses.replace(slow, t_end=2000.0, interval=5.0, relaxation_time=1.0)
    shape = fresh.mechanics  # (its scaled image: twice k, half τ, twice the speeds)
    twice = dataclasses.replace(
        shape, hardening_rate=2 * shape.hardening_rate, thickness=shape.thickness / 2,
        shank_thickness=shape.shank_thickness / 2, growth_rate=2 * shape.growth_rate,
    )  # fmt: skip
    results = []
    for dynamics, solution in ((slow, fresh), (fast, dataclasses.replace(fresh, mechanics=twice))):
        setting = steady_tip_in_time(solution, dynamics)
        results.append(growing_summary(grow_tip(setting, dynamics), dynamics)[0])
    base, doubled = results
    assert base["outcome"] == doubled["outcome"] == "oscillating"
    assert doubled["period_s"] == pytest.approx(base["period_s"] / 2, rel=0.01)
    assert doubled["mean_growth_rate_per_min"] == pytest.approx(
        2 * base["mean_growth_rate_per_min"], rel=0.01
    )
    assert doubled["advance_per_cycle_um"] == pytest.approx(base["advance_per_cycle_um"], rel=0.01)


def test_the_fresh_steady_limit_is_part_6s_tip(fresh):
    """∂t = 0 under the fresh law gives back part 6's tip (measured on ε = 0.25: a off by
    −0.058 %, +0.054 %, +0.036 % and v_g by 1.0 %, 0.38 %, 0.14 % at N = 100, 200, 400),
    now that part 6 reads R(s) itself: sampled every 0.1 µm and interpolated linearly it
    was 0.95 % off in a, and part 8 and 6 disagreed by that on every grid."""
    from pollenpde.physics.tip.mechanics import wall_deposition
    from pollenpde.physics.wall.mechanics import shape_from_mechanics

    tip, start = _grid(fresh, 100, 0.25)
    state, steady = tip.steady_state(start)
    kinematics = steady.kinematics(state)
    shape = fresh.mechanics
    assert kinematics["r"][-1] == pytest.approx(shape.radius, rel=1e-3)
    assert kinematics["growth_rate"] == pytest.approx(shape.growth_rate, rel=0.015)
    deposition, end = wall_deposition(fresh.delivery, FRESH)
    s = np.linspace(0.0, end, 431)  # (the old sampling, every quarter of 0.4 µm)
    sampled = shape_from_mechanics((s, deposition(s)), pressure=0.2, nu=0.5, law="fresh",
                                   fluidity=shape.fresh_fluidity,
                                   hardening_rate=FRESH.hardening_rate)  # fmt: skip
    assert sampled.radius / shape.radius - 1 == pytest.approx(0.0095, abs=0.001)
