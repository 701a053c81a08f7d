r"""The rates of the tip in time, compiled: one state of
:class:`~pollenpde.physics.tip.time_run.DynamicTipPDE`'s fields at a time, for py-pde's
numba backend (:func:`rates_function`).

The equations and their discretisation are :class:`~pollenpde.physics.tip.dynamics.
TipInTime`'s (its :meth:`~pollenpde.physics.tip.dynamics.TipInTime.kinematics` and
:meth:`~pollenpde.physics.tip.dynamics.TipInTime.rates_of` are the numpy reference, which
also takes stacks of states for the Jacobian); the laws are the same compiled functions
(:func:`~pollenpde.physics.wall.shots.flow_law`, :func:`calcium_effect`,
:func:`calcium_rate`). The fields are the rows of `data`: φ, τ, (m), (c, uniform); the
rates go to the rows of `out` (φ's at the pole 0, c's rate in every cell).

py-pde compiles the function it is given for each PDE. The kernel is reached from it
through a C function pointer (:func:`_kernel`, a cached ``numba.cfunc``), so that each
run compiles a thin wrapper in ≈ 0.1 s; calling the kernel itself from the wrapper would
link it in anew, ≈ 1.2 s a run (measured on 2 cores).

Units: µm, s, MPa.
"""

from __future__ import annotations

import functools

import numba
import numpy as np
from numba import carray, types

from ..wall.shots import flow_law

#: The regulator's effect, by the code of :func:`regulation_code`.
NO_REGULATOR, HARDENING, EXOCYTOSIS = 0, 1, 2


def regulation_code(kind: str | None) -> int:
    """The kernel's code of a regulator's `kind` (None: no regulator)."""
    return {None: NO_REGULATOR, "calcium-hardening": HARDENING,
            "calcium-exocytosis": EXOCYTOSIS}[kind]  # fmt: skip


@numba.njit(cache=True, error_model="numpy")
def calcium_effect(calcium, gain):  # pragma: no cover (compiled; its py_func is the numpy law)
    """h(c) = (1 + χ c/(1 + c))/(1 + χ/2): the regulator's factor on k or on R, 1 at c = 1
    (:mod:`~pollenpde.physics.tip.regulator`; numbers or arrays)."""
    return (1 + gain * calcium / (1 + calcium)) / (1 + gain / 2)


@numba.njit(cache=True, error_model="numpy")
def calcium_rate(
    calcium, strain_rate, reference, switch_width, relaxation_time
):  # pragma: no cover (compiled; its py_func is the numpy law)
    """dc/dt = (2 S((ε̇_A/ε̇* − 1)/δ) − c)/τ_C in 1/s, S the logistic switch
    (:mod:`~pollenpde.physics.tip.regulator`; numbers or arrays)."""
    switch = 1 / (1 + np.exp(-(strain_rate / reference - 1) / switch_width))
    return (2 * switch - calcium) / relaxation_time


@numba.njit(cache=True, error_model="numpy")
def _upwind(values, speed, step, metric, out):  # pragma: no cover (compiled)
    """∂s of the even field `values` carried at `speed`, second order in ξ from upwind
    (the field mirrored at the pole; at the cut from behind) over ds/dξ:
    TipInTime._upwind."""
    n = len(values) - 1
    for j in range(n + 1):
        if speed[j] >= 0 or j >= n - 1:
            before = values[j - 1] if j >= 1 else values[1]
            farther = values[j - 2] if j >= 2 else values[2 - j]
            out[j] = (3 * values[j] - 4 * before + farther) / (2 * step * metric[j])
        else:
            out[j] = (-3 * values[j] + 4 * values[j + 1] - values[j + 2]) / (2 * step * metric[j])


@numba.njit(cache=True, error_model="numpy")
def _integral(cumulative, values):  # pragma: no cover (compiled)
    """∫₀ˢ values ds′ at the nodes: the cumulative Simpson rule's matrix on `values`."""
    out = np.zeros(len(values))
    for i in range(len(values)):
        for j in range(len(values)):
            out[i] += cumulative[i, j] * values[j]
    return out


@numba.njit(cache=True, error_model="numpy")
def _ring_integral(rings, values):  # pragma: no cover (compiled)
    """∫ values ds over each ring (values linear between the nodes): the ring weights'
    tridiagonal matrix (`rings`' first three rows) on `values`: WallVolumes.integral."""
    n = len(values) - 1
    out = rings[1] * values
    out[1:] += rings[0, 1:] * values[:-1]
    out[:n] += rings[2, :n] * values[1:]
    return out


