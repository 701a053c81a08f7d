"""Tests of the wall from a measured outline: ν(s), a and S from a contour (issue 11)."""

import dataclasses
import functools
import json
import warnings

import numpy as np
import pytest

from pollenpde import (
    MeasuredContour,
    VesicleParameters,
    WallRun,
    balance,
    build_vesicle_model,
    shape_from_contour,
    solve_wall_shape,
    synthetic_contour,
)
from pollenpde.app import cli
from pollenpde.physics.wall.outline import OutlineWarning, UnresolvedEquatorWarning

SMOOTH_PROFILES = ["linear", "quadratic", "sine"]
#: q of a − r ∝ (z − z_e)^q: ν′(1) ≠ 0 for the linear and quadratic profiles, 0 for the sine
EXPONENTS = {"linear": 3, "quadratic": 3, "sine": 4}


@functools.cache
def fitted(nu, num_points, noise=0.0, seed=0):
    """(measured shape, true shape, the (category, message) of each warning) of a synthetic
    outline, fitted once per test process (several tests read the same fits)."""
    rng = np.random.default_rng(seed) if noise else None
    r, z, true = synthetic_contour(nu, num_points=num_points, noise=noise, rng=rng)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        measured = shape_from_contour(r, z)
    return measured, true, tuple((item.category, str(item.message)) for item in caught)


def warned(fit, category=None, match=""):
    """Whether the fit warned with `category` (any UnresolvedEquatorWarning by default)."""
    category = category or UnresolvedEquatorWarning
    return any(issubclass(kind, category) and match in message for kind, message in fit[2])


def nu_rms(measured, true):
    """RMS of ν(s) − ν_true(s) on the true dome, the measured ν taken from the whole fit."""
    outline = measured.outline
    nu = np.clip(np.interp(true.s, outline.s, outline.nu), 0, 0.5)
    return float(np.sqrt(np.mean((nu - true.nu) ** 2)))


@pytest.mark.parametrize("num_points", [50, 100, 200])
@pytest.mark.parametrize("nu", SMOOTH_PROFILES)
def test_round_trip_gives_back_nu_radius_and_arc_length(nu, num_points):
    r, z, true = synthetic_contour(nu, num_points=num_points)
    measured = shape_from_contour(r, z)
    assert nu_rms(measured, true) <= 0.01
    assert measured.radius == pytest.approx(true.radius, rel=1e-3)
    assert measured.arc_length == pytest.approx(true.arc_length, rel=0.005)  # measured ≤ 0.17 %
    assert measured.outline.exponent == EXPONENTS[nu]


@pytest.mark.slow
@pytest.mark.parametrize("nu", SMOOTH_PROFILES)
def test_equator_window_widens_with_noise_and_coarser_points(nu):
    def window(num_points, noise=0.0, seed=0):
        return fitted(nu, num_points, noise, seed)[0].outline.equator_window

    dense = window(200)
    assert dense <= 0.025  # clean and dense: the narrowest windows, with the least bias
    assert window(30) > dense
    assert np.median([window(100, 0.01, seed) for seed in range(4)]) > 2 * window(100)


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("nu", SMOOTH_PROFILES)
def test_noise_of_one_percent_keeps_nu_within_five_hundredths(nu, seed):
    fit = fitted(nu, 100, 0.01, seed)
    measured, true, _ = fit
    assert warned(fit, match="within 2× its scatter")
    assert nu_rms(measured, true) <= 0.05
    assert measured.radius == pytest.approx(true.radius, rel=0.01)
    assert 0 < measured.nu_band.max() < 0.05  # the band is there, and of the error's size


@pytest.mark.parametrize("nu", SMOOTH_PROFILES)
def test_scatter_is_the_noise(nu):
    for seed in range(3):
        fit = fitted(nu, 200, 0.01, seed)
        measured, true, _ = fit
        assert warned(fit)
        assert measured.outline.scatter == pytest.approx(0.01 * true.radius, rel=0.1)
    clean = fitted(nu, 200)[0]
    assert clean.outline.scatter < 1e-5 * true.radius


