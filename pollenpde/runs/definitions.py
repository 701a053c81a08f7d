"""Run definitions: one frozen object per job holds everything that determines its result.

A run definition has one field per configuration section that the job reads
(the parameter classes of the physics modules) and, where a job takes one, a
measured orientation profile as data. Its :meth:`~RunDefinition.to_dict` is
canonical: it round-trips through TOML (:func:`~pollenpde.runs.config.load_config`)
and through a storage file's info, and its :meth:`~RunDefinition.fingerprint`
is a hash of it. The command line, sweeps, storage, resume, replay and the
report all build and compare these objects, so two runs with equal
fingerprints compute the same thing.

=========== =============================================== =====================
job         sections                                         data
=========== =============================================== =====================
wall        ``[wall]``
fringe      ``[fringe]``                                     measured Θ(x)
actin       ``[actin]`` (its time settings included)
vesicles    ``[wall]``, ``[vesicles]`` (geometry, scenario,  measured Θ(x)
            time settings included)
reproduce   all sections (part 5 the tip's)
tip         ``[wall]`` (a, τ, the SI's ν), ``[vesicles]``       measured outline
            (transport; always the 3-D tube, fusion law),
            ``[tip]`` (fingerprinted without the keys it
            does not read: ``runs.unread``)
=========== =============================================== =====================
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import typing
from typing import ClassVar

from ..core.checks import shown
from ..core.version import VERSION
from ..physics.actin import ActinParameters
from ..physics.fringe import FringeParameters, fringe_front
from ..physics.growth import (
    GrowthAnalysis,
    Kymograph,
    NoEdgeError,
    ReversedRecordError,
    analyse_growth,
    analyse_track,
    check_record_size,
    even_times,
    tip_end_is_first,
    tube_is_dark,
)
from ..physics.growth.parameters import GrowthParameters
from ..physics.tip import (
    TipParameters,
    check_zone_on_dome,
    sized_tip,
    tip_transport,
    transport_on,
)
from ..physics.tip.dynamics_parameters import DynamicsParameters
from ..physics.tube import TubeGeometry, grid_shape
from ..physics.vesicles import (
    CALIBRATIONS,
    VesicleParameters,
    build_vesicle_model,
    check_streaming_speed,
    computed_flow,
    tube_geometry,
)
from ..physics.wall import WallParameters
from .claim_targets import ActinClaimTargets
from .config import SECTIONS, ReproduceParameters
from .measured import MeasuredContour, MeasuredOrientation, measured_orientation
from .records import KymographRecord, MeasuredGrowth, RecordData, TipTrackRecord
from .unread import tip_keys, tip_vesicles, tip_wall


class RunDefinition:
    """Everything that determines a job's result (base of the job definitions)."""

    #: The job's name (a key of :data:`DEFINITIONS`, and of the command's jobs).
    job: ClassVar[str]
    #: Whether the job analyses a lab's record (a data file that a sweep cannot carry).
    needs_record: ClassVar[bool] = False

    @classmethod
    def sections(cls) -> list[str]:
        """The configuration sections this job reads."""
        return [field.name for field in dataclasses.fields(cls) if field.name in SECTIONS]  # type: ignore[arg-type]

    @classmethod
    def from_config(cls, config):
        """The definition of this job from a :class:`~pollenpde.runs.config.Config`."""
        return cls(**{name: getattr(config, name) for name in cls.sections()})

    def to_dict(self) -> dict:
        """The canonical dict: the job, every section's values and any data."""
        result: dict = {"job": self.job}
        for field in dataclasses.fields(self):  # type: ignore[arg-type]
            value = getattr(self, field.name)
            if isinstance(value, RecordData):  # (its digest, not its numbers)
                result[field.name] = value.to_dict()
            else:
                result[field.name] = None if value is None else dataclasses.asdict(value)
        return json.loads(json.dumps(result))  # tuples become lists, as in TOML and JSON

    def read_dict(self) -> dict:
        """:meth:`to_dict` with the keys the job does not read at their defaults
        (:mod:`pollenpde.runs.unread`): what determines its result, which the
        fingerprint hashes."""
        return self.to_dict()

    def _sections_as(self, **sections) -> dict:
        """:meth:`to_dict` with each of `sections` (a section's name → its parameters)."""
        result = self.to_dict()
        for name, value in sections.items():
            result[name] = json.loads(json.dumps(dataclasses.asdict(value)))
        return result

    @classmethod
    def from_dict(cls, data: dict):
        """Rebuild a definition from :meth:`to_dict` (or a storage file's info)."""
        if data.get("job") != cls.job:
            raise ValueError(
                f"a {cls.job} definition needs job = {cls.job!r}, got {shown(data.get('job'))}"
            )
        hints = typing.get_type_hints(cls)
        values = {}
        for field in dataclasses.fields(cls):  # type: ignore[arg-type]
            value = data.get(field.name)
            if value is not None and "sha256" in value:
                raise ValueError(
                    f"a {cls.job} definition holds its {field.name} {value.get('source')!r} "
                    f"by its digest only: read the file again to run it"
                )
            kinds = [k for k in typing.get_args(hints[field.name]) if k is not type(None)]
            values[field.name] = (
                None if value is None else _kind_of(kinds or [hints[field.name]], value)(**value)
            )
        return cls(**values)

    def fingerprint(self) -> str:
        """A stable hash of :meth:`read_dict`, the package version and the calibration
        table (16 hex digits): a value left "none" is the geometry's calibrated one
        (:data:`~pollenpde.physics.vesicles.CALIBRATIONS`), so a changed table must not
        match a run stored under the old one."""
        calibrations = {name: dataclasses.asdict(value) for name, value in CALIBRATIONS.items()}
        text = json.dumps(
            [VERSION, self.read_dict(), calibrations], sort_keys=True, ensure_ascii=True
        )
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def differences(self, other: RunDefinition) -> list[str]:
        """The keys that the jobs read in which two definitions differ, as
        ``section.key: this → other``."""
        return _differences(self.read_dict(), other.read_dict())


