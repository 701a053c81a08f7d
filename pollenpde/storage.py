"""Runs on disk: py-pde file storage with the run's parameters, and replay.

A time run writes its frames to a py-pde :class:`~pde.storage.FileStorage`
(HDF5) whose `info` holds the parameters, so that a run can be analysed and
drawn again later, or made into a movie, without recomputing it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from pde import CartesianGrid, FileStorage

from .actin import ActinParameters
from .trackers import NetworkTracker, NetworkView, TubeTracker, TubeView


def actin_storage(path: str | Path, params: ActinParameters) -> FileStorage:
    """A new file storage for an actin run, recording its parameters."""
    info = {"model": "actin", "parameters": dataclasses.asdict(params)}
    return FileStorage(str(path), info=info, write_mode="truncate")


def run_kind(path: str | Path) -> str:
    """Which model a storage file holds: ``"actin"`` or ``"vesicles"``.

    Raises:
        ValueError: if there is no such file or it holds no run of this package.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no storage file at {path}")
    kind = FileStorage(str(path), write_mode="read_only").info.get("model")
    if kind not in ("actin", "vesicles"):
        raise ValueError(f"{path} holds no pollenpde run")
    return kind


def vesicle_storage(path: str | Path, model) -> FileStorage:
    """A new file storage for a vesicle run, recording how to rebuild its model."""
    info = {
        "model": "vesicles",
        "geometry": "cartesian" if isinstance(model.grid, CartesianGrid) else "axisymmetric",
        "scenario": model.scenario,
        "parameters": dataclasses.asdict(model.params),
    }
    return FileStorage(str(path), info=info, write_mode="truncate")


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
