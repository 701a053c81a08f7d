"""The rings' finite volumes of the tip in time (pollenpde.physics.tip.wall_volumes): their
integrals are exact for fields linear between the nodes, their faces' upwind values exact
for a linear field, and their balances telescope."""

import numpy as np
import pytest

from pollenpde.physics.tip.wall_volumes import WallVolumes

#: A graded grid of 12 intervals on 10 µm and its faces at the midpoints of ξ.
XI = np.linspace(0.0, 1.0, 13)
MIDDLE = XI[:-1] + 0.5 / 12
S, FACES = 10 * (0.4 * XI + 0.6 * XI**3), 10 * (0.4 * MIDDLE + 0.6 * MIDDLE**3)


def test_the_rings_integrate_a_linear_field_exactly():
    """∫ (2 + 3s) ds over each ring (from the pole to its first face, between faces, from
    the last face to the cut) and over the whole meridian."""
    volumes = WallVolumes(S, FACES)
    edges = np.concatenate([[0.0], FACES, [S[-1]]])
    exact = 2 * np.diff(edges) + 1.5 * np.diff(edges**2)
    np.testing.assert_allclose(volumes.integral(2 + 3 * S), exact, rtol=1e-13)
    assert volumes.integral(np.ones_like(S)).sum() == pytest.approx(S[-1], rel=1e-14)


def test_the_faces_take_a_linear_field_from_upwind_exactly():
    """Outwards each face extrapolates from the ring behind it (the pole's from the field
    mirrored there), inwards from the ring ahead; both are exact for a linear field.
    Inflow at the last face and at the cut takes the last node's value (nothing is known
    beyond the cut)."""
    volumes = WallVolumes(S, FACES)
    field = 1.0 + 0.5 * S
    faces = np.append(FACES, S[-1])
    outward = volumes.face_values(field, np.ones_like(S))
    np.testing.assert_allclose(outward[1:], 1.0 + 0.5 * faces[1:], rtol=1e-13)
    inward = volumes.face_values(field, -np.ones_like(S))
    np.testing.assert_allclose(inward[:-2], 1.0 + 0.5 * FACES[:-1], rtol=1e-13)
    assert inward[-2] == inward[-1] == field[-1]


def test_the_balances_telescope():
    """Whatever the field, areas and fluxes, d/dt Σ τA equals the sources less what leaves
    through the cut to round-off."""
    rng = np.random.default_rng(3)
    volumes = WallVolumes(S, FACES)
    tau, source = 1 + rng.random(13), rng.random(13)
    area, area_rate, flux = 1 + rng.random(13), rng.standard_normal(13), rng.standard_normal(13)
    rate = volumes.rate(tau, source, area, area_rate, flux)
    assert abs(volumes.budget_residual(tau, rate, source, area, area_rate, flux)) < 1e-13


def test_the_compiled_rings_are_the_numpy_references():
    """The compiled kernel's ring integrals and balances (pollenpde.physics.tip.
    compiled_dynamics, from WallVolumes.packed) equal WallVolumes' to round-off, with the
    areal flux outwards through some faces and inwards through others (the tip's own
    runs carry it outwards everywhere)."""
    from pollenpde.physics.tip.compiled_dynamics import _ring_balance, _ring_integral

    volumes, rng = WallVolumes(S, FACES), np.random.default_rng(3)
    packed = volumes.packed()
    values, source = 1 + rng.random(len(S)), rng.standard_normal(len(S))
    area, area_rate = 1 + rng.random(len(S)), rng.standard_normal(len(S))
    flux = rng.standard_normal(len(S))
    assert np.any(flux > 0) and np.any(flux < 0)
    np.testing.assert_allclose(_ring_integral(packed, values), volumes.integral(values),
                               rtol=1e-14)  # fmt: skip
    out = np.empty(len(S))
    _ring_balance(packed, values, source, area, area_rate, flux, out)
    np.testing.assert_allclose(out, volumes.rate(values, source, area, area_rate, flux),
                               rtol=1e-13, atol=1e-15)  # fmt: skip