def _kind_of(kinds: list, value: dict) -> type:
    """The one of a field's dataclass `kinds` whose fields `value` holds (the first, if
    only one)."""
    if len(kinds) == 1:
        return kinds[0]
    for kind in kinds:
        if {field.name for field in dataclasses.fields(kind)} == set(value):
            return kind
    raise ValueError(f"no kind of {kinds} has the fields {sorted(value)}")


def _differences(a: dict, b: dict, prefix: str = "") -> list[str]:
    found = []
    for key in dict.fromkeys([*a, *b]):
        left, right = a.get(key), b.get(key)
        if isinstance(left, dict) and isinstance(right, dict):
            found += _differences(left, right, f"{prefix}{key}.")
        elif left != right:
            found.append(f"{prefix}{key}: {_short(left)} → {_short(right)}")
    return found


def _short(value) -> str:
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= 40 else text[:37] + "..."


@dataclasses.dataclass(frozen=True)
class WallRun(RunDefinition):
    """The wall job: the shape of the dome (part 1)."""

    job: ClassVar[str] = "wall"
    wall: WallParameters = WallParameters()
    contour: MeasuredContour | None = None

    def make_shape(self, progress: bool = False):
        """The dome: fitted to the measured contour if there is one (with a progress bar
        if asked for), else solved."""
        return dome_shape(self.wall, self.contour, progress)


def dome_shape(wall: WallParameters, contour: MeasuredContour | None, progress: bool = False):
    """The dome of a run: the measured outline's shape if there is one (the ``[wall]``
    radius and ν are then unused), else the one solved from `wall`."""
    return wall.make_shape() if contour is None else contour.shape(progress)


@dataclasses.dataclass(frozen=True)
class FringeRun(RunDefinition):
    """The fringe job: the front and its tail (part 3), from a named or measured Θ(x)."""

    job: ClassVar[str] = "fringe"
    fringe: FringeParameters = FringeParameters()
    orientation: MeasuredOrientation | None = None

    def make_front(self, orientation=None):
        """The front of the measured profile, the named one, or `orientation` if given."""
        params = self.fringe
        if orientation is None:
            orientation = params.orientation if self.orientation is None else self.orientation
        return fringe_front(
            orientation, params.length, speed_ratio=params.speed_ratio,
            capillary_length=params.capillary_length, num_points=params.num_points,
            sigmoid_width=params.sigmoid_width,
        )  # fmt: skip


