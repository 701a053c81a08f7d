r"""What a vesicle state shows: the flux, the budget, streaming and the apex.

:func:`flux` is J = −D∇ρ + ρv at the cell centres and :func:`balance` the
budget of a state (inflow, outflow, secretion, delivered, retrieved, content);
both use the model's faces, so the budget closes to round-off.
:func:`transport_summary` gives the numbers of the vesicle job. Units: µm, s;
ρ in vesicles/µm³ (per µm of depth on the Cartesian grid).
"""

from __future__ import annotations

import math

import numpy as np
from pde import CartesianGrid, ScalarField, VectorField

from ..constants import PACKING_LIMIT
from .model import VesicleTransportPDE


def flux(model: VesicleTransportPDE, state) -> VectorField:
    """Vesicle flux J = −D∇ρ + ρv at the cell centres (vesicles µm⁻² s⁻¹), of all the
    model's populations together.

    Each component is the mean of the flux densities through the cell's two
    faces along that axis (boundary faces with their boundary flux).
    """
    values = model.domain_values(state)
    entering, leaving = model.cut_flux(values)
    wall = model.transport.wall_flux(values)
    return face_flux_field(model, model.face_flux(values), leaving - entering, wall)


def face_flux_field(model, interior, cut, wall) -> VectorField:
    """A flux J at the cell centres (vesicles µm⁻² s⁻¹) from its faces' fluxes on the
    model's raster (vesicles/s: `interior` low → high, `cut` and `wall` outwards): each
    component the mean of the flux densities through the cell's two faces along it."""
    raster = model.raster
    result = np.zeros((2, len(raster.cell_volume)))
    faces = raster.interior
    density = interior / faces.area
    for cells in (faces.cell, faces.neighbor):
        np.add.at(result, (faces.axis, cells), density)
    boundary = ((raster.cut, cut), (raster.wall, wall))
    for faces, outward in boundary:
        np.add.at(result, (faces.axis, faces.cell), faces.sign * outward / faces.area)
    # every cell has two faces along each axis (on the axis r = 0 one of zero
    # area and zero flux), so the mean of the two is half the sum
    components = [raster.to_grid(component / 2) for component in result]
    if not isinstance(model.grid, CartesianGrid):  # (r, z, φ) on CylindricalSymGrid
        components.append(np.zeros(model.grid.shape))
    return VectorField(model.grid, np.stack(components), label="vesicle flux")


def balance(model: VesicleTransportPDE, state: ScalarField) -> dict:
    """The vesicle budget of `state` (vesicles/s and vesicles; per µm of depth in 2-D).

    Returns:
        dict with ``inflow`` and ``outflow`` at the shank cut, ``secretion``
        through the dome (``secretion_clear_zone`` the part that leaves
        from clear-zone cells), ``delivered`` and ``retrieved`` (flux across the
        front into and out of the clear zone), ``rate_of_content`` (d/dt
        of the content, from the operator), ``residual`` (inflow − outflow −
        secretion − rate_of_content, zero to round-off), ``content`` and
        ``clear_zone_content`` (vesicles).
    """
    transport, raster = model.transport, model.raster
    values = model.domain_values(state)
    entering, leaving = model.cut_flux(values)
    inflow, outflow = float(entering.sum()), float(leaving.sum())
    through_wall = transport.wall_flux(values)
    secretion = float(through_wall.sum())
    rate_of_content = float(raster.cell_volume @ model.total(transport.rate(values)))
    density = model.total(values)
    clear = raster.to_domain(model.regions["clear_zone"])
    faces = raster.interior
    crossing = clear[faces.cell] != clear[faces.neighbor]
    into_clear = model.face_flux(values) * np.where(clear[faces.neighbor], 1.0, -1.0)
    into_clear = into_clear[crossing]
    return {
        "inflow": inflow,
        "outflow": outflow,
        "secretion": secretion,
        "secretion_clear_zone": float(through_wall[clear[raster.wall.cell]].sum()),
        "delivered": float(into_clear[into_clear > 0].sum()),
        "retrieved": float(-into_clear[into_clear < 0].sum()),
        "rate_of_content": rate_of_content,
        "residual": inflow - outflow - secretion - rate_of_content,
        "content": float(raster.cell_volume @ density),
        "clear_zone_content": float(raster.cell_volume[clear] @ density[clear]),
    }


