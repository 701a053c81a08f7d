"""The computed streaming (docs/model.md, part 7): the Stokes solver against exact flows,
the tube's flow against the developed shank, and the vesicles riding it."""

import dataclasses

import numpy as np
import pytest
import sympy as sp
from skfem import MeshTri

from pollenpde.numerics.stokes import BoundaryVelocity, MeridianMesh, StokesOperator, TriangleMesh
from pollenpde.physics.streaming import BundleLayout, developed_profile, zero_crossings
from pollenpde.physics.streaming.flow import _calibrate
from pollenpde.physics.vesicles import VesicleParameters, build_vesicle_model, tube_geometry
from pollenpde.physics.vesicles.analysis import balance, transport_summary
from pollenpde.physics.vesicles.build import computed_flow
from pollenpde.physics.wall import solve_wall_shape

CHANNEL = BoundaryVelocity((0,))  # the axis, and a developed cut: u_r = 0


def _rectangle(n: int, width=1.0, height=1.0) -> MeridianMesh:
    grid = MeshTri.init_tensor(np.linspace(0, width, n + 1), np.linspace(0, height, n + 1))
    mesh = TriangleMesh(grid.p, grid.t)
    sides = {
        "axis": lambda x: x[0] < 1e-12,
        "wall": lambda x: x[0] > width - 1e-12,
        "bottom": lambda x: x[1] < 1e-12,
        "top": lambda x: x[1] > height - 1e-12,
    }
    return MeridianMesh(mesh, {name: mesh.facets_satisfying(test) for name, test in sides.items()})


@pytest.mark.parametrize("planar", [False, True])
def test_poiseuille_flow_under_a_uniform_axial_force(planar):
    """f = F e_z in a tube (a channel) with developed ends: u_z = F(a² − r²)/(4μ), or /(2μ)."""
    radius, force = 2.0, 1.5
    meridian = MeridianMesh.triangulate(
        {"bottom": [(0, -6), (radius, -6)], "wall": np.linspace((radius, -6), (radius, 0), 13),
         "top": [(radius, 0), (0, 0)], "axis": np.linspace((0, 0), (0, -6), 13)}, 0.5)  # fmt: skip
    operator = StokesOperator(
        meridian,
        {"axis": CHANNEL, "wall": BoundaryVelocity((0, 1)), "bottom": CHANNEL, "top": CHANNEL},
        planar=planar,
    )
    flow = operator.solve(lambda x: np.stack((0 * x[0], force + 0 * x[0])))
    r = np.linspace(0, radius, 41)
    u = flow.velocity_at(np.stack((r, np.full_like(r, -3.0))))
    exact = force * (radius**2 - r**2) / (2 if planar else 4)
    assert np.max(np.abs(u[1] - exact)) < 1e-3 * exact.max()
    assert np.max(np.abs(u[0])) < 1e-3 * exact.max()


def _manufactured():
    """An axisymmetric Stokes solution: ψ = r²(1 − r²)² cos πz, p = r² sin πz, with its force
    f = ∇p − ∇²u (μ = 1), derived here; u_r = 0 and ∂_z u_z = p at z = 1, as a developed cut."""
    r, z = sp.symbols("r z", positive=True)
    psi = r**2 * (1 - r**2) ** 2 * sp.cos(sp.pi * z)
    ur, uz, p = (
        sp.cancel(-sp.diff(psi, z) / r),
        sp.cancel(sp.diff(psi, r) / r),
        r**2 * sp.sin(sp.pi * z),
    )

    def laplacian(f):
        return sp.diff(f, r, 2) + sp.diff(f, r) / r + sp.diff(f, z, 2)

    assert sp.simplify(sp.diff(r * ur, r) / r + sp.diff(uz, z)) == 0
    force = sp.lambdify((r, z), (sp.diff(p, r) - laplacian(ur) + ur / r**2,
                                 sp.diff(p, z) - laplacian(uz)))  # fmt: skip
    velocity = sp.lambdify((r, z), (ur, uz))

    def exact(x):
        return np.stack([np.broadcast_to(c, x[0].shape) for c in velocity(x[0], x[1])])

    return (lambda x: np.stack(force(x[0], x[1]))), exact