@dataclasses.dataclass(frozen=True)
class ActinRun(RunDefinition):
    """The actin job: a time run of SI eq. 18 (part 2)."""

    job: ClassVar[str] = "actin"
    actin: ActinParameters = ActinParameters()
    actin_claims: ActinClaimTargets = ActinClaimTargets()


@dataclasses.dataclass(frozen=True)
class VesicleRun(RunDefinition):
    """The vesicle job: transport in the tube (part 4), with the wall it lives in."""

    job: ClassVar[str] = "vesicles"
    wall: WallParameters = WallParameters()
    vesicles: VesicleParameters = VesicleParameters()
    orientation: MeasuredOrientation | None = None
    contour: MeasuredContour | None = None

    def __post_init__(self):
        # refuse an outline that does not fit, a tube that cannot exist, or a grid that
        # is too coarse or too large, before anything is computed
        if self.vesicles.secretion == "fusion":
            raise ValueError(
                "[vesicles] secretion = 'fusion' is the law of the self-consistent tip: run "
                "pollenpde tip, whose [tip] section sets the fusion zone"
            )
        shape = self.make_shape()
        try:
            check_streaming_speed(self.vesicles, self.wall.growth_rate)
            tube_geometry(shape, self.vesicles, self.orientation)
            sized = self.vesicles.at_radius(shape.radius)
            grid_shape(sized.geometry, shape.radius, sized.shank_length, sized.spacing)
        except ValueError as err:
            raise ValueError(f"[vesicles] {err}") from err

    def make_shape(self):
        """The dome the vesicles live in: the measured outline's, or the solved one."""
        return dome_shape(self.wall, self.contour)

    def make_model(self, scenario: str | None = None):
        """The :class:`~pollenpde.physics.vesicles.VesicleTransportPDE` (of `scenario` if given)."""
        params = self.vesicles
        if scenario is not None:
            params = dataclasses.replace(params, scenario=scenario)
        return build_vesicle_model(
            params, wall=self.make_shape(), profile=self.orientation,
            growth_rate=self.wall.growth_rate,
        )  # fmt: skip

    def comparison_scenario(self) -> str:
        """The scenario the SI compares this run with: arrest for normal growth, else normal."""
        return "arrest" if self.vesicles.scenario == "normal" else "normal"


@dataclasses.dataclass(frozen=True)
class TipRun(RunDefinition):
    """The tip job: the self-consistent tip (part 5). The transport is ``[vesicles]`` in
    the 3-D tube with the fusion law; the radius a, the thickness τ and the start (the
    SI's dome) are ``[wall]``'s, or a measured outline's dome and radius. A key the tip
    does not read is left out of its fingerprint (:meth:`read_dict`)."""

    job: ClassVar[str] = "tip"
    wall: WallParameters = WallParameters()
    vesicles: VesicleParameters = VesicleParameters()
    tip: TipParameters = TipParameters()
    contour: MeasuredContour | None = None
    measured_growth: MeasuredGrowth | None = None

    def __post_init__(self):
        try:
            transport = tip_transport(self.vesicles)
            start = self.make_start()
            check_streaming_speed(transport, self.wall.growth_rate)
            sized = transport_on(start, transport.at_radius(start.radius))
            tube_geometry(start, sized)
            grid_shape("axisymmetric", start.radius, sized.shank_length, sized.spacing)
        except ValueError as err:
            raise ValueError(f"[vesicles] {err}") from err
        try:
            check_zone_on_dome(sized_tip(self.tip, self.vesicles, start.radius), start)
        except ValueError as err:
            raise ValueError(f"[tip] {err}") from err

    def read_dict(self) -> dict:
        """:meth:`to_dict` with the ``[wall]``, ``[vesicles]`` and ``[tip]`` keys the tip
        does not read at their defaults (:mod:`pollenpde.runs.unread`)."""
        return self._sections_as(
            vesicles=tip_vesicles(self.vesicles), tip=tip_keys(self.tip),
            wall=tip_wall(self.wall, self.contour is not None),
        )  # fmt: skip

    def make_start(self):
        """The dome the loop starts from and holds the radius of: the measured outline's,
        or the SI's dome of ``[wall]``."""
        return dome_shape(self.wall, self.contour)


