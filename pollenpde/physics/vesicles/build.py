"""Building the vesicle transport of a tube (part 4, docs/model.md): the tube and its
band's orientation (:func:`tube_geometry`), the computed streaming it rides
(:func:`computed_flow`, part 7), and the model, one population
(:class:`~pollenpde.physics.vesicles.model.VesicleTransportPDE`) or bound and free cargo
(:class:`~pollenpde.physics.vesicles.cargo.CargoTransportPDE`, part 9):
:func:`build_vesicle_model`.

Units: µm, s.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ..constants import GROWTH_RATE_PER_MIN
from ..fringe import fringe_front, orientation_profile
from ..streaming.mesh_budget import flow_mesh_triangles
from ..tube import TubeGeometry
from ..wall import WallShape, solve_wall_shape
from .cargo import CargoTransportPDE
from .model import VesicleTransportPDE, dome_total
from .parameters import VesicleParameters


def tube_geometry(
    wall: WallShape, params: VesicleParameters, profile: Callable | None = None
) -> tuple[TubeGeometry, Callable]:
    """The tube of `params` in the dome `wall`, and the orientation Θ(∣x∣) of its band.

    Every geometric impossibility is found here, before a grid exists, and
    named by the key that causes it.

    Raises:
        ValueError: if the dome and the fringe band do not fit above the shank cut,
            the core is not inside the tube, the tube is narrower
            than the capillary length at d_F, the fringe band reaches beyond
            the shank cut, or the computed flow's mesh is too coarse or too
            large. (The front may meet the wall on the dome or, d_F behind a
            short dome, on the shank, where L = a.)
    """
    params = params.at_radius(wall.radius)
    radius, distance = wall.radius, params.fringe_distance
    for key in ("core_radius", "cortex_width"):
        value = getattr(params, key)
        if value is not None and value >= radius:
            raise ValueError(
                f"{key} = {value} µm must be smaller than the tube radius a = {radius:.4g} µm"
            )
    if params.flow == "computed":
        flow_mesh_triangles(radius, params.shank_length, params.mesh_size)
    half_width = TubeGeometry.fringe_half_width(wall, distance)
    if half_width <= params.capillary_length:
        raise ValueError(
            f"fringe_distance = {distance} µm puts the front where the dome's radius is "
            f"{half_width:.3g} µm, not above capillary_length = {params.capillary_length} µm; "
            f"raise fringe_distance or lower capillary_length"
        )
    theta = orientation_profile(params.orientation if profile is None else profile, half_width)
    front = fringe_front(theta, half_width, capillary_length=params.capillary_length)
    reach = distance + front.depth + params.band_width
    if params.shank_length <= reach:
        raise ValueError(
            f"band_width = {params.band_width} µm with fringe_distance = {distance} µm and "
            f"the front's depth {front.depth:.3g} µm reaches {reach:.4g} µm behind the tip, "
            f"beyond shank_length = {params.shank_length} µm; lower band_width or "
            f"fringe_distance, or raise shank_length"
        )
    depth = float(-np.min(wall.z))
    if depth + params.band_width >= params.shank_length:
        raise ValueError(
            f"the dome (a = {radius:.4g} µm) is {depth:.4g} µm deep: with band_width = "
            f"{params.band_width} µm it does not fit the modelled tube, shank_length = "
            f"{params.shank_length} µm; raise shank_length above "
            f"{depth + params.band_width:.4g} µm"
        )
    tube = TubeGeometry(
        wall, front, fringe_distance=distance, band_width=params.band_width,
        shank_length=params.shank_length,
    )  # fmt: skip
    return tube, theta


def wall_speed(params: VesicleParameters, growth_rate: float | None) -> float:
    """The wall's backward speed in the tip frame (µm/s): v_g = `growth_rate` (None: the
    SI's 7 µm/min) in normal growth, 0 where the tube does not grow (growth arrest, and
    blocked secretion, which leaves the wall no material)."""
    if params.scenario != "normal":
        return 0.0
    return GROWTH_RATE_PER_MIN / 60 if growth_rate is None else float(growth_rate)


def check_streaming_speed(params: VesicleParameters, growth_rate: float | None) -> None:
    """Refuse a computed flow whose ``streaming_speed`` the wall's own speed reaches: in
    the tip frame the wall moves backwards at v_g, so the flow's fastest backward speed
    is at least v_g without any motor, and no force can be calibrated to a slower one.

    Args:
        params: The vesicle parameters (checked only where ``flow = "computed"``).
        growth_rate: v_g in µm/s (None: the SI's; :func:`wall_speed`).

    Raises:
        ValueError: naming both speeds and the keys to change.
    """
    speed = wall_speed(params, growth_rate)
    if params.flow == "computed" and params.streaming_speed <= speed:
        raise ValueError(
            f"streaming_speed = {params.streaming_speed} µm/s is not faster than the wall "
            f"itself moves in the tip frame ([wall] growth_rate_per_min = "
            f"{60 * speed:.4g} µm/min = {speed:.4g} µm/s): the motors must drive "
            f"the cytoplasm faster than the wall; raise streaming_speed (STICS: 1–3 µm/s)"
        )


def computed_flow(
    params: VesicleParameters, tube: TubeGeometry, theta: Callable,
    growth_rate: float | None = None, parts=None,
):  # fmt: skip
    """The streaming that the bundles of `params` drive in `tube` (docs/model.md, part 7),
    the fringe's force along Θ(∣x∣) = `theta`, calibrated to ``streaming_speed``: a
    :class:`~pollenpde.physics.streaming.flow.CytoplasmicFlow` (not annotated, so that
    the documentation reads the signature without loading scikit-fem).

    Args:
        params, tube, theta: The vesicle parameters, the tube and its band's Θ(∣x∣).
        growth_rate: v_g in µm/s, the wall's backward speed in the tip frame (None: the
            SI's 7 µm/min); 0 unless the tube grows (growth arrest, and blocked
            secretion, which leaves the wall no material).
        parts: The Stokes solves of this tube and layout at any wall speed
            (:class:`~pollenpde.physics.streaming.flow.StreamingParts`), or None: solved.

    Raises:
        ValueError: for a layout that drives no backward flow, or a streaming speed
            that the wall's own speed reaches (:func:`check_streaming_speed`).
    """
    from ..streaming import CytoplasmicFlow  # lazy: scikit-fem only where a flow is computed

    params = params.at_radius(tube.radius)
    check_streaming_speed(params, growth_rate)
    speed = wall_speed(params, growth_rate)
    return CytoplasmicFlow(
        tube, theta, params.bundle_layout(tube.radius),
        planar=params.geometry == "cartesian", mesh_size=params.mesh_size,
        backward_speed=params.streaming_speed, wall_speed=speed, parts=parts,
    )  # fmt: skip


#: The computed flows built in this process, most recent last (:func:`_shared_flow`).
_FLOWS: OrderedDict = OrderedDict()
#: Their Stokes solves, which flows of one tube at different wall speeds share.
_PARTS: OrderedDict = OrderedDict()
#: How many :data:`_FLOWS` (and :data:`_PARTS`) keeps (a flow holds its mesh and
#: solution: about a megabyte).
FLOWS_KEPT = 8
#: The vesicle parameters that a computed flow does not depend on and that one run varies:
#: the supply (calibrated), where the dome secretes, and the scenario (the flow takes
#: only the wall's speed from it, which the key holds).
NOT_THE_FLOWS = ("inflow_density", "secretion_profile", "scenario")


def _shared_flow(params, wall: WallShape, profile, growth_rate, build: Callable):
    """The computed flow ``build(parts)`` makes, built once for each distinct key: the
    vesicle parameters but :data:`NOT_THE_FLOWS`, the wall's speed in the tip frame, the
    dome's meridian (its points' bytes) and the band's orientation (a named one's key, a
    measured profile by its data, any other hashable callable by itself; an unhashable one
    is not shared). Its Stokes solves, `parts` (None: not yet solved), are shared by the
    flows of every wall speed under the rest of that key. A calibration, a scorecard and
    their scenarios build the same tube's flow ten times over; it is solved once."""
    shared = replace(params, **{name: VesicleParameters.__dataclass_fields__[name].default
                                for name in NOT_THE_FLOWS})  # fmt: skip
    meridian = tuple(
        np.asarray(points, dtype=float).tobytes() for points in (wall.r, wall.z, wall.s)
    )
    tube = (shared, meridian, profile)
    key = (tube, wall_speed(params, growth_rate))
    try:
        hash(key)
    except TypeError:  # (a profile that cannot be a key: built each time)
        return build(None)
    if key not in _FLOWS:
        _FLOWS[key] = build(_PARTS.get(tube))
        _PARTS[tube] = _FLOWS[key].parts
    for cache, name in ((_FLOWS, key), (_PARTS, tube)):
        cache.move_to_end(name)
        while len(cache) > FLOWS_KEPT:
            cache.popitem(last=False)
    return _FLOWS[key]


