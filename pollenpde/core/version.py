"""The package version, read from the installed metadata (written once, in pyproject.toml)."""

from __future__ import annotations

import importlib.metadata

#: The installed version of pollenpde; part of every run definition's fingerprint.
VERSION = importlib.metadata.version("pollenpde")