def at_measured_growth(
    wall: WallParameters, vesicles: VesicleParameters, growth: MeasuredGrowth
) -> tuple[WallParameters, VesicleParameters]:
    """`wall` and `vesicles` at a measured growth rate v: ``[wall] growth_rate_per_min``
    = v, and the mean deposition R̄ = N_V V_ves / S_A of ``[vesicles]`` scaled by v / the
    ``[wall]`` growth rate, as the SI calibrates N_V (the vesicles that build the wall at
    its growth rate)."""
    scale = growth.rate_per_min / wall.growth_rate_per_min
    try:
        return (
            dataclasses.replace(wall, growth_rate_per_min=growth.rate_per_min),
            dataclasses.replace(
                vesicles, mean_fusion_rate_per_min=vesicles.mean_fusion_rate_per_min * scale
            ),
        )
    except ValueError as err:
        raise ValueError(
            f"--growth {growth.source}: its mean growth rate cannot be the model's ([wall] "
            f"{err}); check the record's pixel size and frame interval"
        ) from err


@dataclasses.dataclass(frozen=True)
class ReproduceRun(RunDefinition):
    """The whole model: wall → actin → fringe → vesicles, then the self-consistent tip."""

    job: ClassVar[str] = "reproduce"
    wall: WallParameters = WallParameters()
    fringe: FringeParameters = FringeParameters()
    actin: ActinParameters = ActinParameters()
    vesicles: VesicleParameters = VesicleParameters()
    reproduce: ReproduceParameters = ReproduceParameters()
    actin_claims: ActinClaimTargets = ActinClaimTargets()
    tip: TipParameters = TipParameters()
    contour: MeasuredContour | None = None
    measured_growth: MeasuredGrowth | None = None

    def __post_init__(self):
        # checks the outline, the tube, the vesicle grid and the tip before anything runs
        wall, vesicles = self.growth_inputs()
        VesicleRun(wall, vesicles, contour=self.contour)
        self.tip_run()

    def growth_inputs(self) -> tuple[WallParameters, VesicleParameters]:
        """``[wall]`` and ``[vesicles]`` as the parts run them: as given, or at the measured
        growth rate (:func:`at_measured_growth`)."""
        if self.measured_growth is None:
            return self.wall, self.vesicles
        return at_measured_growth(self.wall, self.vesicles, self.measured_growth)

    def tip_run(self, shape_builder: str | None = None) -> TipRun:
        """Part 5, the self-consistent tip, on the dome of parts 1–4 (the measured
        outline's, if there is one), with the transport of ``[vesicles]``; its shape
        built by `shape_builder` (default ``[tip] shape_builder``: the mechanics or the
        orthogonal step)."""
        tip = self.tip
        if shape_builder is not None:
            tip = dataclasses.replace(tip, shape_builder=shape_builder)
        wall, vesicles = self.growth_inputs()
        return TipRun(wall, vesicles, tip, self.contour, self.measured_growth)

    def parts(self, actin_profile=None, source: str | None = None) -> dict[str, RunDefinition]:
        """The definitions of the four parts; the actin profile feeds parts 3 and 4.

        Args:
            actin_profile: (x, L, Θ̄(x) at t_i, the :class:`~pollenpde.physics.actin.LineFit`
                of Θ̄) of the actin run, or None before it has run.
            source: Which Θ(x) parts 3 and 4 take (default
                ``reproduce.actin_orientation``): ``"eq. 22"``, the fitted
                line sampled at x (``"fitted"``) or Θ̄(x) (``"measured"``), each
                scaled onto the part's half-width and put on the cone's branch
                (:func:`measured_orientation`).
        """
        source = self.reproduce.actin_orientation if source is None else source
        wall, vesicles = self.growth_inputs()
        front = vesicle = None
        if source != "eq. 22" and actin_profile is not None:
            x, length, theta, line = actin_profile
            if source == "fitted":
                theta = line(x)
            label = f"actin run ({source})"
            front = measured_orientation(x, length, theta, self.fringe.length, label)
            half_width = TubeGeometry.fringe_half_width(
                dome_shape(wall, self.contour), vesicles.fringe_distance
            )
            vesicle = measured_orientation(x, length, theta, half_width, label)
        return {
            "wall": WallRun(wall, self.contour),
            "actin": ActinRun(self.actin, self.actin_claims),
            "fringe": FringeRun(self.fringe, front),
            "vesicles": VesicleRun(wall, vesicles, vesicle, self.contour),
        }


