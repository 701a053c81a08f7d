"""Tests of the package's structure: the version, the layers, module sizes and the facade."""

import ast
import importlib
import importlib.metadata
import subprocess
import sys
import types
from pathlib import Path

import grimp
import pytest

import pollenpde

PACKAGE = Path(pollenpde.__file__).parent
MODULES = sorted(PACKAGE.rglob("*.py"))
#: Longest module, in lines.
MAX_LINES = 800


def test_version_comes_from_the_installed_metadata():
    assert pollenpde.__version__ == importlib.metadata.version("pollenpde")


@pytest.mark.parametrize("path", MODULES, ids=lambda path: str(path.relative_to(PACKAGE)))
def test_module_is_short(path):
    assert len(path.read_text(encoding="utf-8").splitlines()) <= MAX_LINES


def _deferred_internal_imports(tree, lines=()):
    """(line, module) of every pollenpde import made inside a function, except those
    whose line says why they are lazy (``# lazy: ...``)."""
    found = []
    for function in ast.walk(tree):
        if not isinstance(function, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(function):
            internal = isinstance(node, ast.ImportFrom) and (
                node.level > 0 or (node.module or "").startswith("pollenpde")
            )
            internal = internal or (
                isinstance(node, ast.Import)
                and any(alias.name.startswith("pollenpde") for alias in node.names)
            )
            if internal and "# lazy:" not in (lines[node.lineno - 1] if lines else ""):
                found.append((node.lineno, ast.unparse(node)))
    return found


@pytest.mark.parametrize("path", MODULES, ids=lambda path: str(path.relative_to(PACKAGE)))
def test_internal_imports_are_at_module_top(path):
    """Deferred imports are for heavy dependencies; one of pollenpde's own says why it is
    lazy (the command's --help and config --dump import no model). import-linter and
    the cycle check below see deferred imports too."""
    text = path.read_text(encoding="utf-8")
    assert _deferred_internal_imports(ast.parse(text), text.splitlines()) == []


def test_the_detector_finds_a_deferred_import():
    tree = ast.parse("def f():\n    from .wall import WallShape\n    import numpy\n")
    assert _deferred_internal_imports(tree) == [(2, "from .wall import WallShape")]
    marked = "def f():\n    from .wall import WallShape  # lazy: heavy\n"
    assert _deferred_internal_imports(ast.parse(marked), marked.splitlines()) == []


def _cycle(graph) -> list[str]:
    """One import cycle among the modules of `graph`, or [] (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(module):
        state[module], stack[len(stack) :] = 1, [module]
        for imported in sorted(graph.find_modules_directly_imported_by(module)):
            if state.get(imported) == 1:
                return [*stack[stack.index(imported) :], imported]
            if imported not in state and (found := visit(imported)):
                return found
        state[module] = 2
        stack.pop()
        return []

    for module in sorted(graph.modules):
        if module not in state and (found := visit(module)):
            return found
    return []


def test_the_package_has_no_import_cycle():
    graph = grimp.build_graph("pollenpde")
    assert _cycle(graph) == []


def test_the_cycle_finder_finds_a_cycle():
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}}

    graph = types.SimpleNamespace(
        modules=set(edges), find_modules_directly_imported_by=lambda module: edges[module]
    )
    assert _cycle(graph) == ["a", "b", "c", "a"]
    edges["c"] = set()
    assert _cycle(graph) == []


def test_facade_exports_resolve_and_are_documented():
    api = (PACKAGE.parent / "docs" / "api.rst").read_text(encoding="utf-8")
    for name in pollenpde.__all__:
        assert getattr(pollenpde, name) is not None
        assert f".{name}\n" in api, f"docs/api.rst does not list {name}"


@pytest.mark.parametrize("layer", ["core", "numerics", "physics", "runs", "presentation", "app"])
def test_layers_import_on_their_own(layer):
    assert importlib.import_module(f"pollenpde.{layer}").__doc__


def test_readme_is_a_short_door_with_a_two_command_quick_start():
    readme = (PACKAGE.parent / "README.md").read_text(encoding="utf-8")
    assert len(readme) <= 10_000
    quick_start = readme.split("## Quick start", 1)[1].split("```bash\n", 1)[1].split("```")[0]
    assert quick_start.splitlines() == [
        'pip install ".[dev]" && pollenpde reproduce',
        "python -m pytest",
    ]


@pytest.mark.parametrize("argv", [["--help"], ["vesicles", "--help"], ["config", "--dump"]])
def test_help_and_config_import_no_model(argv):
    """`pollenpde --help` and `pollenpde config --dump` import no numba, dask or matplotlib
    (issue 21); the facade loads its names on first use."""
    code = (
        "import contextlib, io, sys\n"
        "from pollenpde.app import cli\n"
        "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
        f"    cli.main({argv!r})\n"
        "print(sorted(m for m in ('numba', 'dask', 'distributed', 'matplotlib', 'pde')"
        " if m in sys.modules))\n"
    )
    printed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout.strip()  # fmt: skip
    assert printed == "[]"


def test_the_facade_loads_its_names_on_first_use():
    code = (
        "import sys, pollenpde\n"
        "before = 'numba' in sys.modules\n"
        "pollenpde.build_vesicle_model\n"
        "print(before, 'numba' in sys.modules, 'build_vesicle_model' in dir(pollenpde))\n"
    )
    printed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout.split()  # fmt: skip
    assert printed == ["False", "True", "True"]
    with pytest.raises(AttributeError, match="has no attribute 'solve_everything'"):
        pollenpde.solve_everything  # noqa: B018


def test_no_tracked_file_is_a_copy_of_a_public_record():
    """The project carries no copy of someone else's data file: no file that git tracks
    has the bytes of a file in ``../shared/data``."""
    from conftest import ROOT, SHARED_DATA

    from pollenpde.runs.public_data import REGISTRY, sha256

    if not SHARED_DATA.is_dir():
        pytest.skip(f"no public records beside the repository ({SHARED_DATA})")
    tracked = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=False)
    if tracked.returncode != 0:
        pytest.skip("not a git checkout: its tracked files cannot be listed")
    files = [path for path in SHARED_DATA.rglob("*") if path.is_file() and path.stat().st_size]
    published = {sha256(path) for path in files}
    published |= {record.sha256 for record in REGISTRY.values()}
    names = [name for name in tracked.stdout.decode().split("\0") if name]
    copies = [name for name in names if (ROOT / name).is_file()
              and sha256(ROOT / name) in published]  # fmt: skip
    assert len(names) > 100 and copies == []
