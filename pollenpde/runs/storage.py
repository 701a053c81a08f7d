"""Runs on disk: py-pde file storage that records the complete run definition.

A time run writes its frames to a :class:`RunStorage`, a py-pde
:class:`~pde.storage.FileStorage` (HDF5) whose `info` holds the job, the
run definition's :meth:`~pollenpde.runs.definitions.RunDefinition.to_dict` and its
fingerprint. So :func:`read_run` rebuilds exactly the model that wrote a
file, and :func:`start_time_run` resumes a run only with the same definition.

Consistency on disk:

- Frames are written in chunks: kept in memory and written together, in one
  opening of the file that is closed again, at most :data:`WRITE_SECONDS` after
  the first of them, and at the end of the run, at Ctrl-C and when the run fails
  (:meth:`RunStorage.flush`). A killed run keeps every frame written until then,
  at most that many seconds of work before it; the file always holds whole
  frames. The frame count is taken from the datasets, never from a stale
  attribute.
- Every write takes an exclusive lock on the sidecar ``<file>.lock``, which the
  end of the run removes; :func:`read_run` takes a shared one while it copies the
  file if the sidecar exists, so a replay can read a run that is still being
  written without disturbing it, and reads a finished one (also in a read-only
  folder) without writing anything.
- :func:`claim_output` gives one process at a time an output folder.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from time import monotonic
from typing import Literal

import h5py
import numpy as np
from pde import FileStorage, MemoryStorage

from .definitions import RunDefinition, definition_from_dict


class RunFileError(ValueError):
    """A storage file or output folder that cannot be used as asked (exit status 2)."""


class UnfinishedRunWarning(UserWarning):
    """A stored run that has not reached its end: still being written, interrupted or
    killed (:meth:`RunStorage.mark_finished`)."""


@contextlib.contextmanager
def frame_lock(path: str | Path, exclusive: bool, remove: bool = False):
    """Hold a lock on ``<path>.lock``: exclusive to write, shared to read.

    A writer creates the lock file, and its last write (`remove`: :meth:`RunStorage.
    end_writing` and :meth:`RunStorage.mark_finished`) removes it while it still holds
    it, so that only a run that is being written (or was killed) has one. A reader
    creates none: it takes the shared lock where a lock file exists and reads without one
    where none does, so that a finished run in a read-only folder can be read.
    """
    lock = Path(f"{path}.lock")
    try:
        handle = open(lock, "a" if exclusive else "r")  # noqa: SIM115 (closed below)
    except OSError:
        if exclusive:
            raise
        yield  # no writer: a finished run, or one in a folder this process cannot write
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        try:
            yield
            if remove:
                lock.unlink(missing_ok=True)
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


#: Most seconds (wall clock) a frame waits in memory before the frames are written: a
#: killed run loses at most this much work (opening the HDF5 file for every frame cost
#: 0.9 s of a 4 s actin run).
WRITE_SECONDS = 1.0


class RunStorage(FileStorage):
    """A py-pde FileStorage that writes its frames in chunks, each in one opening of its
    file, under a lock (module docstring).

    A fresh run (``"truncate"``) replaces an existing file whole, and the
    file's attributes name `definition` from the first frame on: py-pde's
    FileStorage reads the attributes of an existing file into its `info` when
    it is built, which would otherwise label the new frames with the old run.

    py-pde's ``end_writing`` writes the final attributes through the open file
    handle, which this mode has already closed; we reopen it for appending
    first.
    """

    def __init__(
        self, path: str | Path, definition: RunDefinition, write_mode: Literal["truncate", "append"]
    ):
        if write_mode == "truncate":
            with frame_lock(path, exclusive=True):
                Path(path).unlink(missing_ok=True)
        # (truncated once: a run that goes on in parts, remeshed, appends to its own file)
        super().__init__(
            str(path),
            info=run_info(definition),
            keep_opened=False,
            write_mode="truncate_once" if write_mode == "truncate" else write_mode,
        )
        self.info.update(run_info(definition))  # not the info read from an existing file
        self._pending: list[tuple[np.ndarray, float]] = []
        self._first_pending = 0.0

    def _open(self, mode="reading", info=None) -> None:
        super()._open(mode, info)
        if mode == "appending":  # the frames really stored, not a stale attribute
            self._data_length = len(self._times)
            self.info["data_length"] = self._data_length

    def start_writing(self, field, info=None) -> None:
        """Open the file (truncated or appending) and close it again, under the lock; the
        file says the run is not finished until :meth:`mark_finished`."""
        with frame_lock(self.filename, exclusive=True):
            super().start_writing(field, {**(info or {}), "finished": False})
            self.close()

    def mark_finished(self) -> None:
        """Record that the run reached its end (t_end, or a steady state): a file whose
        ``finished`` is false is still being written, or was interrupted or killed."""
        self.annotate(finished=True)

    def annotate(self, **values) -> None:
        """Write `values` (JSON) into the file's attributes under its lock, which it then
        removes (the run has ended): that it finished, what it came to (the tip in
        time's outcome), what its frames alone do not say."""
        with (
            frame_lock(self.filename, exclusive=True, remove=True),
            h5py.File(self.filename, "a") as file,
        ):
            for key, value in values.items():
                file.attrs[key] = json.dumps(value)

    def _append_data(self, data, time: float) -> None:
        """Keep the frame, and write the kept ones once the first has waited WRITE_SECONDS."""
        now = monotonic()
        if not self._pending:
            self._first_pending = now
        self._pending.append((np.array(data, copy=True), time))
        if now - self._first_pending >= WRITE_SECONDS:
            self.flush()

    def flush(self) -> None:
        """Write the kept frames in one opening of the file, under the lock."""
        if not self._pending:
            return
        with frame_lock(self.filename, exclusive=True):
            self._open("appending")
            self.keep_opened = True  # (py-pde's append then leaves the file open)
            try:
                for data, moment in self._pending:
                    super()._append_data(data, moment)
            finally:
                self.keep_opened = False
                self.close()
        self._pending.clear()

    def end_writing(self) -> None:
        """Write the kept frames and the final attributes, reopening the closed file."""
        if not self._is_writing:
            return
        self.flush()
        with frame_lock(self.filename, exclusive=True, remove=True):
            if self._file is None:
                self._open("appending")
            super().end_writing()


def run_info(definition: RunDefinition) -> dict:
    """What a storage file records: the job, the complete definition and its fingerprint."""
    return {
        "job": definition.job,
        "definition": definition.to_dict(),
        "fingerprint": definition.fingerprint(),
    }


#: Seconds a probe may take to read a storage file, and more per MiB of it.
PROBE_SECONDS = (20.0, 0.1)

#: The probe that reads a copied storage file in a child process: exit 0 when it
#: holds a definition, 3 when it has none, 4 (with the reason) when it is damaged.
_PROBE = """
import json, sys
import h5py
try:
    with h5py.File(sys.argv[1], "r") as file:
        attributes = {key: json.loads(value) for key, value in file.attrs.items()}
        file["times"][:], file["data"][:]
except Exception as err:
    print(f"{type(err).__name__}: {err}")
    sys.exit(4)
sys.exit(0 if "definition" in attributes else 3)
"""


def _probe(copy: Path, path: Path) -> None:
    """Read the copy of `path` in a child process, which a damaged file cannot hang.

    Raises:
        RunFileError: if the file is damaged, cannot be read in time, or holds
            no pollenpde run.
    """
    seconds = PROBE_SECONDS[0] + PROBE_SECONDS[1] * copy.stat().st_size / 2**20
    try:
        probe = subprocess.run(
            [sys.executable, "-c", _PROBE, str(copy)], capture_output=True, text=True,
            timeout=seconds,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        raise RunFileError(
            f"{path} is damaged: reading it did not finish in {seconds:.0f} s"
        ) from None
    reason = probe.stdout.strip().replace(str(copy), path.name)
    if probe.returncode == 3:
        raise RunFileError(f"{path} holds no pollenpde run (no run definition)")
    if probe.returncode != 0:
        raise RunFileError(
            f"{path} is damaged or not a pollenpde storage file"
            + (f" ({reason[:150]})" if reason else "")
        )


def read_run(path: str | Path, probe: bool = True) -> tuple[RunDefinition, MemoryStorage]:
    """The run definition and the frames of a storage file, read into memory.

    The file is copied under a shared lock, so a run that is still writing it
    is not disturbed and no half-written frame is read. The copy is read
    first in a child process (:func:`_probe`), so that a damaged file is
    reported, not hung on, unless not `probe`: for the file a job has just
    written itself (a resumed one was probed when it was checked), where the
    child process cost 0.3–0.5 s of each actin run.

    Raises:
        RunFileError: if there is no such file, it is damaged, it holds no
            pollenpde run, or its definition cannot be rebuilt.
    """
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"no storage file at {path}")
    with tempfile.TemporaryDirectory() as folder:
        copy = Path(folder) / path.name
        with frame_lock(path, exclusive=False):
            shutil.copyfile(path, copy)
        if probe:
            _probe(copy, path)
        stored = FileStorage(str(copy), write_mode="readonly")
        info = dict(stored.info)
        first = stored[0] if len(stored) else None
        times, data = list(stored.times[:]), list(stored.data[:])
        frames = MemoryStorage(times=times, data=data, field_obj=first, info=info)  # type: ignore[arg-type]
        stored.close()
    try:
        definition = definition_from_dict(info["definition"])
    except (TypeError, ValueError, AttributeError) as err:
        raise RunFileError(f"{path} holds a run definition that cannot be rebuilt: {err}") from err
    return definition, frames


def start_time_run(path: Path, definition: RunDefinition, resume: bool):
    """The storage of a time run and the stored frame (t, state) to continue from.

    Without `resume` (or without a file) a new file is written and the start
    is None. With `resume`, the stored definition must equal `definition`;
    the storage then appends after the last stored frame.

    Raises:
        RunFileError: if the stored run has another definition (naming the keys
            that differ) or no frame.
    """
    if not (resume and path.is_file()):
        return RunStorage(path, definition, "truncate"), None
    frames = check_resume(path, definition)
    print(f"resuming {path} from t = {frames.times[-1]:g}")
    return RunStorage(path, definition, "append"), (float(frames.times[-1]), frames[-1])


def check_resume(path: Path, definition: RunDefinition) -> MemoryStorage:
    """The stored frames of `path`, if a run of `definition` can resume from them.

    Raises:
        RunFileError: if the stored definition differs (naming the keys) or
            the file holds no frame.
    """
    stored, frames = read_run(path)
    if stored.fingerprint() != definition.fingerprint():
        changes = "; ".join(stored.differences(definition)) or "another pollenpde version"
        raise RunFileError(
            f"{path} holds a run with another definition ({changes}); rerun without "
            f"--resume to replace it, or resume with the stored parameters"
        )
    if len(frames) == 0:
        raise RunFileError(f"{path} holds no frame to resume from; rerun without --resume")
    return frames


def check_folder_kind(folder: Path, sweep: bool) -> None:
    """Refuse to mix a job's results and a sweep's in one folder: a job's ``--out`` that
    holds a sweep (``results.csv``, ``point-NNN/``), or a sweep's that holds a job's
    ``summary.json``.

    Raises:
        RunFileError: naming the folder and what it holds.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return
    if sweep and (folder / "summary.json").is_file():
        raise RunFileError(
            f"--out {folder} holds the results of a pollenpde job (summary.json); a sweep "
            f"would mix its points with them: choose another --out"
        )
    if not sweep and ((folder / "results.csv").is_file() or any(folder.glob("point-[0-9]*"))):
        raise RunFileError(
            f"--out {folder} holds a sweep (results.csv, point-NNN/); a job would mix its "
            f"results with the sweep's: choose another --out"
        )


@contextlib.contextmanager
def claim_output(folder: Path):
    """Hold `folder` for this process: create it, check it is writable, lock it with
    ``.pollenpde.lock``, which is removed when the block ends.

    Raises:
        RunFileError: if `folder` is a file, cannot be created or written, or
            another pollenpde process is writing into it.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise RunFileError(f"--out {folder} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise RunFileError(f"cannot write into --out {folder}: {err.strerror}") from err
    lock = folder / ".pollenpde.lock"
    with _locked(lock, folder) as handle:
        if not os.access(folder, os.W_OK):
            raise RunFileError(f"cannot write into --out {folder}: permission denied")
        handle.truncate(0)
        handle.write(f"process {os.getpid()}\n")
        handle.flush()
        try:
            yield folder
        finally:
            lock.unlink(missing_ok=True)  # (still held: whoever opened it retries)


@contextlib.contextmanager
def _locked(lock: Path, folder: Path):
    """The open lock file `lock`, locked without waiting. A job that finishes removes its
    lock file, so a lock taken on a file that is no longer at `lock` holds nothing: it is
    taken again on the new one.

    Raises:
        RunFileError: if `lock` cannot be opened, or another pollenpde process holds it.
    """
    for _ in range(3):
        try:
            handle = open(lock, "a+")  # noqa: SIM115 (held for the block)
        except OSError as err:
            raise RunFileError(f"cannot write into --out {folder}: {err.strerror}") from err
        with handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError as err:
                handle.seek(0)
                owner = handle.read().strip() or "another process"
                raise RunFileError(
                    f"--out {folder} is in use by a running pollenpde job ({owner}); wait "
                    f"for it to finish or choose another --out"
                ) from err
            if lock.exists() and os.stat(lock).st_ino == os.fstat(handle.fileno()).st_ino:
                yield handle
                return
    raise RunFileError(f"--out {folder}: its lock file keeps changing; try again")
