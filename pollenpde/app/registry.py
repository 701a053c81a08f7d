"""The command line's table of jobs, :data:`JOBS`: each job's name, help, and the
command-line options and data files that set its definition.

A job's definition is :data:`pollenpde.runs.definitions.DEFINITIONS` [name] and its run
function :data:`pollenpde.app.jobs.RUNNERS` [name]; neither module reads this one. This
module imports no model, so that ``pollenpde --help`` starts at once.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

from ..core.parameters import describe
from ..runs.config import SECTIONS


@dataclasses.dataclass(frozen=True)
class Option:
    """A command-line option that sets one configuration key (``section.key``).

    Its allowed values are the key's (:mod:`pollenpde.core.parameters`).
    """

    flag: str
    key: str
    help: str
    #: The value the flag sets when it is given without one (None: a value is required).
    const: str | None = None
    #: The type of its value (a number's flag is read as one).
    kind: type = str

    @property
    def choices(self) -> tuple | None:
        """The allowed values of the key, if it is a choice."""

        section, _, name = self.key.partition(".")
        spec = {item.name: item.spec for item in describe(SECTIONS[section])}[name]
        return spec.choices


@dataclasses.dataclass(frozen=True)
class DataInput:
    """A command-line option that reads a file into a field of the run definition.

    Attributes:
        flag: The option, e.g. ``--contour``.
        field: The definition's field it sets.
        read: ``read(path, definition)`` → the field's value (the definition carries
            the configuration, e.g. a pixel size); raises ValueError for a bad file.
        help: One line for ``--help``.
    """

    flag: str
    field: str
    read: Callable
    help: str


@dataclasses.dataclass(frozen=True)
class Job:
    """One job of the command line.

    Attributes:
        name: Subcommand and sweep job name.
        help: One line for ``--help``.
        resumable: Whether it has time runs that ``--resume`` continues.
        options: Command-line options that set keys of its configuration.
        inputs: Command-line options that read data files into its definition.
        record: The positional argument that reads the job's data file, if it takes one.
    """

    name: str
    help: str
    resumable: bool = False
    options: tuple[Option, ...] = ()
    inputs: tuple[DataInput, ...] = ()
    record: DataInput | None = None


#: ``--flow``: the vesicles ride the motors' field or the computed streaming.
FLOW = Option("--flow", "vesicles.flow", "the vesicles' velocity: the motors' prescribed "
              "field or the Stokes flow they drive (overrides [vesicles] flow)")  # fmt: skip

#: ``--binding``: one population of vesicles, or cargo bound to the actin and free.
BINDING = Option("--binding", "vesicles.binding", "the cargo: one population, or bound to "
                 "the actin and free in the cytoplasm (part 9; overrides [vesicles] "
                 "binding)")  # fmt: skip

#: ``--geometry``: the 2-D section or the 3-D tube.
GEOMETRY = Option("--geometry", "vesicles.geometry",
                  "2-D section or 3-D tube (overrides [vesicles] geometry)")  # fmt: skip


def _vesicle_options() -> tuple[Option, ...]:
    return (
        Option("--scenario", "vesicles.scenario", "SI scenario (overrides [vesicles] scenario)"),
        GEOMETRY,
        FLOW,
        BINDING,
    )


def _read_contour(path, definition):
    """A measured outline (:meth:`pollenpde.runs.measured.MeasuredContour.read`), in
    pixels of ``[wall] contour_pixel_size`` if it is an ImageJ outline."""
    from ..runs.measured import MeasuredContour  # lazy: --help imports no model

    return MeasuredContour.read(path, definition.wall.contour_pixel_size)


#: ``--contour FILE.csv``: a measured tip outline in place of the solved dome.
CONTOUR = DataInput(
    "--contour", "contour", _read_contour,
    "the dome of a measured outline instead of the solved one: CSV with columns r,z in µm "
    "(a header line, # comments), or an ImageJ outline (.roi, RoiSet.zip) in pixels of "
    "[wall] contour_pixel_size",
)  # fmt: skip


def _read_record(path, definition):
    """A growth record: a tip track (``.csv``, or a text file with a header line,
    :meth:`pollenpde.runs.records.TipTrackRecord.read`) or a kymograph
    (:meth:`pollenpde.runs.records.KymographRecord.read`)."""
    from ..runs.records import (  # lazy: --help imports no model
        KymographRecord,
        TipTrackRecord,
        is_track,
    )

    if is_track(Path(path)):
        scale = definition.growth
        return TipTrackRecord.read(path, scale.frame_interval, scale.time_unit, scale.length_unit)
    return KymographRecord.read(path)


def _read_growth(path, definition):
    """A growth run's summary (:meth:`pollenpde.runs.records.MeasuredGrowth.read`)."""
    from ..runs.records import MeasuredGrowth  # lazy: --help imports no model

    return MeasuredGrowth.read(path)


