"""The house of DESIGN.md, checked: small rooms, short functions, imports running downward."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "fluidnav"

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 100
"""Lines of a function, its docstring left out."""
KERNEL_NOTE_LINES = 8
"""A compiled kernel may be longer than MAX_FUNCTION_LINES when a comment just above it
(within this many lines of its decorator) says why it is long."""

FLOORS: dict[str, int] = {
    "errors": 0, "registry": 0, "vehicles.params": 0, "_version": 0, "numbers": 0, "_cache": 0,
    "_blas": 0, "_quickload": 0, "_importhook": 0,
    "geometry": 1,
    "obstacles": 2, "_inputs": 1,
    "flow": 3, "cones": 3,
    "rolling": 4, "guidance": 4, "tracking": 4,
    "vehicles": 5, "sensing": 5, "planners": 5,
    "sim": 6,
    "metrics": 7,
    "runs": 8, "outdir": 8, "scenarios": 8, "bench": 8, "warmup": 8,
    "export": 9, "viz": 9,
    "cli": 10, "__main__": 10, "__init__": 10,
}
"""DESIGN.md's order, bottom up: a module may import from its own floor and below. The
vehicle's parameters (vehicles.params) are data every room reads, on the ground floor."""

HAND_OFFS = {("sim.result", "viz.plots")}
"""Imports inside a function that run upward on purpose: ``EpisodeResult.plot()`` hands off to
the plotting module (python-control's ``TimeResponseData.plot``)."""


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py"))


def _dotted(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"] or ["__init__"]
    return ".".join(parts)


def _floor(dotted: str) -> int:
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        key = ".".join(parts[:n])
        if key in FLOORS:
            return FLOORS[key]
    raise KeyError(f"{dotted}: no floor in FLOORS (add its room to DESIGN.md and this table)")


def _room(dotted: str) -> str:
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in FLOORS:
            return ".".join(parts[:n])
    return dotted


def _targets(module: str, node: ast.ImportFrom) -> list[str]:
    """The fluidnav modules an import names, dotted without the package (``from . import x``
    names the submodule ``x`` when there is one)."""
    base = _target(module, node)
    if base is None:
        return []
    if node.module is None or base == "__init__":
        out = []
        for alias in node.names:
            sub = alias.name if base == "__init__" else f"{base}.{alias.name}"
            path = SRC / Path(*sub.split("."))
            out.append(sub if path.with_suffix(".py").exists() or path.is_dir() else base)
        return out
    return [base]


def _target(module: str, node: ast.ImportFrom) -> str | None:
    """The fluidnav module an import names, dotted without the package, or None."""
    if node.level == 0:
        name = node.module or ""
        if name == "fluidnav" or name.startswith("fluidnav."):
            return name[len("fluidnav."):] if "." in name else "__init__"
        return None
    base = module.split(".")
    is_pkg = (SRC / Path(*base) / "__init__.py").exists() if module != "__init__" else True
    pkg = base if is_pkg else base[:-1]
    if module == "__init__":
        pkg = []
    up = pkg[: len(pkg) - (node.level - 1)] if node.level > 1 else pkg
    return ".".join([*up, node.module] if node.module else up) or "__init__"


def _imports(path: Path) -> list[tuple[str, int, bool]]:
    """(target, line, inside a function) for every fluidnav import outside TYPE_CHECKING."""
    module = _dotted(path)
    tree = ast.parse(path.read_text())
    out: list[tuple[str, int, bool]] = []

    def visit(node: ast.AST, in_func: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            if isinstance(child, ast.ImportFrom):
                for t in _targets(module, child):
                    out.append((t, child.lineno, in_func))
            elif isinstance(child, ast.Import):
                for alias in child.names:
                    if alias.name.startswith("fluidnav."):
                        out.append((alias.name[len("fluidnav."):], child.lineno, in_func))
            visit(child, in_func or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef))

    visit(tree, False)
    return out


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_rooms_are_small(path: Path) -> None:
    n = len(path.read_text().splitlines())
    assert n <= MAX_FILE_LINES, f"{path.relative_to(SRC)}: {n} lines (split it by concept)"


def _is_kernel(fn: ast.FunctionDef) -> bool:
    return any("njit" in ast.unparse(d) for d in fn.decorator_list)


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_functions_are_short(path: Path) -> None:
    lines = path.read_text().splitlines()
    long = []
    for node in ast.walk(ast.parse("\n".join(lines))):
        if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        start = min([node.lineno] + [d.lineno for d in node.decorator_list])
        length = (node.end_lineno or node.lineno) - node.lineno + 1
        doc = node.body[0] if node.body else None
        if isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant) and isinstance(
                doc.value.value, str):
            length -= (doc.end_lineno or doc.lineno) - doc.lineno + 1  # the docstring
        if length <= MAX_FUNCTION_LINES:
            continue
        above = lines[max(0, start - 1 - KERNEL_NOTE_LINES): start - 1]
        if _is_kernel(node) and any(ln.lstrip().startswith("#") and "long" in ln.lower()
                                    for ln in above):
            continue
        long.append(f"{node.name} ({length} lines, line {node.lineno})")
    assert not long, f"{path.relative_to(SRC)}: {', '.join(long)}"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_run_downward(path: Path) -> None:
    module = _dotted(path)
    own = _floor(module)
    bad = []
    for target, line, in_func in _imports(path):
        if _room(target) == _room(module):
            continue
        if _floor(target) > own and not (in_func and (_room(module), _room(target)) in {
                (_room(a), _room(b)) for a, b in HAND_OFFS}):
            bad.append(f"line {line}: {target} (floor {_floor(target)} > {own})")
    assert not bad, f"{module} imports upward: {'; '.join(bad)}"


def test_the_floor_table_knows_every_room() -> None:
    for path in _modules():
        _floor(_dotted(path))
