"""The keys a job does not read, set to their defaults in what its fingerprint hashes.

A run definition holds what it was given (:mod:`pollenpde.runs.definitions`); its
fingerprint hashes what determines its result. Where a job reads only part of a
section, the rest is left out of that hash here (set to its default), so that a key
the job never reads neither reruns it nor keeps a stored result from being reused.
"""

from __future__ import annotations

from ..core.parameters import with_defaults
from ..physics.tip import TipParameters, tip_transport
from ..physics.vesicles import VesicleParameters
from ..physics.wall import WallParameters

#: The ``[vesicles]`` keys the tip does not read: it runs the steady 3-D tube with the
#: fusion law (:func:`~pollenpde.physics.tip.tip_transport` sets geometry, secretion,
#: scenario and time_run).
UNREAD_VESICLE_KEYS = (
    "secretion_profile", "mean_fusion_rate_per_min", "t_end", "interval", "time_stepping",
    "time_step_fraction",
)  # fmt: skip
#: The ``[wall]`` keys the tip does not read: its growth rate is a prediction; with a
#: measured start the dome's radius, ν and solver are the outline's too.
UNREAD_WALL_KEYS = ("growth_rate_per_min",)
MEASURED_WALL_KEYS = ("radius", "nu", "method", "num_points")


def tip_vesicles(vesicles: VesicleParameters) -> VesicleParameters:
    """The tip's transport (:func:`~pollenpde.physics.tip.tip_transport`) with the keys it
    does not read (:data:`UNREAD_VESICLE_KEYS`) at their defaults."""
    return with_defaults(tip_transport(vesicles), UNREAD_VESICLE_KEYS)


def tip_wall(wall: WallParameters, measured: bool) -> WallParameters:
    """`wall` with the keys the tip does not read at their defaults (:data:`UNREAD_WALL_KEYS`,
    and :data:`MEASURED_WALL_KEYS` if the start is a `measured` dome)."""
    return with_defaults(wall, UNREAD_WALL_KEYS + (MEASURED_WALL_KEYS if measured else ()))


def tip_keys(tip: TipParameters) -> TipParameters:
    """`tip` with the keys the tip does not read at their defaults: the position of the
    dome and the apex zones, the width of the dome zone (under the orthogonal step), the
    mechanics' keys under the orthogonal step, the secretion law's keys under the fresh
    law and the fresh law's under the secretion law, w_Φ without a fluidity zone."""
    unread = {"dome": ("fusion_position",), "apex": ("fusion_position",)}
    keys: tuple[str, ...] = unread.get(tip.fusion_zone, ())
    fresh = ("fresh_fluidity", "hardening_rate")
    secretion = ("fluidity_profile", "fluidity_width")
    if not tip.mechanical:
        keys += ("radius_mode", "extensibility_law", "flow_coupling", *secretion, *fresh)
        keys += ("fusion_width",) if tip.fusion_zone == "dome" else ()
    elif tip.extensibility_law == "fresh":
        keys += secretion
    else:
        keys += fresh + (() if tip.fluidity_profile == "zone" else ("fluidity_width",))
    return with_defaults(tip, keys)
