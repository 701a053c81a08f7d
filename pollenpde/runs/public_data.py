"""Public records of real pollen tubes, found where they are kept, never copied into the
project: :func:`public_record` returns the path of one by its name in :data:`REGISTRY`.

A record is looked for, in this order,

1. in the folder that the environment variable ``POLLENPDE_DATA`` names;
2. in ``../shared/data`` of the working directory (where the project's tests run);
3. in pooch's cache, fetched there from its public deposit on first use
   (``pooch.retrieve``, the file's sha256 checked).

Each is checked against its sha256 before it is used, so a record that was changed or
cut short is never read as the published one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from pathlib import Path

#: The public deposit of Damineli, Portes & Feijó 2017 (J Exp Bot 68:3267; Dryad
#: doi:10.5061/dryad.6806c), the repository damineli/CHUKNORRIS at a fixed commit.
CHUKNORRIS = (
    "https://raw.githubusercontent.com/damineli/CHUKNORRIS/"
    "9002e5b835a4f0b1bb70917a32c2839eae191ef5/"
)
#: The environment variable that names a folder of local copies.
DATA_VARIABLE = "POLLENPDE_DATA"


class RecordUnavailable(LookupError):
    """A public record that is neither kept locally nor can be fetched (the reason)."""


@dataclasses.dataclass(frozen=True)
class PublicRecord:
    """One published file.

    Attributes:
        local: Its path in a local data folder (``POLLENPDE_DATA`` or ``../shared/data``).
        url: Where its public deposit serves it.
        sha256: The published file's hash.
        about: What it is, for the docs and a skipped test's reason.
    """

    local: str
    url: str
    sha256: str
    about: str


#: The data set's MetaMorph "Track Object" exports: tube → sha256.
METAMORPH_TUBES = {
    "020813-A": "d6a2618ef0895dbf1e729a94590e66b4b82634e719da8d3f42b3c51a82b3d9fb",
    "020813-B": "cb5ec795dda1f9618544d64704366238d9f172b28da33e4ed4f14ed1c1b6f491",
    "090913-A": "7c4364566c4ffd9bc08f414358c151426db20746b46561c666a9fbbe5b8097f1",
    "190815-A": "70f0e58fc32b3816087f107e0edfc01e03e9ae9729353f4b68fe3173b2b538ed",
    "250713-A": "87b5973a483608e76f893c81f0af5f96ce770138e5f688398e262e9a64768de4",
    "260713-A": "c0044c5de6f59fa209e79b24a2fde9cc768399b9c48e7250c4539095994b1951",
    "300713-A": "ec602227d35a0ac117945ff31d6fbbfb81d010e79b9a8178a426c22e48381067",
}


def _metamorph(tube: str, digest: str) -> PublicRecord:
    name = f"Arab_Col-0_Track_{tube}.csv"
    return PublicRecord(
        f"damineli2017/metamorph/{name}",
        CHUKNORRIS + f"data/track/{name}",
        digest,
        f"MetaMorph Track Object export of tube {tube} (pixels; frames of 4 s)",
    )


#: The public records that the tests, examples and benchmarks read, by name.
REGISTRY: dict[str, PublicRecord] = {
    "kymograph-190815-A": PublicRecord(
        "damineli2017/kymo_190815-A.txt", CHUKNORRIS + "data/kymo/Arab_Col-0_Kymo_190815-A.txt",
        "852cb481f66e285d2ccaba1e474423a3fb18913e45b306116614dd2ad6aba009",
        "kymograph of Arabidopsis tube 190815-A: 351 frames of 4 s × 506 pixels of 0.216 µm",
    ),
    "series-190815-A": PublicRecord(
        "damineli2017/track_190815-A.csv",
        CHUKNORRIS + "data/track/only_ts/TS_Object_1_Arab_Col-0_Track_190815-A.csv",
        "2ddf065aab0bef272406deb596773fc78b6c0a28b72df97151da889af844b7f1",
        "the data set's growth series of tube 190815-A (Time, Growth rate in min, µm/min)",
    ),
    **{f"metamorph-{tube}": _metamorph(tube, digest) for tube, digest in METAMORPH_TUBES.items()},
}  # fmt: skip


def local_folders() -> list[Path]:
    """The folders searched for local copies (module docstring), in order."""
    folders = [Path(os.environ[DATA_VARIABLE])] if os.environ.get(DATA_VARIABLE) else []
    return [*folders, Path.cwd().parent / "shared" / "data"]


def sha256(path: Path) -> str:
    """The sha256 of a file's bytes, in hex."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def public_record(name: str, folders: list[Path] | None = None, fetch: bool = True) -> Path:
    """The path of the public record `name` (:data:`REGISTRY`), local or fetched (module
    docstring).

    Args:
        name: A key of :data:`REGISTRY`.
        folders: Local data folders to search (None: :func:`local_folders`).
        fetch: Whether to fetch it from its deposit where no local copy has its hash.

    Raises:
        KeyError: for a name that is not in the registry.
        RecordUnavailable: if no local copy has the published hash and it cannot be
            fetched (pooch not installed, no network), with the reason.
    """
    if name not in REGISTRY:
        raise KeyError(f"no public record {name!r}; known: {', '.join(REGISTRY)}")
    record = REGISTRY[name]
    for folder in local_folders() if folders is None else folders:
        path = folder / record.local
        if path.is_file() and sha256(path) == record.sha256:
            return path
    if not fetch:
        raise RecordUnavailable(f"{name}: no local copy of {record.local} with its sha256")
    try:
        import pooch  # (only where a record is fetched)
    except ImportError as err:
        raise RecordUnavailable(f"{name}: no local copy, and pooch is not installed") from err
    try:
        fetched = pooch.retrieve(
            record.url, known_hash=f"sha256:{record.sha256}", path=pooch.os_cache("pollenpde")
        )
    except Exception as err:  # (pooch raises requests' errors, OSError or ValueError)
        raise RecordUnavailable(
            f"{name}: no local copy (set {DATA_VARIABLE} to a folder holding {record.local}) "
            f"and it cannot be fetched from {record.url}: {type(err).__name__}"
        ) from err
    return Path(fetched)
