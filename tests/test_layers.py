"""The import graph of the package against the layers of docs/design.md: every module has a
layer, imports nothing above it, and no import circle exists (lazy imports inside functions
count; `if TYPE_CHECKING:` blocks do not run, so they do not)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import photomoments

PACKAGE = Path(photomoments.__file__).parent
DESIGN = Path(__file__).resolve().parents[1] / "docs" / "design.md"


def layers() -> dict[str, int]:
    """{module name: layer} from the table under "## Layers" in docs/design.md."""
    text = DESIGN.read_text().split("## Layers", 1)[1].split("\n## ", 1)[0]
    table = {}
    for number, modules in re.findall(r"^\| (\d+) \| (.*?) \|", text, re.M):
        for name in re.findall(r"`([\w.]+)`", modules):
            table[name] = int(number)
    return table


def modules() -> dict[str, Path]:
    """{dotted name: file} of every Python module of the installed package."""
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def layer_of(name: str, table: dict[str, int]) -> int | None:
    """The layer of the longest table entry `name` starts with ("photomoments" alone only for
    itself, so that a new module must be placed in the table)."""
    best = None
    for entry, number in table.items():
        if (name == entry or (name.startswith(entry + ".") and entry != "photomoments")) and (
            best is None or len(entry) > len(best[0])
        ):
            best = (entry, number)
    return None if best is None else best[1]


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The package's modules that `name` (at `path`) imports, anywhere in the file but under
    `if TYPE_CHECKING:`."""
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "photomoments")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] == "photomoments":
                for alias in node.names:
                    sub = f"{source}.{alias.name}"
                    found.add(sub if sub in known else source)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods) | {"photomoments._core"}
    return {name: imports(name, path, known) for name, path in mods.items()}


def test_every_module_has_a_layer_and_imports_downwards():
    table = layers()
    assert len(table) >= 20, "the layer table of docs/design.md was not found"
    g = graph()
    assert "photomoments.app.cli" in g and "photomoments.servo" in g
    missing = sorted(m for m in g if layer_of(m, table) is None)
    assert not missing, f"modules without a layer in docs/design.md: {missing}"
    against = sorted(
        f"{m} (layer {layer_of(m, table)}) imports {n} (layer {layer_of(n, table)})"
        for m, targets in g.items()
        for n in targets
        if (layer_of(n, table) or 0) > (layer_of(m, table) or 0)
    )
    assert not against, "imports against the layer order:\n" + "\n".join(against)


def test_every_import_of_the_package_names_one_of_its_modules():
    # A relative import one level off (..sim from app/record/ is app.sim) fails only when it
    # runs; here it fails at once.
    g = graph()
    known = set(g) | {"photomoments._core"}
    wrong = sorted(f"{m} imports {n}" for m, targets in g.items() for n in targets if n not in known)
    assert not wrong, "imports of modules that do not exist:\n" + "\n".join(wrong)


def test_no_import_circle():
    g = graph()
    state: dict[str, int] = {}  # 1: on the path, 2: done
    path: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        path.append(m)
        for n in sorted(g.get(m, ())):
            if n == m:
                continue
            if state.get(n) == 1:
                pytest.fail("import circle: " + " -> ".join([*path[path.index(n) :], n]))
            if n not in state:
                visit(n)
        path.pop()
        state[m] = 2

    for m in sorted(g):
        if m not in state:
            visit(m)


def test_the_checker_sees_what_it_must(tmp_path):
    # The tests above can fail: a lazy import and one at the top are found, one under
    # TYPE_CHECKING is not, and a module outside the table has no layer.
    known = {"photomoments.a", "photomoments.b", "photomoments.c"}
    src = {
        "a": "from . import b\n",
        "b": "def f():\n    from .c import x\n",
        "c": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from . import a\nfrom .b import y\n",
    }
    found = {}
    for mod, text in src.items():
        (tmp_path / f"{mod}.py").write_text(text)
        found[mod] = imports(f"photomoments.{mod}", tmp_path / f"{mod}.py", known)
    assert found == {"a": {"photomoments.b"}, "b": {"photomoments.c"}, "c": {"photomoments.b"}}
    table = {"photomoments.a": 2, "photomoments.b": 1, "photomoments": 3}
    assert layer_of("photomoments.b", table) == 1 and layer_of("photomoments.b.x", table) == 1
    assert layer_of("photomoments.d", table) is None and layer_of("photomoments", table) == 3
