"""The README's shell examples, run verbatim as a new user would run them.

Every ```bash block of README.md that is not the pipeline itself (``make ...``, which CI runs)
is executed with ``bash -euo pipefail`` in a scratch copy of the checkout (data/, notebooks/, a
link to .venv), with the files the text says a user brings: ``lab.csv`` (the shipped placement
CSV with the four-point gripper renamed ``mine``) and ``prog.gcode`` (the corrected Appendix A.3
program, which runs without errors).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import pytest
from conftest import ROOT

pytestmark = pytest.mark.notebooks

VENV = ROOT / ".venv"


def bash_blocks(markdown: str) -> list[str]:
    """The bodies of the ```bash blocks of a Markdown text."""
    return re.findall(r"^```bash\n(.*?)^```", markdown, flags=re.S | re.M)


def is_pipeline(block: str) -> bool:
    """A block of ``make`` commands: the pipeline itself, which CI runs as ``make test``."""
    lines = [ln.split("#")[0].strip() for ln in block.splitlines()]
    return all(ln.startswith("make ") for ln in lines if ln)


def test_block_extraction():
    text = "a\n```bash\nmake all\n```\n```bash\necho hi \\\n  there\n```\n```python\nx\n```\n"
    blocks = bash_blocks(text)
    assert blocks == ["make all\n", "echo hi \\\n  there\n"]
    assert [is_pipeline(b) for b in blocks] == [True, False]


@pytest.fixture()
def checkout(tmp_path):
    for d in ("data", "notebooks"):
        shutil.copytree(ROOT / d, tmp_path / d)
    (tmp_path / ".venv").symlink_to(VENV)
    lab = (ROOT / "data" / "trials" / "placement.csv").read_text().replace("four_point,", "mine,")
    (tmp_path / "lab.csv").write_text(lab)
    shutil.copy(ROOT / "data" / "gcode" / "a3_corrected.gcode", tmp_path / "prog.gcode")
    return tmp_path


@pytest.mark.skipif(not (VENV / "bin" / "gam").exists(), reason="needs the project's .venv")
def test_readme_examples_run_verbatim(checkout):
    blocks = [b for b in bash_blocks((ROOT / "README.md").read_text()) if not is_pipeline(b)]
    assert blocks, "README.md has no runnable example"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for block in blocks:
        run = subprocess.run(["bash", "-euo", "pipefail", "-c", block], cwd=checkout, env=env,
                             capture_output=True, text=True, timeout=900)
        assert run.returncode == 0, (f"README block failed:\n{block}\n--- stderr:\n"
                                     f"{run.stderr[-3000:]}")