def test_manufactured_solution_converges_at_the_elements_order():
    """P2 velocity: L² error ∝ h³; the Taylor–Hood divergence ∝ h² (of discretisation order)."""
    force, exact = _manufactured()
    errors, divergences = [], []
    for n in (6, 12, 24):
        fixed = BoundaryVelocity((0, 1), exact)
        operator = StokesOperator(
            _rectangle(n), {"axis": CHANNEL, "wall": fixed, "bottom": fixed, "top": CHANNEL},
            planar=False,
        )  # fmt: skip
        flow = operator.solve(force)
        basis = operator.velocity_basis
        x = basis.global_coordinates()
        error = np.asarray(basis.interpolate(flow.velocity)) - exact(x)
        errors.append(np.sqrt(np.sum((error[0] ** 2 + error[1] ** 2) * basis.dx * x[0])))
        divergences.append(flow.divergence_norm())
    velocity_order = np.log2(np.array(errors[:-1]) / errors[1:])
    divergence_order = np.log2(np.array(divergences[:-1]) / divergences[1:])
    assert np.all(velocity_order > 2.8), velocity_order
    assert np.all(divergence_order > 1.8), divergence_order


def _step_profile(force, radius, inner, wall_speed):
    """The developed axisymmetric shank under g = F for r > b, solved by hand: u = A + G r²/4
    inside, C + D ln r + (G − F) r²/4 outside, matched at b, −v_g at a, no net flux."""
    a, b, f = radius, inner, force
    # unknowns (A, C, D, G)
    rows = [
        [1, -1, -np.log(b), b**2 / 4 - b**2 / 4],  # u continuous at b (the F r²/4 on the right)
        [0, 0, -1 / b, b / 2 - b / 2],  # u' continuous at b
        [0, 1, np.log(a), a**2 / 4],  # u(a)
        [b**2 / 2, (a**2 - b**2) / 2, a**2 / 2 * np.log(a) - a**2 / 4 - b**2 / 2 * np.log(b)
         + b**2 / 4, a**4 / 16],  # ∫ u r dr (G's part of both pieces)
    ]  # fmt: skip
    right = [-f * b**2 / 4, -f * b / 2, -wall_speed + f * a**2 / 4, f * (a**4 - b**4) / 16]
    A, C, D, G = np.linalg.solve(np.array(rows, float), right)

    def u(r):
        return np.where(r < b, A + G * r**2 / 4, C + D * np.log(np.maximum(r, 1e-300))
                        + (G - f) * r**2 / 4)  # fmt: skip

    return u, G


def test_developed_profile_matches_the_hand_solved_step():
    radius, inner, force, wall_speed = 5.0, 3.0, 2.0, 0.1
    r, u, gradient = developed_profile(
        lambda r: np.where(r > inner, force, 0.0), radius, wall_speed, planar=False
    )
    exact, exact_gradient = _step_profile(force, radius, inner, wall_speed)
    assert np.max(np.abs(u - exact(r))) < 1e-4 * np.max(np.abs(u))
    assert gradient == pytest.approx(exact_gradient, rel=1e-4)
    assert u[-1] == pytest.approx(-wall_speed)
    assert abs(np.trapezoid(u * r, r)) < 1e-6 * np.trapezoid(np.abs(u) * r, r)


def test_developed_planar_profile_closes_and_obeys_its_equation():
    radius, wall_speed = 4.0, 0.1
    r, u, gradient = developed_profile(lambda x: np.tanh(x - 2.0), radius, wall_speed, planar=True)
    assert u[-1] == pytest.approx(-wall_speed)
    assert abs(np.trapezoid(u, r)) < 1e-6 * np.trapezoid(np.abs(u), r)
    curvature = np.gradient(np.gradient(u, r), r)[100:-100]
    assert np.allclose(curvature, gradient - np.tanh(r[100:-100] - 2.0), atol=1e-4)


@pytest.fixture(scope="module")
def wall():
    return solve_wall_shape()


def _flow(wall, **changes):
    params = VesicleParameters(flow="computed", **changes).calibrated()
    tube, theta = tube_geometry(wall, params)
    return params, tube, computed_flow(params, tube, theta)