def build_vesicle_model(
    params: VesicleParameters | None = None,
    *,
    wall: WallShape | None = None,
    profile: Callable | None = None,
    fusion: Callable | None = None,
    growth_rate: float | None = None,
) -> VesicleTransportPDE:
    """Build the vesicle transport model of the default tube (or of a given wall).

    Example:
        >>> model = build_vesicle_model(VesicleParameters(spacing=0.4, scenario="arrest"))

    Args:
        params: The :class:`VesicleParameters` (default: the defaults), among them
            ``geometry`` (``"cartesian"``, the paper's 2-D section, or
            ``"axisymmetric"``) and ``scenario``: ``"normal"``; ``"arrest"``
            (growth arrest, SI Fig. 2: R = 0, the front does not advance,
            delivery and retrieval kept); or ``"no-secretion"`` (exocytosis
            blocked, streaming kept). In this reconstruction the tip frame
            carries no bulk flow, so both perturbations set R = 0 and give the
            same transport.
        wall: The dome's shape (default: :func:`~pollenpde.physics.wall.solve_wall_shape`).
        profile: A measured Θ(∣x∣) in the fringe band, a callable of the
            distance from the axis in µm (e.g. Θ̄(x) of an actin run scaled to
            the half-width L), instead of the named ``params.orientation``.
        fusion: k(s) in µm/s of ``params.secretion = "fusion"`` (part 5), a callable of
            the wall's arc length s (µm).
        growth_rate: v_g in µm/s of the computed flow's wall (:func:`computed_flow`;
            None: the SI's 7 µm/min).

    Raises:
        ValueError: for a tube that cannot exist (:func:`tube_geometry`).

    The tube's lengths follow the dome's radius (``params.size_scaling``,
    :meth:`~pollenpde.physics.vesicles.VesicleParameters.at_radius`).
    """
    wall = solve_wall_shape() if wall is None else wall
    params = (VesicleParameters() if params is None else params).calibrated().at_radius(wall.radius)
    tube, theta = tube_geometry(wall, params, profile)
    raster = tube.rasterize(tube.make_grid(params.geometry, params.spacing))
    flow = None
    if params.flow == "computed":
        flow = _shared_flow(params, wall, profile, growth_rate, lambda parts: computed_flow(
            params, tube, theta, growth_rate, parts))  # fmt: skip
    deposition = np.zeros_like(wall.s)
    if params.scenario == "normal":
        deposition = wall.calibrated_deposition_rate(params.mean_fusion_rate)
    if params.secretion_profile == "shoulder":  # the same total, mirrored to the equator
        cartesian = params.geometry == "cartesian"
        mirrored = np.interp(wall.arc_length - wall.s, wall.s, deposition)
        total = dome_total(wall, mirrored, cartesian)
        if total > 0:
            deposition = mirrored * dome_total(wall, deposition, cartesian) / total
    model = CargoTransportPDE if params.binding == "actin" else VesicleTransportPDE
    return model(params, tube, raster, theta, deposition, fusion, flow)