@dataclasses.dataclass(frozen=True)
class GrowRun(RunDefinition):
    """The grow job: part 6's tip in time (part 8), from the steady tip of ``[wall]``,
    ``[vesicles]`` and ``[tip]`` (as the tip job solves it), perturbed and regulated as
    ``[dynamics]`` says."""

    job: ClassVar[str] = "grow"
    wall: WallParameters = WallParameters()
    vesicles: VesicleParameters = VesicleParameters()
    tip: TipParameters = TipParameters()
    dynamics: DynamicsParameters = DynamicsParameters()
    #: The scale of a lab's record set beside the run (``--compare``).
    growth: GrowthParameters = GrowthParameters()
    #: A lab's record set beside the run (``--compare``), analysed as the growth job does.
    compared: KymographRecord | TipTrackRecord | None = None

    def __post_init__(self):
        if self.compared is not None:
            self.comparison()  # (refuses a record without its scale, before anything runs)
        self.tip_run()  # (refuses a tip that cannot be, before anything runs)
        if not self.tip.mechanical:
            raise ValueError(
                "[tip] shape_builder = 'orthogonal' builds no wall mechanics to evolve: the "
                "grow job needs 'mechanics'"
            )
        fresh = self.tip.extensibility_law == "fresh"
        if self.dynamics.regulator == "calcium-hardening" and not fresh:
            raise ValueError(
                "[dynamics] regulator = 'calcium-hardening' changes the fresh law's k: set "
                "[tip] extensibility_law = 'fresh', or regulator = 'calcium-exocytosis'"
            )

    def tip_run(self) -> TipRun:
        """The steady tip the run starts from (the tip job's definition)."""
        return TipRun(self.wall, self.vesicles, self.tip)

    def comparison(self) -> GrowthRun:
        """The growth job's definition of the compared record."""
        return GrowthRun(self.growth, self.compared)

    def read_dict(self) -> dict:
        """:meth:`to_dict` with the tip's unread keys at their defaults (:class:`TipRun`),
        without the compared record and its scale: the run does not depend on them."""
        return {**self.tip_run().read_dict(), "job": self.job,
                "dynamics": self.to_dict()["dynamics"]}  # fmt: skip

    @classmethod
    def from_dict(cls, data: dict):
        """:meth:`RunDefinition.from_dict` without the compared record, which a stored
        definition holds by its digest only (the frames do not depend on it)."""
        return super().from_dict({**data, "compared": None})


@dataclasses.dataclass(frozen=True)
class FlowRun(RunDefinition):
    """The flow job: the streaming that myosin drives along the bundles (part 7), in the
    tube of part 4 (the measured outline's, if there is one)."""

    job: ClassVar[str] = "flow"
    wall: WallParameters = WallParameters()
    vesicles: VesicleParameters = VesicleParameters()
    contour: MeasuredContour | None = None

    def __post_init__(self):
        VesicleRun(self.wall, self.computed, contour=self.contour)  # refuses a tube that can't be

    @property
    def computed(self) -> VesicleParameters:
        """The vesicle parameters with ``flow = "computed"`` (their layout and calibration)."""
        return dataclasses.replace(self.vesicles, flow="computed")

    def make_flow(self):
        """The calibrated :class:`~pollenpde.physics.streaming.flow.CytoplasmicFlow`."""
        tube, theta = tube_geometry(dome_shape(self.wall, self.contour), self.computed)
        return computed_flow(self.computed, tube, theta, self.wall.growth_rate)


