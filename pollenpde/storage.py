"""Runs on disk: py-pde file storage with the run's parameters, and replay.

A time run writes its frames to a py-pde :class:`~pde.storage.FileStorage`
(HDF5) whose `info` holds the parameters, so that a run can be analysed and
drawn again later, or made into a movie, without recomputing it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from pde import FileStorage

from .actin import ActinParameters
from .trackers import NetworkTracker, NetworkView


def actin_storage(path: str | Path, params: ActinParameters) -> FileStorage:
    """A new file storage for an actin run, recording its parameters."""
    info = {"model": "actin", "parameters": dataclasses.asdict(params)}
    return FileStorage(str(path), info=info, write_mode="truncate")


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
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no storage file at {path}")
    storage = FileStorage(str(path), write_mode="read_only")
    if storage.info.get("model") != "actin" or len(storage) == 0:
        raise ValueError(f"{path} holds no actin run")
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
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"movie must be a .gif file (no ffmpeg needed), got {path.name}")
    fig = plt.figure(figsize=(14, 4), layout="constrained")
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=80):
        for index, (t, field) in enumerate(storage.items()):
            fig.clear()
            view = NetworkView(
                field, t, history.times[: index + 1], history.network_total[: index + 1]
            )
            view.plot(fig=fig, action="none")
            writer.grab_frame()
    plt.close(fig)
    return path
