"""Runs on disk: py-pde file storage with the run's parameters, and replay.

A time run writes its frames to a py-pde :class:`~pde.storage.FileStorage`
(HDF5) whose `info` holds the parameters, so that a run can be analysed and
drawn again later, or made into a movie, without recomputing it. The file is
closed after every frame (``keep_opened=False``), so a run that is killed
keeps every frame it stored and can be resumed from the last one
(:func:`resume_storage`).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from pde import CartesianGrid, FileStorage

from .actin import ActinParameters
from .trackers import NetworkTracker, NetworkView, TubeTracker, TubeView


class RunStorage(FileStorage):
    """A py-pde FileStorage that closes its file after every frame.

    So a killed run keeps every frame it stored. py-pde's ``end_writing``
    writes the final attributes through the open file handle, which this mode
    has already closed; we reopen it for appending first.
    """

    def __init__(self, path: str | Path, info: dict, write_mode: str):
        super().__init__(str(path), info=info, write_mode=write_mode, keep_opened=False)

    def end_writing(self) -> None:
        """Write the final attributes, reopening the closed file first."""
        if self._is_writing and self._file is None:
            self._open("appending")
        super().end_writing()


def actin_storage(path: str | Path, params: ActinParameters) -> FileStorage:
    """A new file storage for an actin run, recording its parameters."""
    return RunStorage(path, actin_info(params), "truncate")


def actin_info(params: ActinParameters) -> dict:
    """What an actin storage file records about its run."""
    return {"model": "actin", "parameters": dataclasses.asdict(params)}


def run_kind(path: str | Path) -> str:
    """Which model a storage file holds: ``"actin"`` or ``"vesicles"``.

    Raises:
        ValueError: if there is no such file or it holds no run of this package.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no storage file at {path}")
    storage = FileStorage(str(path), write_mode="read_only")
    kind = storage.info.get("model")
    storage.close()
    if kind not in ("actin", "vesicles"):
        raise ValueError(f"{path} holds no pollenpde run")
    return kind


def vesicle_storage(path: str | Path, model) -> FileStorage:
    """A new file storage for a vesicle run, recording how to rebuild its model."""
    return RunStorage(path, vesicle_info(model), "truncate")


def vesicle_info(model) -> dict:
    """What a vesicle storage file records about its run."""
    return {
        "model": "vesicles",
        "geometry": "cartesian" if isinstance(model.grid, CartesianGrid) else "axisymmetric",
        "scenario": model.scenario,
        "parameters": dataclasses.asdict(model.params),
    }


def resume_storage(path: str | Path, info: dict):
    """Continue writing a run's storage file after its last frame.

    Args:
        path: The storage file of an interrupted run.
        info: What the new run would record (:func:`actin_info`,
            :func:`vesicle_info`); it must match the stored run.

    Returns:
        (storage, (t, state)): the storage, appending with the same info, and
        the last stored frame to continue from.

    Raises:
        ValueError: if the file holds no frames or another run.
    """
    stored = FileStorage(str(path), write_mode="read_only")
    recorded = {key: stored.info.get(key) for key in info}
    if recorded != json.loads(json.dumps(info)):
        raise ValueError(
            f"{path} holds a run with other parameters; rerun without --resume to replace it"
        )
    if len(stored) == 0:
        raise ValueError(f"{path} holds no frame to resume from; rerun without --resume")
    start = (float(stored.times[-1]), stored[-1])
    stored.close()  # h5py cannot append to a file that is open for reading
    storage = RunStorage(path, info, "append")
    return storage, start


def open_vesicle_run(path: str | Path):
    """Read a vesicle run back: (model, history, storage).

    The model is rebuilt from the stored parameters (cheap: no time stepping);
    the :class:`~pollenpde.trackers.TubeTracker` history is filled from the
    stored frames.
    """
    from .vesicles import build_vesicle_model

    if run_kind(path) != "vesicles":
        raise ValueError(f"{path} holds no vesicle run")
    storage = FileStorage(str(path), write_mode="read_only")
    info = storage.info
    model = build_vesicle_model(
        geometry=info["geometry"], scenario=info["scenario"], **info["parameters"]
    )
    history = TubeTracker(model)
    for t, field in storage.items():
        history.handle(field, t)
    return model, history, storage


def write_vesicle_movie(model, storage, path: str | Path, fps: float = 10):
    """Write the stored frames of a vesicle run as an animated GIF."""
    _write_movie(((TubeView(model, field, t)) for t, field in storage.items()), path, (5, 8), fps)
    return Path(path)


def _write_movie(views, path, size, fps):
    """Draw each view on one figure and grab it as a GIF frame."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"movie must be a .gif file (no ffmpeg needed), got {path.name}")
    fig = plt.figure(figsize=size, layout="constrained")
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=80):
        for view in views:
            fig.clear()
            view.plot(fig=fig, action="none")
            writer.grab_frame()
    plt.close(fig)


def open_actin_run(path: str | Path):
    """Read an actin run back from its storage file.

    Args:
        path: The HDF5 file that ``pollenpde actin`` (or :func:`actin_storage`) wrote.

    Returns:
        (parameters, history, storage): the :class:`~pollenpde.actin.ActinParameters`,
        a :class:`~pollenpde.trackers.NetworkTracker` filled from the stored
        frames, and the read-only storage.

    Raises:
        ValueError: if the file holds no actin run.
    """
    if run_kind(path) != "actin":
        raise ValueError(f"{path} holds no actin run")
    storage = FileStorage(str(path), write_mode="read_only")
    params = ActinParameters(**storage.info["parameters"])
    history = NetworkTracker()
    for t, field in storage.items():
        history.handle(field, t)
    return params, history, storage


def write_actin_movie(storage, history: NetworkTracker, path: str | Path, fps: float = 10):
    """Write the stored frames as an animated GIF (N(x, Θ), Θ̄(x), ∫∫N(t)).

    Args:
        storage: The run's storage.
        history: Its recorded history (from :func:`open_actin_run`).
        path: Output file; must end in ``.gif``.
        fps: Frames per second.
    """
    views = (
        NetworkView(field, t, history.times[: k + 1], history.network_total[: k + 1])
        for k, (t, field) in enumerate(storage.items())
    )
    _write_movie(views, path, (14, 4), fps)
    return Path(path)