@pytest.mark.parametrize("nu", SMOOTH_PROFILES)
def test_unresolved_end_of_the_dome_bounds_the_error_of_s(nu):
    clean_fit = fitted(nu, 100)
    clean, true, _ = clean_fit
    assert not warned(clean_fit)
    assert 0 < clean.outline.unresolved < 0.1 * clean.arc_length
    covered = 0
    for seed in range(4):
        fit = fitted(nu, 100, 0.01, seed)
        noisy = fit[0]
        assert warned(fit)
        assert noisy.outline.unresolved > clean.outline.unresolved
        covered += abs(noisy.arc_length - true.arc_length) <= noisy.outline.unresolved
    assert covered >= 3  # measured: 12 of these 12 (docs/model.md)


def test_pole_on_a_point_of_the_outline():
    r, z, true = synthetic_contour("sine", num_points=101)
    assert r[50] == 0  # an odd count puts the middle point on the axis: that is the pole
    for points in ((r, z), (r[::-1], z[::-1])):
        measured = shape_from_contour(*points)
        assert nu_rms(measured, true) <= 0.01
        assert measured.radius == pytest.approx(true.radius, rel=1e-3)
        assert measured.arc_length == pytest.approx(true.arc_length, rel=0.005)


def polygon_contour(num_points):
    """The default dome's outline as a resampled segmentation gives it: equidistant points
    on the chords between the solved shape's 401 points (10⁻⁵ a off the curve), with a
    shank of one radius on both flanks (the outline of issue 28's probe)."""
    shape = solve_wall_shape()
    a, arc_length = shape.radius, shape.arc_length
    arc = np.linspace(-(arc_length + a), arc_length + a, num_points)
    along = np.minimum(np.abs(arc), arc_length)
    r = np.sign(arc) * np.interp(along, shape.s, shape.r)
    z = np.interp(along, shape.s, shape.z) - np.maximum(np.abs(arc) - arc_length, 0.0)
    return r, z


def pole_numbers(shape):
    """(κ₀ a, the pole stress σs(0) in MPa, the 2-D section's secretion in vesicles/s on a
    0.4 µm grid) of a dome at the default turgor and thickness."""
    stress = shape.stresses(0.2, 0.2)[0][0]
    model = build_vesicle_model(VesicleParameters(spacing=0.4), wall=shape)
    secretion = balance(model, model.steady_state())["secretion"]
    return np.array([shape.kappa_s[0] * shape.radius, stress, secretion])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["smooth", "polygon"])
def test_dense_outlines_fit_as_sparse_ones(kind):
    """Issue 28: 5000 noise-free points of the default dome (the most allowed) gave κ₀ 43 %
    high and the pole stress 30 % low, with no warning. Now 200–5000 points give the pole's
    numbers within 2 % of the solved dome (measured: 0.07 % smooth, 0.7 % polygon)."""
    expected = pole_numbers(solve_wall_shape())
    for num_points in (200, 1000, 3000, 5000):
        if kind == "smooth":
            r, z, _ = synthetic_contour(num_points=num_points)
        else:
            r, z = polygon_contour(num_points)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no warning: the fit is as good as a sparse one
            measured = shape_from_contour(r, z)
        np.testing.assert_allclose(pole_numbers(measured), expected, rtol=0.02)


@pytest.mark.parametrize(
    "lowest, noise, end", [(1e-3, 0.0, "smallest"), (1e-12, 0.003, "largest")]
)  # fmt: skip
def test_smoothing_at_an_end_of_its_grid_warns(lowest, noise, end):
    """A grid of λ that lies wholly above what a noise-free outline needs, or wholly
    below what a noisy one needs, ends at its end, and the fit says so."""
    r, z, _ = synthetic_contour(num_points=100, noise=noise, rng=np.random.default_rng(5))
    with pytest.warns(OutlineWarning, match=f"is the {end} that the fit tries"):
        shape_from_contour(r, z, smoothing_range=(lowest, lowest * 10), smoothing_grid=3)


def test_a_two_flank_outline_with_one_short_shank_is_one_tip():
    """One flank reaching 1.4 µm into the shank (or ending on the dome) was refused with
    "no pole", while that flank alone was accepted."""
    r, z, true = synthetic_contour("sine", num_points=400, shank=2.0)
    for reach in (1.4, -3.0):  # µm below the equator; −3: the flank ends 3 µm above it
        keep = (r > 0) | (z > true.z[-1] - reach)
        measured = shape_from_contour(r[keep], z[keep])
        assert measured.radius == pytest.approx(true.radius, rel=1e-4)
        assert measured.kappa_s[0] == pytest.approx(true.kappa_s[0], rel=1e-3)


