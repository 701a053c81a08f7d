"""The one registry of the ``pollenpde`` command's jobs, :data:`JOBS`.

The command line (:mod:`pollenpde.app.cli`), sweeps (:mod:`pollenpde.app.sweep`),
the configuration and ``reproduce`` all read :data:`JOBS`, so a job is declared
once: its name, help, definition, the command-line options that set keys of its
configuration, and its run function (:mod:`pollenpde.app.jobs`). This module
imports no model, so that ``pollenpde --help`` starts at once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..core.parameters import describe
from ..runs.config import SECTIONS

if TYPE_CHECKING:
    from ..runs.definitions import RunDefinition
    from .output import JobResult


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
    """One job of the registry.

    The definition and the run function are named, and imported when first used, so
    that the command's ``--help`` imports no model.

    Attributes:
        name: Subcommand and sweep job name.
        help: One line for ``--help``.
        definition_name: Its run definition class in :mod:`pollenpde.runs.definitions`.
        runner: Its run function in :mod:`pollenpde.app.jobs`.
        resumable: Whether it has time runs that ``--resume`` continues.
        options: Command-line options that set keys of its configuration.
        inputs: Command-line options that read data files into its definition.
        record: The positional argument that reads the job's data file, if it takes one.
        writes_summary: Whether the caller writes ``summary.json`` (reproduce writes its own).
    """

    name: str
    help: str
    definition_name: str
    runner: str
    resumable: bool = False
    options: tuple[Option, ...] = ()
    inputs: tuple[DataInput, ...] = ()
    record: DataInput | None = None
    writes_summary: bool = True

    @property
    def definition(self) -> type[RunDefinition]:
        """Its run definition class (:mod:`pollenpde.runs.definitions`)."""
        return getattr(importlib.import_module("pollenpde.runs.definitions"), self.definition_name)

    @property
    def run(self) -> Callable[..., JobResult]:
        """``run(definition, out, resume) -> JobResult`` (:mod:`pollenpde.app.jobs`)."""
        return getattr(importlib.import_module("pollenpde.app.jobs"), self.runner)

    def execute(
        self, definition: RunDefinition, out: Path, resume: bool = False, draw: bool = True
    ) -> JobResult:
        """Run the job into `out` and write its summary (and its figures, unless not
        `draw`). A fresh run replaces an earlier job's results only once its own are
        written, and puts them back if it fails (:func:`~pollenpde.app.output.
        replacing_results`); a resumed one keeps them until it rewrites them, so that a
        refused resume loses nothing (they belong to the same definition)."""
        from .output import replacing_results  # lazy: --help imports no model

        with contextlib.nullcontext() if resume else replacing_results(out):
            result = self.run(definition, out, resume, draw)
            if self.writes_summary:
                result.write(out, definition)
        return result


#: ``--flow``: the vesicles ride the motors' field or the computed streaming.
FLOW = Option("--flow", "vesicles.flow", "the vesicles' velocity: the motors' prescribed "
              "field or the Stokes flow they drive (overrides [vesicles] flow)")  # fmt: skip

#: ``--geometry``: the 2-D section or the 3-D tube.
GEOMETRY = Option("--geometry", "vesicles.geometry",
                  "2-D section or 3-D tube (overrides [vesicles] geometry)")  # fmt: skip


def _vesicle_options() -> tuple[Option, ...]:
    return (
        Option("--scenario", "vesicles.scenario", "SI scenario (overrides [vesicles] scenario)"),
        GEOMETRY,
        FLOW,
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

#: Every job, by name: read by the CLI, sweeps, the configuration and reproduce.
JOBS: dict[str, Job] = {
    job.name: job
    for job in (
        Job("wall", "cell-wall shape, stresses and deposition rate (part 1)", "WallRun", "run_wall",
            inputs=(CONTOUR,)),
        Job("fringe", "fringe front with its capillary tail (part 3)", "FringeRun", "run_fringe"),
        Job("actin", "actin network and free filaments over (x, Θ) (part 2, SI Fig. 1)",
            "ActinRun", "run_actin", resumable=True),
        Job("vesicles", "vesicle density and flux in the tube (part 4, main Fig. 4, SI Fig. 2)",
            "VesicleRun", "run_vesicles", resumable=True, options=_vesicle_options(),
            inputs=(CONTOUR,)),
        Job("reproduce", "the whole model: every figure, summary.json and report.md",
            "ReproduceRun", "run_reproduce", resumable=True, writes_summary=False,
            options=(Option("--actin-orientation", "reproduce.actin_orientation",
                            "feed the actin run's Θ̄(x) into the fringe front and the vesicle "
                            "flow: the line fitted to it (the default, as the SI did) or "
                            "Θ̄(x) itself (overrides [reproduce] actin_orientation)",
                            const="fitted"), FLOW),
            inputs=(CONTOUR, GROWTH)),
        Job("flow", "the cytoplasmic streaming that myosin drives along the actin bundles "
            "(part 7): stream lines, speed and the shank's profile against vSTICS",
            "FlowRun", "run_flow", options=(GEOMETRY,), inputs=(CONTOUR,)),
        Job("tip", "the self-consistent tip: the wall grows where the vesicles fuse (part 5)",
            "TipRun", "run_tip", inputs=(CONTOUR, TIP_GROWTH)),
        Job("growth", "a lab's growth record (a kymograph or a tip track): the tip, the "
            "growth rate and its oscillation",
            "GrowthRun", "run_growth", record=KYMOGRAPH,
            options=(Option("--pixel-size", "growth.pixel_size", "µm per pixel (overrides "
                            "[growth] pixel_size)", kind=float),
                     Option("--frame-interval", "growth.frame_interval", "s between frames "
                            "(overrides [growth] frame_interval)", kind=float))),
    )
}  # fmt: skip
