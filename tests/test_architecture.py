"""The package's layers stay clean: no import circles, no private names across modules, and
nothing done at import (issue 21, item 5).

What is read: the source of every module under ``src/jumpbot`` (with :mod:`ast`, nothing is
imported for (a) and (b)).

(a) Import circles. The graph has an edge A -> B for every import of jumpbot module B in
    module A: ``import jumpbot.b``, ``from .b import x`` and ``from . import b`` (``b`` a
    submodule: the edge goes to ``b``, not to the package), ``from .. import x`` (``x`` not
    a submodule: the edge goes to the package's ``__init__``). Imports inside functions
    count like those at the top: a function-level import is the same dependency, taken
    later, and one that closes a circle only hides it (the "lazy import to dodge a circle"
    this test exists to catch). Two kinds are left out: imports under ``if
    TYPE_CHECKING:`` (never run), and those in a package ``__init__``'s module-level
    ``__getattr__`` (PEP 562): there the package's front door loads a heavy part (pandas,
    Dask, CasADi) on first use, which is the package reaching down, not a module reaching
    up. The graph must have no cycle, once the edges of :data:`ON_DEMAND` are removed.
(b) Private names. No module imports another jumpbot module's ``_name`` (``from .x import
    _y``) or reads it through the module (``x._y`` with ``x`` an imported jumpbot module).
    A name shared between modules is public, with a docstring.
(c) No side effect at import: ``import jumpbot`` in a fresh interpreter prints nothing and
    never looks at ``sys.orig_argv`` (the command line is the CLI's business: the compile
    notice lives in :func:`jumpbot.cli.main`); no module of the package mentions
    ``orig_argv``.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src"
PACKAGE = SRC / "jumpbot"

# (importer, imported): a deliberate upward import inside a function, with the reason.
ON_DEMAND: dict[tuple[str, str], str] = {}

# Known findings still to be removed (none now): (importer, imported) left out of (a), and
# (module, module it reads from, private name) left out of (b).
ALLOWED_CYCLE_EDGES: set[tuple[str, str]] = set()
ALLOWED_PRIVATE: set[tuple[str, str, str]] = set()


def _modules() -> dict[str, tuple[Path, bool]]:
    """{dotted name: (path, is a package __init__)} of every module of the package."""
    out = {}
    for p in sorted(PACKAGE.rglob("*.py")):
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (p, is_pkg)
    return out


MODULES = _modules()


def _base(module: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    """The absolute module a ``from ... import`` reads from."""
    if node.level == 0:
        return node.module or ""
    package = module.split(".") if is_pkg else module.split(".")[:-1]
    package = package[:len(package) - node.level + 1]
    return ".".join(package + ([node.module] if node.module else []))


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(module: str):
    """(imported module, name or None, line, counted) for each jumpbot import of ``module``;
    ``counted`` is False for the imports (a) leaves out."""
    path, is_pkg = MODULES[module]
    tree = ast.parse(path.read_text(), str(path))

    def walk(node, counted):
        for child in ast.iter_child_nodes(node):
            c = counted
            if isinstance(child, ast.If) and _is_type_checking(child.test):
                c = False
            if (is_pkg and node is tree and isinstance(child, ast.FunctionDef)
                    and child.name == "__getattr__"):
                c = False
            if isinstance(child, ast.Import):
                for a in child.names:
                    if a.name == "jumpbot" or a.name.startswith("jumpbot."):
                        yield a.name, None, child.lineno, c
            elif isinstance(child, ast.ImportFrom):
                base = _base(module, is_pkg, child)
                if base == "jumpbot" or base.startswith("jumpbot."):
                    for a in child.names:
                        sub = f"{base}.{a.name}"
                        if sub in MODULES:
                            yield sub, None, child.lineno, c
                        else:
                            yield base, a.name, child.lineno, c
            yield from walk(child, c)

    yield from walk(tree, True)


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for m in MODULES:
        for target, _name, _line, counted in _imports(m):
            if counted and target != m and target in MODULES and (m, target) not in ON_DEMAND:
                graph[m].add(target)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_scan_sees_the_package():
    assert {"jumpbot", "jumpbot.model", "jumpbot.kernels.chain", "jumpbot.cli"} <= set(MODULES)
    edges = _graph()
    assert "jumpbot.errors" in edges["jumpbot.model"]
    assert "jumpbot.model" in edges["jumpbot.robot_files"]
    assert "jumpbot.dynamics.flat" in edges["jumpbot.dynamics"]  # from . import flat, ...


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    for a, b in ALLOWED_CYCLE_EDGES:
        graph[a].discard(b)
    cycles = _cycles(graph)
    detail = []
    for comp in cycles:
        members = set(comp)
        detail.append(" ; ".join(f"{a} -> {b}" for a in comp for b in sorted(graph[a])
                                 if b in members))
    assert not cycles, "import circles:\n" + "\n".join(detail)


def _private_uses(module: str):
    path, is_pkg = MODULES[module]
    tree = ast.parse(path.read_text(), str(path))
    aliases: dict[str, str] = {}  # local name -> jumpbot module it is bound to
    for target, name, line, _counted in _imports(module):
        if name is not None and name.startswith("_") and not name.startswith("__"):
            yield target, name, line
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = _base(module, is_pkg, node)
            for a in node.names:
                if f"{base}.{a.name}" in MODULES:
                    aliases[a.asname or a.name] = f"{base}.{a.name}"
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name in MODULES and a.asname:
                    aliases[a.asname] = a.name
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__") and aliases[node.value.id] != module):
            yield aliases[node.value.id], node.attr, node.lineno


def test_no_module_uses_another_modules_private_names():
    found = sorted({(m, target, name, line) for m in MODULES
                    for target, name, line in _private_uses(m) if target != m})
    bad = [f"{m}:{line} uses {target}.{name}" for m, target, name, line in found
           if (m, target, name) not in ALLOWED_PRIVATE]
    assert not bad, "\n".join(bad)


def test_the_allow_lists_hold_only_what_is_still_there():
    """An allow-list entry whose finding is gone is removed with it."""
    found = {(m, target, name) for m in MODULES for target, name, _ in _private_uses(m)}
    assert ALLOWED_PRIVATE <= found, ALLOWED_PRIVATE - found
    graph = _graph()
    assert all(b in graph[a] for a, b in ALLOWED_CYCLE_EDGES)


def test_no_module_mentions_orig_argv():
    hits = [str(p.relative_to(SRC)) for p, _ in MODULES.values() if "orig_argv" in p.read_text()]
    assert not hits, hits


def test_importing_jumpbot_prints_nothing_and_reads_no_command_line():
    script = textwrap.dedent("""
        import sys

        class Tripwire(list):
            touched = False

        def trap(name):
            def method(self, *args):
                Tripwire.touched = True
                return getattr(list, name)(self, *args)
            return method

        for name in ("__len__", "__iter__", "__getitem__", "__bool__", "__contains__",
                     "__eq__", "__repr__", "copy", "index", "count"):
            if hasattr(list, name):
                setattr(Tripwire, name, trap(name))
        sys.orig_argv = Tripwire(["jumpbot", "impact", "--theta", "0,1,2"])
        import jumpbot  # noqa: F401
        sys.exit(3 if Tripwire.touched else 0)
    """)
    env = {k: v for k, v in __import__("os").environ.items()}
    env["PYTHONPATH"] = str(SRC) + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, env=env)
    assert proc.returncode != 3, "import jumpbot read sys.orig_argv"
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""


def test_the_public_names_are_what_they_say_after_every_module_is_imported():
    """``import jumpbot`` is lazy (PEP 562): importing a submodule binds it on the package,
    so no submodule may share a public name (``jumpbot.default_program`` must stay the
    function, whatever was imported first)."""
    import importlib
    import types

    import jumpbot

    for name in MODULES:
        if not name.endswith("__main__"):   # that one runs the command line
            importlib.import_module(name)
    for name in jumpbot.__all__:
        value = getattr(jumpbot, name)
        assert isinstance(value, types.ModuleType) == (name in jumpbot._SUBMODULES), name
