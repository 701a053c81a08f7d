"""The memory guard: refuse a grid that would not fit before it is allocated."""

from __future__ import annotations


def physical_memory() -> int:
    """Bytes of physical memory of this machine."""
    import os

    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_memory(what: str, estimate: float) -> None:
    """Refuse a grid whose estimated memory exceeds half of this machine's.

    Raises:
        ValueError: with the estimate, before anything is allocated.
    """
    limit = physical_memory() / 2
    if estimate > limit:
        raise ValueError(
            f"{what} needs about {estimate / 2**30:.3g} GiB, more than half of this "
            f"machine's memory ({2 * limit / 2**30:.3g} GiB); use a coarser grid"
        )
