"""Errors that say why, as data: a :class:`Failure` carries a short `reason` that a
sweep's table and maps count, so that rewording a message changes no count."""

from __future__ import annotations


class Failure(Exception):
    """An error with a short machine-readable `reason` beside its message.

    Subclasses set a default :attr:`reason`; a raise site may name a more precise one.
    """

    #: The short reason a sweep's table records (a subclass's default).
    reason: str = "other"

    def __init__(self, message: str, reason: str | None = None):
        super().__init__(message)
        if reason is not None:
            self.reason = reason


def failure_reason(error: BaseException) -> str:
    """The short reason of `error`: a :class:`Failure`'s own, else ``"other"``."""
    return error.reason if isinstance(error, Failure) else Failure.reason
