"""Print make prerequisites of each executed notebook: the ``gam`` source files it imports,
directly or through other gam modules (the transitive closure of its imports, read from the
source with ``ast``; nothing is imported or executed).

    python mk/nbdeps.py notebooks/NN_a.ipynb ... > build/notebook-deps.mk

One line per notebook: ``results/notebooks/NN_a.ipynb: gam/__init__.py gam/x.py ...``.
Runs with any Python 3 (standard library only), so it works before .venv exists.
"""

from __future__ import annotations

import ast
import functools
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "gam"


def module_file(name: str) -> Path | None:
    """gam.a.b -> gam/a/b.py or gam/a/b/__init__.py (None if it is not a gam module)."""
    base = ROOT.joinpath(*name.split("."))
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def _package_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts[:-1]
    return ".".join(parts)


def imported(tree: ast.AST, package: str = "") -> set[str]:
    """Names of the gam modules an AST imports (``from x import y`` counts y when y is a
    module, else x; relative imports resolved against ``package``)."""
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return {m for m in out if m.split(".")[0] == PACKAGE and module_file(m)}


def _with_parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[: i + 1]) for i in range(len(parts))]


@functools.cache
def _imports_of(name: str) -> tuple[str, ...]:
    """The gam modules (and their parent packages) that module ``name`` imports; parsed once
    per run, not once per notebook that reaches it."""
    f = module_file(name)
    tree = ast.parse(f.read_text(encoding="utf-8"), str(f))
    pkg = name if f.name == "__init__.py" else name.rpartition(".")[0]
    return tuple(p for m in sorted(imported(tree, pkg)) for p in _with_parents(m))


def closure(names: set[str]) -> set[Path]:
    """Every gam source file loaded when ``names`` are imported."""
    todo = [p for n in names for p in _with_parents(n)]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen or module_file(name) is None:
            continue
        seen.add(name)
        todo += _imports_of(name)
    return {module_file(n) for n in seen}


def notebook_source(path: Path) -> ast.AST:
    """The notebook's code cells as one module (IPython magics and shell lines dropped)."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    lines = [line for c in nb["cells"] if c["cell_type"] == "code"
             for line in "".join(c["source"]).splitlines()
             if not line.lstrip().startswith(("%", "!"))]
    return ast.parse("\n".join(lines), str(path))


def main(paths: list[str]) -> None:
    for p in map(Path, paths):
        files = sorted(str(f.relative_to(ROOT)) for f in closure(imported(notebook_source(p))))
        print(f"results/notebooks/{p.name}: {' '.join(files)}")


if __name__ == "__main__":
    main(sys.argv[1:])