#: ``--growth summary.json``: the model at a growth record's measured growth rate.
GROWTH = DataInput(
    "--growth", "measured_growth", _read_growth,
    "the summary.json of a pollenpde growth run: the model at its mean growth rate (N_V "
    "and R̄ scaled with it), its period set beside the model's",
)  # fmt: skip

#: ``tip --growth summary.json``: the measured growth beside the tip's prediction.
TIP_GROWTH = dataclasses.replace(
    GROWTH, help="the summary.json of a pollenpde growth run: its mean growth rate and "
    "period set beside the tip's (the tip predicts its own growth rate: nothing is scaled)",
)  # fmt: skip

#: ``pollenpde growth RECORD``: a lab's kymograph or tip track.
KYMOGRAPH = DataInput(
    "record", "record", _read_record,
    "a kymograph (a text matrix, tab or space separated with LF, CRLF or CR lines, or a "
    "2-D TIFF; one frame per row, [growth] time_axis) or a tip track (.csv: time and x, "
    "y, distance or growth rate, units in the header or [growth] time_unit, length_unit)",
)  # fmt: skip

#: ``--compare RECORD``: a lab's record set beside the tip in time.
COMPARE = dataclasses.replace(
    KYMOGRAPH, flag="--compare", field="compared",
    help="a lab's growth record (as pollenpde growth reads it) set beside the run: the "
    "growth job's analysis of both (mean rate, period, amplitude, advance per cycle)",
)  # fmt: skip

#: ``--pixel-size``, ``--frame-interval``: a record's scale.
RECORD_SCALE = (
    Option("--pixel-size", "growth.pixel_size", "µm per pixel (overrides [growth] "
           "pixel_size)", kind=float),
    Option("--frame-interval", "growth.frame_interval", "s between frames (overrides "
           "[growth] frame_interval)", kind=float),
)  # fmt: skip

#: Every job of the command line, by name.
JOBS: dict[str, Job] = {
    job.name: job
    for job in (
        Job("wall", "cell-wall shape, stresses and deposition rate (part 1)", inputs=(CONTOUR,)),
        Job("fringe", "fringe front with its capillary tail (part 3)"),
        Job("actin", "actin network and free filaments over (x, Θ) (part 2, SI Fig. 1)",
            resumable=True),
        Job("vesicles", "vesicle density and flux in the tube (part 4, main Fig. 4, SI Fig. 2)",
            resumable=True, options=_vesicle_options(), inputs=(CONTOUR,)),
        Job("reproduce", "the whole model: every figure, summary.json and report.md",
            resumable=True,
            options=(Option("--actin-orientation", "reproduce.actin_orientation",
                            "feed the actin run's Θ̄(x) into the fringe front and the vesicle "
                            "flow: the line fitted to it (the default, as the SI did) or "
                            "Θ̄(x) itself (overrides [reproduce] actin_orientation)",
                            const="fitted"), FLOW, BINDING),
            inputs=(CONTOUR, GROWTH)),
        Job("flow", "the cytoplasmic streaming that myosin drives along the actin bundles "
            "(part 7): stream lines, speed and the shank's profile against vSTICS",
            options=(GEOMETRY,), inputs=(CONTOUR,)),
        Job("tip", "the self-consistent tip: the wall grows where the vesicles fuse (part 5)",
            inputs=(CONTOUR, TIP_GROWTH)),
        Job("grow", "the tip in time: part 6's tip, perturbed, its spectrum and its run "
            "(part 8)", resumable=True, options=RECORD_SCALE, inputs=(COMPARE,)),
        Job("growth", "a lab's growth record (a kymograph or a tip track): the tip, the "
            "growth rate and its oscillation", record=KYMOGRAPH, options=RECORD_SCALE),
    )
}  # fmt: skip