def test_hemisphere_on_a_cylinder():
    r, z, true = synthetic_contour("hemisphere", num_points=200)
    with pytest.warns(OutlineWarning, match="misses its points by up to"):
        measured = shape_from_contour(r, z)  # κs jumps at S: the fit smooths the jump
    outline, a = measured.outline, true.radius
    dome = outline.s < 0.8 * true.arc_length
    shank = (outline.s > true.arc_length + 0.3 * a) & (outline.s < 0.9 * outline.s[-1])
    assert np.abs(outline.nu[dome]).max() < 0.05
    assert np.abs(outline.nu[shank] - 0.5).max() < 0.05
    assert measured.radius == pytest.approx(a, rel=1e-3)


@pytest.mark.filterwarnings("ignore::pollenpde.physics.wall.UnresolvedEquatorWarning")
def test_result_does_not_depend_on_flank_order_or_height():
    r, z, _ = synthetic_contour("sine", num_points=120, noise=0.005, rng=np.random.default_rng(2))
    reference = shape_from_contour(r, z)
    for other in ((-r, z), (r[::-1], z[::-1]), (r, z + 7.3)):
        again = shape_from_contour(*other)
        assert again.arc_length == pytest.approx(reference.arc_length, rel=1e-6)
        assert again.radius == pytest.approx(reference.radius, rel=1e-9)
        np.testing.assert_allclose(again.nu, reference.nu, atol=1e-6)


def test_half_outline_and_offset_axis():
    r, z, true = synthetic_contour("quadratic", num_points=200)
    half = r >= 0
    measured = shape_from_contour(r[half], z[half])
    assert nu_rms(measured, true) <= 0.01
    assert measured.radius == pytest.approx(true.radius, rel=1e-3)
    assert measured.arc_length == pytest.approx(true.arc_length, rel=0.005)
    shifted = shape_from_contour(r + 0.8, z)  # the axis is found between the flanks
    assert shifted.radius == pytest.approx(true.radius, rel=1e-3)


def test_nu_profile_re_solves_the_outline():
    r, z, true = synthetic_contour("sine", num_points=150)
    measured = shape_from_contour(r, z)
    u = np.linspace(0, 1, 11)
    assert measured.nu_profile(0.0) == 0 and measured.nu_profile(1.0) == 0.5
    assert np.all((measured.nu_profile(u) >= 0) & (measured.nu_profile(u) <= 0.5))
    again = measured.re_solved()
    assert again.dome_area == pytest.approx(true.dome_area, rel=0.01)
    distance, fraction = measured.residual()
    assert fraction < 5e-4 and distance == pytest.approx(fraction * measured.radius)
    # the same check sees a wrong ν: the linear profile's on the sine's outline
    wrong = dataclasses.replace(measured, nu=0.5 * measured.s / measured.arc_length)
    assert wrong.residual()[1] > 10 * fraction