def pattern_difference(model_a, state_a, model_b, state_b) -> dict:
    """How much two vesicle patterns on the same grid differ.

    Returns:
        dict with ``density_l2``, the relative L2 difference of the densities
        normalised by their domain means, and ``flux_angle``, the ∣J∣-weighted
        mean angle between the two flux fields (rad).
    """
    if model_a.grid != model_b.grid:
        raise ValueError("the two patterns must live on the same grid")
    mask = model_a.domain_mask & model_b.domain_mask
    volume = np.broadcast_to(model_a.grid.cell_volumes, mask.shape)[mask]
    a, b = model_a.density(state_a).data[mask], model_b.density(state_b).data[mask]
    a = a / np.average(a, weights=volume)
    b = b / np.average(b, weights=volume)
    density_l2 = math.sqrt(np.sum(volume * (a - b) ** 2) / np.sum(volume * a**2))
    ja = flux(model_a, state_a).data[:, mask]
    jb = flux(model_b, state_b).data[:, mask]
    norm_a, norm_b = np.hypot(*ja), np.hypot(*jb)
    cosine = np.sum(ja * jb, axis=0) / np.maximum(norm_a * norm_b, 1e-300)
    angle = np.arccos(np.clip(cosine, -1, 1))
    weight = volume * norm_a
    return {
        "density_l2": float(density_l2),
        "flux_angle": float(np.sum(weight * angle) / np.sum(weight)),
    }


def region_density(model: VesicleTransportPDE, state: ScalarField, region: str) -> float:
    """Volume-weighted mean density of a region (vesicles/µm³)."""
    volume = np.broadcast_to(model.grid.cell_volumes, model.grid.shape)
    mask = model.regions[region]
    return float(np.average(model.density(state).data[mask], weights=volume[mask]))


def _shank_section(model) -> int:
    """Index along the axial axis of the cross-section halfway down the shank."""
    middle = model.geometry.shank_middle
    return int(np.argmin(np.abs(model.grid.axes_coords[1] - middle)))


def streaming(model, state) -> dict:
    """The reverse fountain of the vesicles' :func:`flux` (all populations) at the shank's
    mid cross-section.

    Returns:
        dict with ``cortex_flux`` and ``axis_flux`` (axial flux density at the
        outermost and the innermost cell, vesicles µm⁻² s⁻¹), ``backward_speed``
        and ``forward_speed`` (flux-weighted mean vesicle speed ∣J_y∣/ρ where
        J_y < 0 and > 0, µm/s) and ``corridor_width`` (width of the region
        with J_y < 0: in 2-D its total width, in 3-D the diameter, µm).
    """
    row = _shank_section(model)
    inside = model.domain_mask[:, row]
    lateral = model.grid.axes_coords[0][inside]
    field = flux(model, state)
    axial_flux = field.data[1][inside, row]
    density = model.density(state).data[inside, row]
    spacing = model.grid.discretization[0]
    cartesian = isinstance(model.grid, CartesianGrid)
    weight = np.full(len(lateral), spacing) if cartesian else 2 * np.pi * lateral * spacing
    backward, forward = axial_flux < 0, axial_flux > 0

    def speed(selection):
        moved = np.sum(np.abs(axial_flux[selection]) * weight[selection])
        return float(moved / max(np.sum(density[selection] * weight[selection]), 1e-300))

    if cartesian:
        width = float(backward.sum() * spacing)
    else:
        width = float(2 * (lateral[backward].max() + spacing / 2)) if backward.any() else 0.0
    order = np.argsort(np.abs(lateral))
    return {
        "cortex_flux": float(axial_flux[order[-1]]),
        "axis_flux": float(axial_flux[order[0]]),
        "backward_speed": speed(backward),
        "forward_speed": speed(forward),
        "corridor_width": width,
    }


def apex_profile(model, state) -> dict:
    """Density at the extreme apex against the dome's peak, and where the peak lies.

    Returns:
        dict with ``apex_over_peak`` (ρ in the cell at the pole over the
        largest ρ in the dome) and ``peak_distance`` (distance of that peak
        from the axis, µm).
    """
    lateral, axial = np.meshgrid(*model.grid.axes_coords, indexing="ij")
    dome = model.domain_mask & (axial > -model.wall.length)
    density = model.density(state).data
    values = np.where(dome, density, -np.inf)
    peak = np.unravel_index(np.argmax(values), values.shape)
    pole = np.where(dome, np.abs(lateral) + np.abs(axial), np.inf)
    apex = np.unravel_index(np.argmin(pole), pole.shape)
    return {
        "apex_over_peak": float(density[apex] / density[peak]),
        "peak_distance": float(abs(lateral[peak])),
    }


#: A tube counts as jammed where its largest volume fraction is above this part of
#: random close packing (choice; the regime map draws such points with a black edge).
#: Measured at 0.2 µm: the calibrated 3-D tube peaks at 0.975 of packing and delivers
#: 10 × its secretion; at v_b = 0.8 µm/s it peaks at 0.998 and delivers 0.91 ×.
JAMMED = 0.99


class JammedTubeWarning(UserWarning):
    """A steady state whose largest volume fraction sits at random close packing."""