@dataclasses.dataclass(frozen=True)
class GrowthRun(RunDefinition):
    """The growth job: a lab's kymograph, its tip, growth rate and oscillation. The
    definition holds the record, its dict (and so its fingerprint and summary) the
    record's digest; a record is checked when it is set (its scale given, enough frames),
    and its tip when it is analysed."""

    job: ClassVar[str] = "growth"
    needs_record: ClassVar[bool] = True
    growth: GrowthParameters = GrowthParameters()
    record: KymographRecord | TipTrackRecord | None = None

    def __post_init__(self):
        if isinstance(self.record, TipTrackRecord):
            self.record.values(self.growth.pixel_size)  # (a track in pixels needs the size)
            try:
                frames = len(even_times(self.record.time))
            except ValueError as err:
                raise ValueError(f"{self.record.source}: {err}") from err
            check_record_size(frames, self.record.source)
            return
        if self.record is None:
            return
        for key, flag in (("pixel_size", "--pixel-size"), ("frame_interval", "--frame-interval")):
            if self.scale(key) is None:
                raise ValueError(
                    f"{self.record.source}: give the record's {key.replace('_', ' ')} "
                    f"({flag} or [growth] {key}): the file does not carry it"
                )
        check_record_size(self.kymograph().frames, self.record.source)

    def analyse(self) -> GrowthAnalysis:
        """The record's tip (a kymograph's), growth rate and oscillation.

        Raises:
            ~pollenpde.physics.growth.NoEdgeError: for a kymograph with no tip edge to
                follow, saying whether time may run along its other axis.
        """
        if isinstance(self.record, TipTrackRecord):
            record = self.record
            value = record.values(self.growth.pixel_size)
            return analyse_track(record.time, value, record.kind, record.source)
        kymograph = self.kymograph()
        try:
            return analyse_growth(kymograph)
        except NoEdgeError as err:
            other = "columns" if self.growth.time_axis == "rows" else "rows"
            raise NoEdgeError(
                f"{kymograph.source}: {err}; is time along its {other}? ([growth] "
                f"time_axis = {other!r})"
            ) from err

    def scale(self, key: str) -> float | None:
        """``[growth]`` `key` (``pixel_size`` or ``frame_interval``), or where it is not
        given the kymograph file's own (an ImageJ TIFF's calibration)."""
        given = getattr(self.growth, key)
        if given is not None or not isinstance(self.record, KymographRecord):
            return given
        time = self.growth.time_axis
        if key == "frame_interval":
            return self.record.step(time, "s")
        return self.record.step("columns" if time == "rows" else "rows", "µm")

    def kymograph(self) -> Kymograph:
        """The record oriented: one row per frame, the tip moving to larger columns."""
        if not isinstance(self.record, KymographRecord):
            raise ValueError("the growth job needs a kymograph")
        data = self.record.array
        if self.growth.time_axis == "columns":
            data = data.T
        try:
            dark = tube_is_dark(data, self.growth.contrast)
        except ReversedRecordError as err:
            raise ReversedRecordError(f"{self.record.source}: {err}") from err
        if dark:
            data = data.max() + data.min() - data
        flipped = {"first": True, "last": False}.get(self.growth.tip_end)
        if flipped is None:
            flipped = tip_end_is_first(data)
        return Kymograph(
            data[:, ::-1] if flipped else data, float(self.scale("pixel_size")),  # type: ignore[arg-type]
            float(self.scale("frame_interval")), flipped=flipped,  # type: ignore[arg-type]
            source=self.record.source, inverted=dark,
        )  # fmt: skip


#: The geometries of the observations scorecard, by the name the report gives them.
SCORECARD_GEOMETRIES = {"2-D section": "cartesian", "3-D tube": "axisymmetric"}


def scorecard_runs(run: VesicleRun) -> dict[str, VesicleRun]:
    """The 2-D section and the 3-D tube that the observations scorecard holds up.

    Both keep the vesicle parameters; a supply or backward speed left at none
    takes each geometry's calibrated value
    (:data:`~pollenpde.physics.vesicles.CALIBRATIONS`).
    """
    return {
        name: dataclasses.replace(run, vesicles=dataclasses.replace(run.vesicles, geometry=kind))
        for name, kind in SCORECARD_GEOMETRIES.items()
    }


#: The run definition of each job, by name.
DEFINITIONS: dict[str, type[RunDefinition]] = {
    cls.job: cls
    for cls in (
        WallRun,
        FringeRun,
        ActinRun,
        VesicleRun,
        FlowRun,
        ReproduceRun,
        TipRun,
        GrowthRun,
        GrowRun,
    )
}


def definition_from_dict(data: dict) -> RunDefinition:
    """Rebuild any job's definition from its :meth:`~RunDefinition.to_dict`."""
    job = data.get("job")
    if job not in DEFINITIONS:
        raise ValueError(f"no run definition of job {shown(job)}")
    return DEFINITIONS[job].from_dict(data)
