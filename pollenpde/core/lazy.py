"""Packages whose public names are imported on first use (PEP 562).

A package's ``__init__.py`` writes its public names once, as imports under
``if TYPE_CHECKING:`` (which type checkers and readers see), and ends with

    __getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)

The names are then imported from their modules when first used, so that
``import pollenpde`` and the command's ``--help`` and ``config --dump`` do not
import numba, dask or matplotlib.
"""

from __future__ import annotations

import ast
import importlib
import sys
from pathlib import Path


def _exported(init_file: str) -> dict[str, str]:
    """name → relative module of the imports under ``if TYPE_CHECKING:`` in `init_file`."""
    tree = ast.parse(Path(init_file).read_text(encoding="utf-8"))
    origins: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for statement in node.body:
                if isinstance(statement, ast.ImportFrom):
                    module = "." * statement.level + (statement.module or "")
                    for alias in statement.names:
                        origins[alias.asname or alias.name] = module
    return origins


def lazy_exports(package: str, init_file: str):
    """(__getattr__, __dir__, __all__) for the package `package` (module docstring).

    Raises:
        AttributeError: (from ``__getattr__``) for a name the package does not export.
    """
    origins = _exported(init_file)

    def __getattr__(name: str):
        if name not in origins:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(origins[name], package), name)
        setattr(sys.modules[package], name, value)  # (found directly from now on)
        return value

    def __dir__() -> list[str]:
        return sorted(origins)

    return __getattr__, __dir__, sorted(origins)
