"""Benchmark of the actin model's right-hand side (SI eq. 18) and of a default run.

Run as ``python benchmarks/actin.py [--quick]``. For each grid it prints the
evaluations per second of

- the compiled model (py-pde's numba backend, what a run uses),
- a plain numpy version with a 2-D FFT convolution (what a user would write
  first; the kernel's transform is made once, outside the timing),
- the literal double sum of SI eq. 19 (two convolutions per evaluation),
- the convolution floor: the two separable 1-D passes alone (box sums in Θ and
  the low-rank product in x for both N and F),

and the ratios of the compiled model to each, measured in the same run, with
one BLAS thread (threadpoolctl) for all of them. Then the x pass alone three
ways: the truncated eigendecomposition of K1 in loops (what the model does,
with its rank), the dense K1 by BLAS, and a zero-padded FFT. Then the row under
load: the compiled model while two busy processes run, as a ratio to its idle
rate measured just before. Then the default run's wall time split into numba
compilation and stepping.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from load import busy
from threadpoolctl import threadpool_limits

from pollenpde import simulate_actin
from pollenpde.physics import actin
from pollenpde.physics.actin.model import _convolve_pair, angular_kernel, spatial_kernel


def rate_per_second(func, min_time=0.1, batches=5, max_calls=100_000):
    """Calls per second of `func()`: the best of `batches` batches of ≥ `min_time` s each.

    The best batch is the least disturbed by other load on a noisy machine.
    """
    func()  # warm up
    best = 0.0
    for _ in range(batches):
        calls, start = 0, time.perf_counter()
        while True:
            func()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed > min_time or calls >= max_calls:
                break
        best = max(best, calls / elapsed)
    return best


def numpy_fft_rhs(eq, state):
    """Eq. 18 in plain numpy with a zero-padded (x) and periodic (Θ) 2-D FFT convolution."""
    grid = state.grid
    num_x, num_theta = grid.shape
    dx, dtheta = grid.discretization
    _x, _theta = grid.axes_coords
    offsets_x = np.arange(-(num_x - 1), num_x) * dx  # x − x′ for the linear part
    kernel = spatial_kernel(offsets_x, eq.kernel_width)[:, None] * angular_kernel(
        (np.arange(num_theta) * dtheta)[None, :], eq.kernel_strength, eq.window
    )
    kernel_hat = np.fft.rfft2(kernel * dx * dtheta, s=(2 * num_x - 1, num_theta))

    def convolve(data):
        full = np.fft.irfft2(np.fft.rfft2(data, s=(2 * num_x - 1, num_theta)) * kernel_hat,
                             s=(2 * num_x - 1, num_theta))  # fmt: skip
        return full[num_x - 1 :]

    def rhs():
        network, free = state.data
        kn, kf = convolve(network), convolve(free)
        padded = np.pad(free, ((1, 1), (0, 0)), mode="edge")
        lap_x = (padded[:-2] - 2 * free + padded[2:]) / dx**2
        lap_t = (np.roll(free, 1, 1) - 2 * free + np.roll(free, -1, 1)) / dtheta**2
        return np.stack([
            eq.beta1 * free * kf + eq.beta2 * network * kf - eq.gamma * network,
            -eq.beta1 * free * kn - eq.beta2 * free * kf + eq.gamma * network
            + eq.mu1 * lap_t + eq.mu2 * lap_x,
        ])  # fmt: skip

    # check it is the same model before timing it
    reference = eq.evolution_rate(state).data
    assert np.allclose(rhs(), reference, rtol=1e-9, atol=1e-12), "numpy FFT version differs"
    return rhs


def fft_x_pass(kernel, num_x):
    """The x pass by a zero-padded FFT (the alternative to the BLAS product)."""
    column = kernel.spatial_matrix[:, 0]  # K1(x_i − x_0) Δx, i ≥ 0
    symmetric = np.concatenate([column[::-1], column[1:]])  # offsets −(n−1) … n−1
    size = 3 * num_x - 2
    kernel_hat = np.fft.rfft(symmetric, n=size)

    def apply(data):
        full = np.fft.irfft(np.fft.rfft(data, n=size, axis=0) * kernel_hat[:, None], n=size, axis=0)
        return full[num_x - 1 : 2 * num_x - 1]

    return apply


def benchmark_grid(num_x, num_theta, rng):
    grid = actin.actin_grid(40.0, num_x, num_theta)
    eq = actin.ActinNetworkPDE()
    state = actin.initial_actin_state(grid, rng=rng)
    kernel = eq.kernel(grid)
    compiled = eq.make_pde_rhs(state, backend="numba")
    data = state.data
    model = rate_per_second(lambda: compiled(data, 0.0))
    plain = rate_per_second(numpy_fft_rhs(eq, state))
    network, free = data[0].copy(), data[1].copy()
    direct = rate_per_second(
        lambda: (kernel.convolve_direct(network), kernel.convolve_direct(free)),
        min_time=0.0, batches=1, max_calls=1,
    )  # fmt: skip
    left, right = kernel.spatial_factors
    floor = rate_per_second(
        lambda: _convolve_pair(
            network, free, left, right, kernel.offset_ranges, kernel.angular_weight
        )
    )
    x_fft = fft_x_pass(kernel, num_x)
    stacked = np.concatenate([network, free], axis=1)
    dense = kernel.spatial_matrix @ stacked
    assert np.allclose(x_fft(stacked), dense)
    error = np.abs(left @ (right.T @ stacked) - dense).max() / np.abs(dense).max()
    return {
        "grid": f"{num_x}x{num_theta}",
        "model": model,
        "numpy_fft": plain,
        "double_sum": direct,
        "floor": floor,
        "rank": kernel.spatial_rank,
        "x_low_rank": rate_per_second(lambda: left @ (right.T @ stacked)),
        "x_error": error,
        "x_blas": rate_per_second(lambda: kernel.spatial_matrix @ stacked),
        "x_fft": rate_per_second(lambda: x_fft(stacked)),
    }


def under_load(num_x=128, num_theta=128, rng=None):
    """(idle, loaded) evaluations per second of the compiled model, two busy processes."""
    grid = actin.actin_grid(40.0, num_x, num_theta)
    eq = actin.ActinNetworkPDE()
    state = actin.initial_actin_state(grid, rng=rng)
    compiled = eq.make_pde_rhs(state, backend="numba")
    data = state.data
    idle = rate_per_second(lambda: compiled(data, 0.0))
    load = [busy(8.0), busy(8.0)]
    time.sleep(0.5)  # let them start
    loaded = rate_per_second(lambda: compiled(data, 0.0))
    for process in load:
        process.terminate()
    return idle, loaded


def benchmark_default_run():
    """Wall time of the default run, split into compilation and stepping (two runs)."""
    params = actin.ActinParameters()
    rows = []
    for label in ("first run in this process", "second run in this process"):
        start = time.perf_counter()
        _, info = simulate_actin(params, progress=False)
        rows.append((label, time.perf_counter() - start, info["compilation"], info["stepping"]))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="only the 64x64 and 128x128 grids, no default run"
    )
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    sizes = [(64, 64), (128, 128)] if args.quick else [(64, 64), (128, 128), (256, 128)]
    with threadpool_limits(limits=1, user_api="blas"):
        results = [benchmark_grid(nx, nt, rng) for nx, nt in sizes]
    print("right-hand-side evaluations per second (ratio: compiled model / other)")
    header = f"{'grid':<9} {'model':>9} {'numpy 2-D FFT':>18} {'double sum':>18} {'floor':>16}"
    print(header)
    for r in results:
        print(
            f"{r['grid']:<9} {r['model']:>9.0f} "
            f"{r['numpy_fft']:>9.0f} ({r['model'] / r['numpy_fft']:>5.1f}x) "
            f"{r['double_sum']:>9.3g} ({r['model'] / r['double_sum']:>5.0f}x) "
            f"{r['floor']:>8.0f} ({r['model'] / r['floor']:>4.2f}x)"
        )
    print("\nx pass for N and F together, calls per second (one BLAS thread)")
    for r in results:
        ratio = r["x_low_rank"] / r["x_blas"]
        print(f"{r['grid']:<9} low rank (r = {r['rank']}, error {r['x_error']:.0e}) "
              f"{r['x_low_rank']:>8.0f}   dense BLAS {r['x_blas']:>8.0f} ({ratio:.1f}x)   "
              f"zero-padded FFT {r['x_fft']:>8.0f}")  # fmt: skip
    idle, loaded = under_load(rng=rng)
    print(f"\nunder load (two busy processes), 128x128: {loaded:.0f} evaluations/s against "
          f"{idle:.0f} idle, ratio {loaded / idle:.2f}")  # fmt: skip
    if not args.quick:
        print("\ndefault run (L = 40, 40x30, 60000 Euler steps)")
        print(f"{'':<28} {'wall (s)':>9} {'compile (s)':>12} {'stepping (s)':>13}")
        for label, wall, compile_time, stepping in benchmark_default_run():
            print(f"{label:<28} {wall:>9.2f} {compile_time:>12.2f} {stepping:>13.2f}")


if __name__ == "__main__":
    main()