def write_csv(path, r, z, header="r,z"):
    lines = ["# a measured outline, µm", header, *(f"{a},{b}" for a, b in zip(r, z, strict=True))]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_wall_command_with_a_contour(tmp_path, capsys):
    rng = np.random.default_rng(4)
    r, z, true = synthetic_contour("sine", num_points=120, noise=0.003, rng=rng)
    source = write_csv(tmp_path / "tip.csv", r, z)
    out = tmp_path / "out"
    assert cli.main(["wall", "--contour", str(source), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["contour"] == "tip.csv" and summary["points"] == 120
    assert summary["unresolved_fraction"] > 0.1  # 0.3 % noise: S is uncertain, and it says so
    assert summary["equator_exponent"] in (3, 4)
    assert "pollenpde: warning: the outline leaves the last" in capsys.readouterr().err
    assert summary["radius"] == pytest.approx(true.radius, rel=0.01)
    assert summary["outline_distance_fraction"] < 0.03
    assert {"wall_outline.png", "wall_nu.png"} <= set(summary["figures"])
    for name in summary["figures"]:
        assert (out / name).stat().st_size > 10_000
    definition = WallRun.from_dict(summary["definition"])
    assert definition.contour.r == pytest.approx(tuple(r))
    assert definition.fingerprint() != WallRun().fingerprint()


def _folded(r, z, start, end):
    """The outline with the points start … end − 1 traced backwards: it runs back over
    itself."""
    order = np.arange(len(r))
    order[start:end] = order[start:end][::-1]
    return r[order], z[order]


def bad_outlines():
    r, z, _ = synthetic_contour("sine", num_points=80)
    cut = np.abs(r) < 4.5  # the top of the dome only: it never turns straight
    gap = (np.abs(r) > 4.0) & (z > -12.4)  # the dome's end (above z(S) = −12.41) cut out
    return {
        "too few": (r[:10], z[:10], "at least 20 points"),
        "not finite": (np.where(np.arange(80) == 5, np.nan, r), z, "non-finite"),
        "no pole": (np.abs(r[:30]) + 2.0, z[:30], "no pole"),
        "never straight": (r[cut], z[cut], "never becomes straight"),
        "no equator": (r[~gap], z[~gap], "the equator cannot be fitted"),
        "shuffled": (
            *np.random.default_rng(3).permutation(np.stack([r, z]), axis=1),
            "not in order along the outline",
        ),
        "reversed z": (r, -z, "flip the sign of z"),
        # issue 36: it was told to flip z (a stretch of 20 points traced backwards)
        "crossing itself": (*_folded(r, z, 20, 40), "the outline crosses itself (its steps"),
        "all zero": (np.zeros(80), np.zeros(80), "at least 20 points"),
        "one z": (r, np.zeros(80), "degenerate"),
        "too many": (np.resize(r, 6000), np.resize(z, 6000), "thin it"),
        "one flank three times": (np.where(r > 0, 3 * r, r), z, "not one axisymmetric tip"),
    }


@pytest.mark.parametrize("case", list(bad_outlines()))
def test_bad_contour_files_exit_2(tmp_path, capsys, case):
    r, z, message = bad_outlines()[case]
    source = write_csv(tmp_path / "bad.csv", r, z)
    assert cli.main(["wall", "--contour", str(source), "--out", str(tmp_path / "out")]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    "text, message",
    [("x,y\n1,2\n", "columns r,z"), ("r,z\n1,abc\n", "line 2"), ("# nothing\n", "empty")],
)
def test_unreadable_contour_files_exit_2(tmp_path, capsys, text, message):
    source = tmp_path / "bad.csv"
    source.write_text(text)
    assert cli.main(["wall", "--contour", str(source), "--out", str(tmp_path / "out")]) == 2
    assert message in capsys.readouterr().err
    assert cli.main(["wall", "--contour", str(tmp_path / "missing.csv")]) == 2


def test_duplicated_points_and_a_byte_order_mark_are_read(tmp_path):
    r, z, _ = synthetic_contour("sine", num_points=60)
    source = write_csv(tmp_path / "tip.csv", np.repeat(r, 2), np.repeat(z, 2))
    source.write_text("\ufeff" + source.read_text(encoding="utf-8"), encoding="utf-8")
    contour = MeasuredContour.read(source)
    assert len(contour.r) == 120
    twice = shape_from_contour(contour.r, contour.z)  # each point given twice counts once
    once = shape_from_contour(r, z)
    assert twice.arc_length == pytest.approx(once.arc_length, rel=1e-12)


@pytest.mark.parametrize(
    "change, message",
    [(lambda r, z: (np.where(r > 0, 1.3 * r, r), z), "of its radius off the midline"),
     (lambda r, z: (r / 1000, z / 1000), "outside the range of tip-growing cells")],
    ids=["one flank 1.3 times", "in mm"],
)  # fmt: skip
def test_outlines_that_may_not_be_what_they_claim_warn(change, message):
    r, z, _ = synthetic_contour("sine", num_points=100)
    with pytest.warns(OutlineWarning, match=message):
        shape_from_contour(*change(r, z))


def test_a_symmetric_outline_does_not_warn():
    r, z, _ = synthetic_contour("sine", num_points=100)
    with warnings.catch_warnings():
        warnings.simplefilter("error", OutlineWarning)
        shape_from_contour(r + 0.8, z)  # an axis off r = 0 is no asymmetry


def test_measured_contour_is_checked_on_construction():
    with pytest.raises(ValueError, match="one z per r"):
        MeasuredContour((1.0, 2.0), (1.0,))