@numba.njit(cache=True, error_model="numpy")
def _ring_balance(rings, values, source, area, area_rate, flux, out):  # pragma: no cover
    """d(values)/dt of a field whose ring totals gain `source`, carried by the areal `flux`
    through each ring's outer face at the face's upwind value (linear from the ring
    behind, mirrored at the pole; the cut's inflow the last node's): WallVolumes.rate."""
    n = len(values) - 1
    inner = 0.0  # (what the material carries in through the ring's inner face)
    for j in range(n + 1):
        if flux[j] >= 0:
            mirrored = values[j - 1] if j >= 1 else values[1]
            face = values[j] + rings[3, j] * (values[j] - mirrored) / rings[4, j]
        elif j < n:
            ahead = values[j + 2] if j + 2 <= n else values[n]
            face = values[j + 1] + rings[5, j] * (ahead - values[j + 1]) / rings[6, j]
        else:
            face = values[n]
        carried = flux[j] * face
        out[j] = (source[j] - (carried - inner) - values[j] * area_rate[j]) / area[j]
        inner = carried


@numba.njit(cache=True, error_model="numpy")
def _rings_rates(
    data, out, rings, rate, hardening, cumulative, r, phi_rate, areal, fresh
):  # pragma: no cover (compiled)
    """The rates of τ (and m) into `out`'s rows 1 (and 2) by the rings' finite volumes
    (:mod:`~pollenpde.physics.tip.wall_volumes`; TipInTime._rings): their areas, dA/dt
    (∂t(2πr) = −2π∫₀ˢ sin φ ∂tφ ds′), the areal flux through their outer faces and the
    deposition on each."""
    ring = 2 * np.pi * r
    area = _ring_integral(rings, ring)
    ring_rate = -2 * np.pi * _integral(cumulative, np.sin(data[0]) * phi_rate)
    area_rate = _ring_integral(rings, ring_rate)
    flux = np.cumsum(_ring_integral(rings, ring * areal) - area_rate)
    deposited = _ring_integral(rings, ring * rate)
    _ring_balance(rings, data[1], deposited, area, area_rate, flux, out[1])
    if fresh:
        m = data[2]
        _ring_balance(rings, m, deposited - hardening * m * area, area, area_rate, flux, out[2])


@numba.njit(cache=True, error_model="numpy")
def tip_rates(
    data, out, deposition, fluidity, cumulative, grid, constants, regulation, rings
):  # pragma: no cover (compiled)
    """d(data)/dt into `out` (module docstring).

    Args:
        data, out: (fields, N + 1): φ, τ, (m), (c).
        deposition: R(s_j) in µm/s.
        fluidity: Φ(s_j) in 1/(MPa s) (secretion law), or empty (fresh law).
        cumulative: The cumulative Simpson rule's matrix in s, (N + 1, N + 1).
        grid: (N + 3): the step of ξ, the first node's s_1 (µm), then ds/dξ at the
            nodes (µm).
        constants: (p, ν, Φ₁, k, χ, τ_C, δ, ε̇*).
        regulation: :data:`NO_REGULATOR`, :data:`HARDENING` or :data:`EXOCYTOSIS`.
        rings: The rings' finite volumes (``balances = "conservative"``,
            :meth:`~pollenpde.physics.tip.wall_volumes.WallVolumes.packed`, (7, N + 1)),
            or empty: the balances differenced from upwind.
    """
    pressure, nu, fresh_fluidity, hardening = constants[0], constants[1], constants[2], constants[3]
    fresh = len(fluidity) == 0
    n = data.shape[1] - 1
    phi, tau = data[0], data[1]
    step, first, metric = grid[0], grid[1], grid[2:]
    rate = deposition.copy()
    if regulation != NO_REGULATOR:
        calcium = data[data.shape[0] - 1, 0]
        effect = calcium_effect(calcium, constants[4])
        if regulation == HARDENING:
            hardening = hardening * effect
        else:
            rate = rate * effect
    r = _integral(cumulative, np.cos(phi))
    kappa_s = np.empty(n + 1)
    kappa_s[0] = phi[1] / first
    for j in range(1, n):
        kappa_s[j] = (phi[j + 1] - phi[j - 1]) / (2 * step * metric[j])
    kappa_s[n] = (3 * phi[n] - 4 * phi[n - 1] + phi[n - 2]) / (2 * step * metric[n])
    kappa_theta = np.empty(n + 1)
    kappa_theta[0] = kappa_s[0]
    kappa_theta[1:] = np.sin(phi[1:]) / r[1:]
    turn = kappa_s / kappa_theta
    law = fresh_fluidity * data[2] / tau if fresh else fluidity
    stress = pressure / (tau * kappa_theta)  # (2σs)
    meridional, hoop = flow_law(law, 1.0, stress, turn, nu)
    source = np.zeros(n + 1)
    source[1:] = (meridional[1:] - turn[1:] * hoop[1:]) / np.sin(phi[1:])
    speed = np.sin(phi) * (hoop[0] / kappa_theta[0] + _integral(cumulative, source))
    normal = np.zeros(n + 1)
    normal[1:] = (hoop[1:] - speed[1:] * np.cos(phi[1:]) / r[1:]) / kappa_theta[1:]
    sliding = -_integral(cumulative, kappa_s * normal)
    relative = speed - sliding
    areal = meridional + hoop
    gradient = np.empty(n + 1)
    _upwind(normal, relative, step, metric, gradient)
    out[0] = sliding * kappa_s - gradient
    if rings.shape[1] > 0:
        _rings_rates(data, out, rings, rate, hardening, cumulative, r, out[0], areal, fresh)
    else:
        _upwind(tau, relative, step, metric, gradient)
        out[1] = rate - tau * areal - relative * gradient
        if fresh:
            m = data[2]
            _upwind(m, relative, step, metric, gradient)
            out[2] = rate - hardening * m - m * areal - relative * gradient
    out[0, 0] = 0.0
    if regulation != NO_REGULATOR:
        out[data.shape[0] - 1] = calcium_rate(
            calcium, areal[0], constants[7], constants[6], constants[5]
        )