@pytest.mark.parametrize("geometry", ["axisymmetric", "cartesian"])
def test_minimal_layout_reverses_where_the_developed_shank_does(wall, geometry):
    """Cortical bundles alone, the pressure drives the return: the zero crossing of u_z at the
    shank's mid-section is the developed profile's, to 1 %."""
    params, tube, flow = _flow(wall, geometry=geometry, bundles="cortex")
    layout = params.bundle_layout(tube.radius)
    r, u, _ = developed_profile(
        lambda r: flow.force_per_viscosity * layout.shank_force(tube.radius, r),
        tube.radius, flow.wall_speed, planar=geometry == "cartesian",
    )  # fmt: skip
    expected = zero_crossings(r, u)  # the corridor's edge, and the wall layer's (v_g < 0)
    assert len(expected) == 2 and expected[1] > tube.radius - 0.2
    lateral, speed = flow.section(tube.shank_middle)
    assert zero_crossings(lateral, speed)[0] == pytest.approx(expected[0], rel=0.01)
    assert flow.corridor_width() == pytest.approx(2 * expected[0], rel=0.01)


@pytest.mark.parametrize("geometry", ["axisymmetric", "cartesian"])
def test_face_fluxes_close_every_cell_and_every_cross_section(wall, geometry):
    """The transport's face fluxes come from ψ: each cell's net flux and each row's are zero
    (to 1e-6 of the peak flux); the Taylor–Hood divergence falls as h² under refinement."""
    params = VesicleParameters(flow="computed", geometry=geometry)
    model = build_vesicle_model(params, wall=wall)
    faces = model.raster.interior
    flux = model.operator.velocity * faces.area
    count = len(model.raster.cell_volume)
    net = np.bincount(faces.neighbor, flux, count) - np.bincount(faces.cell, flux, count)
    cut = model.raster.cut
    net += np.bincount(cut.cell, model.operator.cut_velocity * cut.area, count)  # along +z: in
    axial = faces.axis == 1
    peak = 0.0
    for level in np.unique(faces.axial[axial]):
        row = axial & (faces.axial == level)
        assert abs(flux[row].sum()) < 1e-6 * max(np.abs(flux[row]).sum(), 1e-300)
        peak = max(peak, np.abs(flux[row]).sum() / 2)
    assert np.max(np.abs(net)) < 1e-6 * peak
    assert abs(np.sum(model.operator.cut_velocity * cut.area)) < 1e-6 * peak
    coarse, fine = (_flow(wall, geometry=geometry, mesh_size=h)[2] for h in (0.8, 0.4))
    assert coarse.relative_divergence() / fine.relative_divergence() > 3.0


def test_flow_converges_under_mesh_refinement(wall):
    """The corridor and the calibrated force move by less than 1e-3 from 0.6 to 0.4 µm."""
    (_, _, coarse), (_, _, fine) = (_flow(wall, mesh_size=h) for h in (0.6, 0.4))
    assert coarse.corridor_width() == pytest.approx(fine.corridor_width(), rel=1e-3)
    assert coarse.force_per_viscosity == pytest.approx(fine.force_per_viscosity, rel=1e-3)


def test_wall_moves_back_at_the_growth_rate_in_the_tip_frame(wall):
    _, _, flow = _flow(wall, geometry="axisymmetric")
    assert flow.wall_speed == pytest.approx(7.0 / 60)  # the SI's growth rate, in µm/s
    basis = flow.operator.velocity_basis
    dofs = basis.get_dofs(flow.operator.meridian.boundaries["wall"])
    places = basis.doflocs[:, dofs.all("u^2")]
    expected = flow.wall_speed * np.sin(np.interp(-places[1], -wall.z, wall.phi, right=np.pi / 2))
    assert np.allclose(flow.solution.velocity[dofs.all("u^2")], -expected * np.sin(
        np.interp(-places[1], -wall.z, wall.phi, right=np.pi / 2)), atol=1e-12)  # fmt: skip
    assert np.allclose(flow.solution.velocity[dofs.all("u^2")][places[1] < -20], -flow.wall_speed)
    pole = flow.velocity_at([0.0], [-2e-3])  # 1 nm inside the pole, which does not move
    assert np.hypot(*pole[:, 0]) < 1e-2
    _, _, arrested = _flow(wall, geometry="axisymmetric", scenario="arrest")
    assert arrested.wall_speed == 0