def _ratio(numerator: float, denominator: float) -> float | None:
    """numerator / denominator, or None (undefined) where the denominator is 0."""
    return numerator / denominator if denominator > 0 else None


def transport_summary(model, steady, normal, arrest) -> tuple[dict, dict]:
    """The numbers of a steady vesicle pattern (main Fig. 4, SI Fig. 2), with units.

    Ratios whose denominator is zero (no secretion, R̄ = 0) are None, and
    ``jammed`` says whether the largest volume fraction is above
    :data:`JAMMED` × the packing limit.

    Args:
        model, steady: The model and its steady state.
        normal, arrest: (model, steady state) of normal growth and of the
            perturbation, for the SI's comparison.

    Returns:
        (values, units)
    """
    params = model.params
    budget = balance(model, steady)
    difference = pattern_difference(*normal, *arrest)
    values = dict(budget)
    values.update(
        scenario=model.scenario,
        delivered_over_secretion=_ratio(budget["delivered"], budget["secretion"]),
        clear_zone_over_shank=region_density(model, steady, "clear_zone")
        / region_density(model, steady, "shank"),
        arrest_density_l2=difference["density_l2"],
        arrest_flux_angle=difference["flux_angle"],
        secretion_continuous=model.total_secretion_capacity(),
        max_volume_fraction=float(model.density(steady).data.max() * params.vesicle_volume),
        clear_zone_volume_fraction=region_density(model, steady, "clear_zone")
        * params.vesicle_volume,
        peclet=params.forward_speed * model.wall.radius / params.diffusivity,
        supply_number=_ratio(params.inflow_volume_fraction * params.forward_speed,
                             params.mean_fusion_rate),
        **streaming(model, steady),
        **apex_profile(model, steady),
        steady_iterations=model.steady_info["iterations"],
        steady_residual=model.steady_info["residual"],
    )  # fmt: skip
    values["backward_over_forward_speed"] = values["backward_speed"] / max(
        values["forward_speed"], 1e-300
    )
    values["jammed"] = values["max_volume_fraction"] > JAMMED * PACKING_LIMIT
    values["flow"] = params.flow
    values["binding"] = params.binding
    values["cargo_corridor_width"] = values["corridor_width"]
    values["bound_fraction"] = model.bound_fraction(steady) if params.binding == "actin" else None
    if params.binding == "actin":
        values.update(binding_rate=params.binding_rate, unbinding_rate=params.unbinding_rate)
    per = "per µm depth" if isinstance(model.grid, CartesianGrid) else "3-D"
    rates = ("inflow", "outflow", "secretion", "secretion_clear_zone", "delivered", "retrieved",
             "rate_of_content", "residual", "secretion_continuous")  # fmt: skip
    units = dict.fromkeys(rates, f"vesicles/s ({per})")
    units.update(
        content=f"vesicles ({per})", clear_zone_content=f"vesicles ({per})",
        clear_zone_over_shank="mean density ratio",
        arrest_density_l2="relative L2 of ρ/⟨ρ⟩, normal vs arrest",
        arrest_flux_angle="rad, |J|-weighted, normal vs arrest",
        max_volume_fraction="φ = ρ V_ves, largest", clear_zone_volume_fraction="φ, clear-zone mean",
        peclet="v_f a / D", supply_number="ρ_s V_ves v_f / R̄ (none when R̄ = 0)",
        delivered_over_secretion="ratio (none without secretion)",
        jammed=f"largest φ above {JAMMED:g} × packing ({PACKING_LIMIT})",
        cortex_flux="vesicles µm⁻² s⁻¹ (axial, shank mid-section)",
        axis_flux="vesicles µm⁻² s⁻¹ (axial, shank mid-section)",
        backward_speed="µm/s (mean |J|/ρ where J backward)",
        forward_speed="µm/s (mean |J|/ρ where J forward)",
        corridor_width="µm (where J points backward)",
        apex_over_peak="ρ at the pole / largest ρ in the dome", peak_distance="µm from the axis",
        steady_iterations="Newton iterations", steady_residual="‖dρ/dt‖ / ‖Σ|F|/V‖",
        backward_over_forward_speed="ratio", flow="prescribed (motors) or computed (Stokes)",
        binding="none (one population) or actin (bound and free cargo, part 9)",
        cargo_corridor_width="µm, where the cargo's flux (bound and free) points backward "
        "(what vSTICS measures; the fluid's is flow_corridor_width)",
        bound_fraction="Σ V ρ_b / Σ V ρ (none without binding)",
        binding_rate="1/s (k_on where the filaments are)", unbinding_rate="1/s (k_off)",
    )  # fmt: skip
    if model.flow is not None:
        flow_values, flow_units = model.flow.summary()
        values.update(flow_values)
        units.update(flow_units)
    return values, units
