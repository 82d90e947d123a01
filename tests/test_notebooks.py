"""The notebooks as a user meets them: stored clean, parameterised, executed by papermill,
and the committed tables and ledger equal to what they regenerate."""

from __future__ import annotations

import ast
import io
import json
import re
import tokenize
from pathlib import Path

import pytest
from conftest import NOTEBOOKS, ROOT
from IPython.core.inputtransformer2 import TransformerManager

COMMITTED = ["tables", "ledger"]


def _cells(nb: Path):
    return json.loads(nb.read_text())["cells"]


def test_there_are_notebooks():
    assert NOTEBOOKS, "no notebooks/NN_*.ipynb found"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_stored_without_outputs(nb):
    for cell in _cells(nb):
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{nb.name}: a code cell carries outputs"
            assert cell.get("execution_count") is None, f"{nb.name}: execution counts stored"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_has_parameters_cell(nb):
    tagged = [c for c in _cells(nb) if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, f"{nb.name}: needs exactly one cell tagged 'parameters'"
    src = "".join(tagged[0]["source"])
    assert "results_dir" in src and "data_dir" in src, f"{nb.name}: parameters need results_dir, data_dir"


#: Statements a notebook may not contain: control flow and definitions belong in gam, where
#: they are tested (comprehensions and conditional expressions are expressions, and allowed).
FORBIDDEN = {ast.For: "for", ast.AsyncFor: "async for", ast.While: "while", ast.If: "if",
             ast.Try: "try", ast.TryStar: "try", ast.With: "with", ast.AsyncWith: "async with",
             ast.FunctionDef: "def", ast.AsyncFunctionDef: "async def", ast.ClassDef: "class",
             ast.Match: "match"}
#: Notebooks of other owners that do not pass the guard yet: {name: reason}.
GUARD_XFAIL: dict[str, str] = {}


def _code_cells(nb: Path):
    return [("".join(c["source"]), c) for c in _cells(nb) if c["cell_type"] == "code"]


def _python(src: str) -> str:
    """Cell source as plain Python (IPython magics turned into calls)."""
    return TransformerManager().transform_cell(src)


def _guard(nb: Path):
    if nb.name in GUARD_XFAIL:
        pytest.xfail(GUARD_XFAIL[nb.name])


COMPREHENSIONS = (ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp)
#: Calls that write files or run whole computations: inside a comprehension they are a loop
#: spelled as an expression.
ACTING = re.compile(r"(save|write|run)_\w*|sweep|optimize|display|print")


def _called_name(call: ast.Call) -> str:
    f = call.func
    return f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""


def _is_truth(node: ast.AST) -> bool:
    """An operand that is a truth value: a comparison, and/or, not, True/False."""
    return (isinstance(node, (ast.Compare, ast.BoolOp))
            or (isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not))
            or (isinstance(node, ast.Constant) and isinstance(node.value, bool)))


def _disguised(n: ast.AST) -> str | None:
    """Why ``n`` is control flow in disguise (None if it is not)."""
    if isinstance(n, ast.Expr) and isinstance(n.value, COMPREHENSIONS):
        return "comprehension run for its side effects"
    if isinstance(n, COMPREHENSIONS):
        parts = [n.key, n.value] if isinstance(n, ast.DictComp) else [n.elt]
        acting = [_called_name(c) for p in parts for c in ast.walk(p)
                  if isinstance(c, ast.Call) and ACTING.fullmatch(_called_name(c))]
        if acting:
            return f"comprehension calling {acting[0]}()"
    if isinstance(n, ast.BinOp) and isinstance(n.op, ast.Mult) and (
            _is_truth(n.left) or _is_truth(n.right)):
        return "multiplication by a truth value (an if)"
    if isinstance(n, ast.Call) and _called_name(n) == "range" and any(
            isinstance(b, ast.BinOp) and isinstance(b.op, ast.Mult)
            for a in n.args for b in ast.walk(a)):
        return "range() of a product (a count switched by a factor)"
    return None


def forbidden_statements(src: str) -> list[str]:
    """'<keyword> at line <n>' for every forbidden statement in a cell, and every loop or branch
    disguised as an expression."""
    tree = ast.parse(_python(src))
    out = [f"{FORBIDDEN[type(n)]} at line {n.lineno}" for n in ast.walk(tree)
           if type(n) in FORBIDDEN]
    return out + [f"{why} at line {n.lineno}" for n in ast.walk(tree)
                  if (why := _disguised(n)) is not None]