#: The kernel's C signature: (data, out, fields, N + 1, R, Φ, len Φ, Simpson's matrix,
#: the grid, constants, regulation, the rings, their count: N + 1 or 0), the arrays as
#: pointers to float64.
_SIGNATURE = types.void(
    types.CPointer(types.float64), types.CPointer(types.float64), types.intp, types.intp,
    types.CPointer(types.float64), types.CPointer(types.float64), types.intp,
    types.CPointer(types.float64), types.CPointer(types.float64), types.CPointer(types.float64),
    types.intp, types.CPointer(types.float64), types.intp,
)  # fmt: skip


@functools.cache
def _kernel():
    """:func:`tip_rates` behind a C function pointer (compiled on first use, cached on disk;
    held here, since its code lives as long as it does), whose ``ctypes`` function compiled
    code calls without linking the kernel in."""

    def kernel(data, out, fields, size, deposition, fluidity, zone, cumulative, grid,
               constants, regulation, rings, count):  # fmt: skip  # pragma: no cover
        tip_rates(carray(data, (fields, size)), carray(out, (fields, size)),
                  carray(deposition, (size,)), carray(fluidity, (zone,)),
                  carray(cumulative, (size, size)), carray(grid, (size + 2,)),
                  carray(constants, (8,)), regulation, carray(rings, (7, count)))  # fmt: skip

    return numba.cfunc(_SIGNATURE, cache=True)(kernel)


def rates_function(deposition, fluidity, cumulative, grid, constants, regulation: int,
                   rings):  # fmt: skip
    """rates(data, t) of :func:`tip_rates` with these arguments, for py-pde to compile: the
    arrays are copied to contiguous float64 and held by the returned function."""
    kernel = _kernel().ctypes
    deposition, fluidity, cumulative, grid, constants, rings = (
        np.ascontiguousarray(values, dtype=float)
        for values in (deposition, fluidity, cumulative, grid, constants, rings)
    )
    size, zone, count = len(deposition), len(fluidity), rings.shape[1]

    def rates(state_data, t=0):
        data = np.ascontiguousarray(state_data)  # (py-pde's fields are views)
        out = np.empty_like(data)
        kernel(data.ctypes, out.ctypes, data.shape[0], size, deposition.ctypes,
               fluidity.ctypes, zone, cumulative.ctypes, grid.ctypes, constants.ctypes,
               regulation, rings.ctypes, count)  # fmt: skip
        return out

    return rates
