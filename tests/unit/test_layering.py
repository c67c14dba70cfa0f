"""The layering of the package, read from its source: the kernels import nothing above them, modules stay small,
and functions outside the Numba kernels take few parameters (docs/architecture.md)."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "graindem"
SOURCES = sorted(PACKAGE.rglob("*.py"))

MAX_LINES = 600
MAX_PARAMETERS = 12
LONG_SIGNATURES = {
    # the Numba kernels take their arrays and scalars one by one: a tuple or a record of arrays inside a compiled
    # loop costs reference counting per access (docs/performance.md), so their signatures stay flat
    ("_kernels/contacts.py", "pair_forces"), ("_kernels/contacts.py", "wall_forces"),
    ("_kernels/contacts.py", "_rolling"), ("_kernels/contacts.py", "_settle"), ("_kernels/contacts.py", "_store_chunk"),
    ("_kernels/law.py", "contact_force"), ("_kernels/cells.py", "_scan_column"),
    ("_kernels/triangles.py", "mesh_contacts"), ("_kernels/triangles.py", "_particle_rows"),
    ("_kernels/triangles.py", "_near"),
}
"""Functions allowed more than MAX_PARAMETERS parameters, each with its reason."""
OVER_LENGTH: dict[str, str] = {}
"""Modules allowed more than MAX_LINES lines, each with its reason."""


def _imports(path: Path) -> list[str]:
    """The graindem modules ``path`` imports, as dotted names relative to the package (``contact.model``)."""
    tree = ast.parse(path.read_text())
    here = path.relative_to(PACKAGE).with_suffix("").parts
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(here[:len(here) - node.level])
                module = ".".join([*base, *(node.module.split(".") if node.module else [])])
                names = [module] if node.module else [f"{module}.{a.name}".strip(".") for a in node.names]
            elif node.module and node.module.startswith("graindem"):
                names = [node.module.removeprefix("graindem").lstrip(".")]
            else:
                names = []
            found += names
        elif isinstance(node, ast.Import):
            found += [a.name.removeprefix("graindem").lstrip(".") for a in node.names if a.name.startswith("graindem")]
    return found


@pytest.mark.parametrize("path", [p for p in SOURCES if "_kernels" in p.parts], ids=lambda p: p.name)
def test_the_kernels_import_only_each_other(path):
    outside = [m for m in _imports(path) if not (m == "_kernels" or m.startswith("_kernels."))]
    assert not outside, f"{path.name} imports {outside}: the kernels are the floor of the package"


def test_the_layering_test_sees_an_import_upwards(tmp_path):
    probe = PACKAGE / "_kernels" / "law.py"
    assert "_kernels.layout" in _imports(probe)
    assert any(m.startswith("contact") for m in _imports(PACKAGE / "simulation.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_is_longer_than_the_limit(path):
    lines = len(path.read_text().splitlines())
    name = str(path.relative_to(PACKAGE))
    assert lines <= MAX_LINES or name in OVER_LENGTH, f"{name} has {lines} lines (at most {MAX_LINES})"


def test_functions_outside_the_kernels_take_few_parameters():
    long = []
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                a = node.args
                count = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + bool(a.vararg) + bool(a.kwarg)
                count -= bool(a.args) and a.args[0].arg in ("self", "cls")
                where = (str(path.relative_to(PACKAGE)), node.name)
                if count > MAX_PARAMETERS and where not in LONG_SIGNATURES:
                    long.append(f"{where[0]}:{node.lineno} {node.name} ({count})")
    assert not long, f"more than {MAX_PARAMETERS} parameters: {long}"


@pytest.mark.parametrize("path", [p for p in SOURCES if "study" not in p.parts and p.name != "cli.py"],
                         ids=lambda p: str(p.relative_to(PACKAGE)))
def test_only_the_command_line_imports_the_studies(path):
    """Studies sit above the runs they orchestrate: the engine, the runner and the experiments never need them."""
    assert not [m for m in _imports(path) if m == "study" or m.startswith("study.")]