def parameter_problems(src: str) -> list[str]:
    """What keeps papermill from seeing every parameter of a parameters cell: anything but one
    ``name = value`` per line, tuple assignments, '=' inside a comment."""
    problems = []
    tree = ast.parse(src)
    lines = [n.lineno for n in tree.body]
    for n in tree.body:
        if not (isinstance(n, ast.Assign) and len(n.targets) == 1
                and isinstance(n.targets[0], ast.Name)):
            problems.append(f"line {n.lineno}: not a single 'name = value' assignment")
    problems += [f"line {n}: more than one statement" for n in sorted(set(lines))
                 if lines.count(n) > 1]
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type == tokenize.COMMENT and "=" in tok.string:
            problems.append(f"line {tok.start[0]}: '=' in a comment hides the parameter")
    return problems


def _parameters(nb: Path) -> str:
    return next("".join(c["source"]) for c in _cells(nb)
                if "parameters" in c.get("metadata", {}).get("tags", []))


def test_guard_rejects_control_flow_and_accepts_expressions():
    assert forbidden_statements("x = [i for i in range(3) if i]\ny = 1 if x else 2") == []
    for src, word in (("for i in x:\n    pass", "for"), ("if x:\n    y = 1", "if"),
                      ("while x:\n    break", "while"), ("try:\n    x\nexcept E:\n    pass", "try"),
                      ("with f() as g:\n    pass", "with"), ("def f():\n    pass", "def"),
                      ("class A:\n    pass", "class"), ("async def f():\n    pass", "async def"),
                      ("%matplotlib inline\nx = 1\nif x:\n    pass", "if")):
        assert [p.split()[0] for p in forbidden_statements(src)] == [word.split()[0]], src
    assert forbidden_statements("t = {k: round(v, 3) for k, v in d.items()}\nn = 2 * x") == []
    for src, word in (("[save_figure(f, d, 'x') for f in figs]", "comprehension"),
                      ("r = {m: dr.run_sweep(s, m) for m in mus}", "comprehension"),
                      ("s = f(range(n * data.reconstructed))", "range()"),
                      ("s = f(n * (x > 0))", "multiplication")):
        assert {p.split()[0] for p in forbidden_statements(src)} == {word}, src
    assert parameter_problems('a = 1  # mm\nb = "x"   # note, no equals sign\n') == []
    assert len(parameter_problems("a, b = 1, 2")) == 1
    assert len(parameter_problems("a = 1; b = 2")) == 1
    assert len(parameter_problems("a = 1  # a = 2 would hide it")) == 1


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_has_no_control_flow(nb):
    """Narrative, parameters, calls into gam and plots: no loops, branches or definitions."""
    _guard(nb)
    found = {i: forbidden_statements(src) for i, (src, _) in enumerate(_code_cells(nb))}
    found = {i: f for i, f in found.items() if f}
    assert not found, f"{nb.name}: move these into gam functions (code cell: statements): {found}"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_papermill_sees_every_parameter(nb):
    """One parameter per line, no tuple assignment, no '=' in a comment: so that
    ``papermill --help-notebook`` lists every parameter."""
    _guard(nb)
    src = _parameters(nb)
    assert parameter_problems(src) == [], nb.name
    assigned = [n.targets[0].id for n in ast.parse(src).body]
    import papermill                 # here, not at collection: 3-4 s of imports (nbformat's jsonschema)

    seen = papermill.inspect_notebook(str(nb))
    assert list(seen) == assigned, f"{nb.name}: papermill sees {list(seen)}, the cell sets {assigned}"


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_executed(regenerated, nb):
    out = regenerated / "notebooks" / nb.name
    assert out.exists()
    assert (regenerated / "ledger" / f"{nb.stem}.csv").exists(), f"{nb.name} wrote no ledger part"


def _files(base: Path, sub: str) -> dict[str, bytes]:
    d = base / sub
    return {str(p.relative_to(base)): p.read_bytes() for p in sorted(d.rglob("*.csv"))} if d.exists() else {}


@pytest.mark.parametrize("sub", COMMITTED)
def test_committed_results_are_current(regenerated, sub):
    """Committed tables and ledger equal the regenerated ones byte for byte (`make all` to refresh)."""
    committed, fresh = _files(ROOT / "results", sub), _files(regenerated, sub)
    assert sorted(committed) == sorted(fresh), "committed and regenerated file sets differ; run make all"
    stale = [k for k in fresh if committed[k] != fresh[k]]
    assert not stale, f"stale committed results (run make all and commit): {stale}"


def test_committed_ledger_is_current(regenerated):
    for name in ("ledger.csv", "ledger.md"):
        assert (ROOT / "results" / name).read_bytes() == (regenerated / name).read_bytes(), (
            f"results/{name} is stale; run make all and commit")


def test_ledger_statuses_are_valid(regenerated):
    import pandas as pd

    from gam.ledger import STATUSES

    df = pd.read_csv(regenerated / "ledger.csv", keep_default_na=False)
    assert len(df) > 0
    assert set(df["status"]) <= set(STATUSES)
    assert not df["id"].duplicated().any(), "a thesis claim appears twice in the ledger"
    assert (df.loc[df["status"] != "reproduced", "note"].str.len() > 0).all()
