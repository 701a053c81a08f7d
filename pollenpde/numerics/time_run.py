"""Time runs with py-pde: explicit Euler with a cached compiled kernel (or backward
Euler), checked and interruptible.

:func:`solve_euler` runs any py-pde PDE with its trackers and an
:class:`InterruptTracker` last: Ctrl-C (SIGINT) ends the run at its next frame,
after that frame is stored, and raises :class:`RunInterrupted`, so that storage
stays consistent and ``--resume`` continues exactly. The models' runs
(:mod:`pollenpde.physics.actin.simulation`, :mod:`pollenpde.physics.vesicles.simulation`)
add their health check.
"""

from __future__ import annotations

import contextlib
import signal
import threading

from pde.trackers import ProgressTracker
from pde.trackers.base import FinishedSimulation, TrackerBase
from pde.trackers.interrupts import ConstantInterrupts

from .backward_euler import BackwardEulerSolver
from .compiled_euler import CompiledEulerSolver


class RunInterrupted(Exception):
    """A time run ended early by SIGINT; `time` is the last frame's time."""

    def __init__(self, time: float):
        super().__init__(f"interrupted at t = {time:g}")
        self.time = time


def frame_interrupts(interval: float, start=None):
    """py-pde interrupts at the multiples of `interval`, after the frame `start` = (t, state).

    Each tracker needs its own: the interrupts keep their state.

    A resumed run keeps the schedule of the run it continues (frames fire
    within half a time step of k × interval), so its frames are the same.
    """
    if start is None:
        return interval
    return ConstantInterrupts(interval, t_start=interval * (round(start[0] / interval) + 1))


@contextlib.contextmanager
def handle_sigint(tracker: InterruptTracker):
    """Turn SIGINT into a request to `tracker` while the block runs (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def request(signum, frame):
        tracker.requested = True

    previous = signal.signal(signal.SIGINT, request)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class InterruptTracker(TrackerBase):
    """Ends a run at its next stored frame once Ctrl-C (SIGINT) was pressed.

    :func:`~pollenpde.numerics.time_run.handle_sigint` turns SIGINT into a request
    (`requested`) instead of a KeyboardInterrupt in the middle of a step or a
    write. List this tracker after the storage tracker, with the same
    interrupts: the frame at the stop is stored first, and `stopped_at` holds
    its time.
    """

    name = "interrupt"

    def __init__(self, interrupts=1.0):
        super().__init__(interrupts=interrupts)
        self.requested = False
        self.stopped_at: float | None = None

    def handle(self, field, t: float) -> None:
        """Stop the run (py-pde's StopIteration) if an interruption was requested."""
        if self.requested:
            self.stopped_at = float(t)
            raise StopIteration("interrupted by SIGINT")


class PausingTracker(TrackerBase):
    """Ends a call of :func:`solve_tracked` at a frame without ending its run, once
    :meth:`pause` is called (from :meth:`handle`: py-pde's trackers all take the frame
    first); `paused_at` holds its time, and the caller continues the run from there (on a
    remeshed grid, say). The storage is not marked finished."""

    def __init__(self, interrupts=1.0):
        super().__init__(interrupts=interrupts)
        self.paused_at: float | None = None

    def pause(self, t: float) -> None:
        """End this call of the run at the frame t (py-pde's FinishedSimulation: not a
        failure)."""
        self.paused_at = float(t)
        raise FinishedSimulation(f"paused at t = {t:g}")


def _storages(trackers) -> list:
    """The storages of the storage trackers among `trackers`."""
    storages = (getattr(tracker, "storage", None) for tracker in trackers)
    return [storage for storage in storages if storage is not None]


def _end_storage(trackers) -> None:
    """Write what the storage trackers among `trackers` hold (a failed run keeps its
    frames up to the failure)."""
    for storage in _storages(trackers):
        storage.end_writing()


def finish_storage(trackers) -> None:
    """Record in each storage that can say so that its run reached its end (or ended as
    an outcome of the model, which a resumed run would reach again)."""
    for storage in _storages(trackers):
        if hasattr(storage, "mark_finished"):
            storage.mark_finished()


def solve_euler(eq, state, t_range, dt, trackers, interval, start, progress, implicit=False):
    """A time run (:func:`solve_tracked`) by explicit Euler with the fixed step `dt` and
    the PDE's cached kernel (:class:`~pollenpde.numerics.compiled_euler.CompiledEulerSolver`),
    or, if `implicit`, backward Euler with adaptive steps
    (:class:`~pollenpde.numerics.backward_euler.BackwardEulerSolver`, numpy), which
    is given no `dt`: py-pde fires a tracker within half the solver's dt of its time.
    """
    if implicit:
        method: dict = dict(solver=BackwardEulerSolver, backend="numpy", interval=interval)
        dt = None
    else:
        method = dict(solver=CompiledEulerSolver, backend="numpy")
    return solve_tracked(eq, state, t_range, trackers, interval, start, progress,
                         dict(dt=dt, **method))  # fmt: skip


def solve_tracked(eq, state, t_range, trackers, interval, start, progress, method: dict):
    """``eq.solve(state, t_range, **method)`` with the interrupt tracker last (its frames at
    the multiples of `interval` after the frame `start`, or None) and SIGINT handled, and
    a progress bar at those frames if `progress` (so that every interrupt falls on a
    frame, and a run's steps do not depend on the wall clock); (final, diagnostics).

    Diagnostics: ``compilation`` (s: building the stepper, the kernel loaded from
    numba's cache or compiled), ``stepping`` (s), ``steps`` (where the solver counts
    them) and ``t_final``. A :class:`PausingTracker` among the `trackers` that paused the
    run leaves its storage unfinished: the caller continues it.

    Raises:
        RunInterrupted: after SIGINT, at the next frame (once it is stored).
    """
    stop = InterruptTracker(frame_interrupts(interval, start))
    trackers = [*trackers, stop]
    if progress:  # (at the frames, not every second: an interrupt splits the solver's steps)
        trackers.append(ProgressTracker(frame_interrupts(interval, start)))
    with handle_sigint(stop):
        try:
            final = eq.solve(state, t_range=t_range, tracker=trackers, **method)
        except Exception:  # py-pde finalizes its trackers only when a run ends or stops
            _end_storage(trackers)
            raise
    if stop.stopped_at is not None:
        raise RunInterrupted(stop.stopped_at)
    paused = (tracker for tracker in trackers if isinstance(tracker, PausingTracker))
    if all(tracker.paused_at is None for tracker in paused):
        finish_storage(trackers)
    controller = eq.diagnostics["controller"]
    return final, {
        "compilation": float(controller["profiler"].get("compilation", 0.0)),
        "stepping": float(controller["profiler"]["solver"]),
        "steps": int(eq.diagnostics["solver"].get("steps", 0)),
        "t_final": float(controller["t_final"]),
    }