def test_a_flow_faster_than_its_motors_warns(wall):
    from pollenpde.physics.streaming import FlowSpeedWarning

    with pytest.warns(FlowSpeedWarning, match="faster than myosin XI"):
        _flow(wall, streaming_speed=8.0)


def test_calibration_reaches_the_target_and_refuses_no_backward_flow(wall):
    _, _, flow = _flow(wall, streaming_speed=2.0)
    assert flow.summary()[0]["backward_speed_max"] == pytest.approx(2.0, rel=1e-9)
    forward = dataclasses.replace(flow.solution, velocity=np.abs(flow.solution.velocity))
    with pytest.raises(ValueError, match="no backward flow"):
        _calibrate(forward, forward.scaled(0.0), 3.0)


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_vesicles_ride_the_computed_flow_at_the_defaults(wall, geometry):
    """The calibrated backward speed, the corridor and the apex reported; the supply within
    3–30 × the secretion and the volume fraction below packing."""
    params = VesicleParameters(flow="computed", geometry=geometry)
    model = build_vesicle_model(params, wall=wall)
    steady = model.steady_state()
    arrest = build_vesicle_model(dataclasses.replace(params, scenario="arrest"), wall=wall)
    values, units = transport_summary(
        model, steady, (model, steady), (arrest, arrest.steady_state())
    )
    assert values["backward_speed_max"] == pytest.approx(3.0, rel=0.05)
    assert units["backward_speed_max"].startswith("µm/s")
    assert 3 <= values["delivered_over_secretion"] <= 30
    assert values["max_volume_fraction"] < 0.64
    assert values["flow_corridor_width"] > 0 and values["apex_over_peak"] > 0
    budget = balance(model, steady)
    assert abs(budget["residual"]) < 1e-9 * budget["inflow"]


def test_bundle_layout_defaults_and_refusals(wall):
    params = VesicleParameters()
    layout = params.bundle_layout(5.0)
    assert (layout.core_radius, layout.cortex_width) == (2.5, 2.5)
    r = np.linspace(0, 5, 11)
    assert np.allclose(layout.shank_force(5.0, r), np.tanh((r - 2.5) / params.shank_smoothing))
    cortex = dataclasses.replace(layout, bundles="cortex").shank_density(5.0, r)[1]
    assert not np.any(cortex)
    with pytest.raises(ValueError, match="cortex_width"):
        tube_geometry(wall, VesicleParameters(cortex_width=6.0))
    with pytest.raises(ValueError, match="bundles"):
        VesicleParameters(bundles="core")
    assert isinstance(layout, BundleLayout)


def test_a_flows_probes_are_remembered_as_copies(wall):
    """Probing the same points again gives the solution's values there (remembered, not
    recomputed), and changing what a probe returned changes nothing remembered."""
    *_, flow = _flow(wall, geometry="axisymmetric", mesh_size=0.8)
    lateral, axial = np.array([0.5, 1.0, -2.0]), np.array([-3.0, -10.0, -20.0])
    first = flow.velocity_at(lateral, axial)
    first[:] = np.nan
    again = flow.velocity_at(lateral, axial)
    direct = flow.solution.velocity_at(flow._inside(lateral, axial))
    np.testing.assert_array_equal(again[1], direct[1])
    np.testing.assert_array_equal(again[0], direct[0] * np.array([1, 1, -1]))
    assert len(flow._probes) == 1


def test_the_boundaries_are_the_triangulations_segments():
    """Each named side of a triangulated polygon is the set of mesh facets along it."""
    square = {"bottom": np.array([[0, 0], [1, 0]]), "right": np.array([[1, 0], [1, 1]]),
              "top": np.array([[1, 1], [0, 1]]), "left": np.array([[0, 1], [0, 0]])}  # fmt: skip
    meridian = MeridianMesh.triangulate(square, 0.25)
    mesh = meridian.mesh
    for name, (fixed, value) in {"bottom": (1, 0), "right": (0, 1), "top": (1, 1),
                                 "left": (0, 0)}.items():  # fmt: skip
        expected = mesh.facets_satisfying(lambda x, f=fixed, v=value: np.abs(x[f] - v) < 1e-12)
        np.testing.assert_array_equal(np.sort(meridian.boundaries[name]), np.sort(expected))
