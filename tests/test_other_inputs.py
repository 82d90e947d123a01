"""Every notebook on inputs that are not the thesis': the user's own grasp files (five rim
contacts, and a four-contact layout of their own), placement and pull CSVs derived from the
shipped ones with renamed grippers and changed values, the corrected A.3 program, a smaller
design space and another μ. The executed notebooks' Markdown outputs must state this run: no
thesis number (``data/thesis_values/*.csv``, as printed) and no sentence that only describes
the thesis' inputs.

Small parameters keep the whole file to a few minutes on two cores.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest
from conftest import ROOT, execute_notebook

pytestmark = pytest.mark.notebooks

DATA = ROOT / "data"
RIM5 = ROOT / "tests" / "data" / "grasps" / "rim5.toml"

#: Sentences (or their telling parts) that describe only the thesis' own inputs.
THESIS_ONLY = (
    "five chips the script's comments name", "N = 10 per gripper", "all C(20, 10) = 184 756",
    "six tests", "four-point grasp (`candidate`)", "at N = 10", "thesis value is "
    "computed from it", "head-7", "head 7's offset is set for head 6", "1 are on the front",
    "The 1 chosen designs", "= n/a", "RMS²_four-point",
)


def _significant(text: str) -> int:
    return len(text.lstrip("-").replace(".", "").lstrip("0"))


def thesis_numbers() -> list[str]:
    """The thesis' values as printed, those specific enough to mean the thesis when they
    appear (a decimal point and at least three significant digits: '0.3462', not '0.5')."""
    vals = set()
    for p in sorted((DATA / "thesis_values").glob("*.csv")):
        for v in pd.read_csv(p, dtype=str)["thesis_value"].dropna():
            v = v.strip()
            if "." in v and _significant(v) >= 3:
                vals.add(v.lstrip("-"))
    return sorted(vals)


def leaks(markdown: str) -> list[str]:
    """The thesis numbers and thesis-only phrases found in ``markdown``."""
    nums = [v for v in thesis_numbers()
            if re.search(rf"(?<![\d.]){re.escape(v)}(?!\d)", markdown)]
    return nums + [p for p in THESIS_ONLY if p in markdown]


def test_the_leak_check_can_fail():
    assert leaks("ε = 0.3462 N and 0.1677") == ["0.1677", "0.3462"]
    assert leaks("ε = 0.34621 N, 10.180 and 1.0") == []
    assert leaks("Of 9 designs, 1 are on the front") == ["1 are on the front"]
    assert {"0.1089", "4.63", "10.18", "3.1213"} <= set(thesis_numbers())


def markdown_outputs(executed_nb: Path) -> str:
    nb = json.loads(executed_nb.read_text())
    return "\n".join("".join(o.get("data", {}).get("text/markdown", ""))
                     for c in nb["cells"] if c["cell_type"] == "code"
                     for o in c.get("outputs", []))


def _grasp_quad(path: Path) -> Path:
    """A four-contact design of the user's own: contacts at (±2.1, ±2.1) mm, tilt −25°."""
    text = (DATA / "grasps" / "four_point.toml").read_text()
    text = re.sub(r'^name = .*$', 'name = "quad"', text, count=1, flags=re.M)
    text = text.replace('status = "recovered"', 'status = "assumed"')
    text = text.replace("tilt_deg = -12.0", "tilt_deg = -25.0").replace("2.2,", "2.1,")
    path.write_text(text)
    return path


RENAME = {"surface": "flat", "three_point": "tri", "four_point": "rim5"}


def _placement(path: Path) -> Path:
    """The shipped placement reconstruction, grippers renamed, values changed, one gripper
    with two trials fewer."""
    df = pd.read_csv(DATA / "trials" / "placement.csv")
    df["gripper"] = df["gripper"].map(RENAME)
    df["x_error_mm"] = (0.8 * df["x_error_mm"] + 0.013).round(4)
    df["y_error_mm"] = (1.1 * df["y_error_mm"] - 0.007).round(4)
    df["theta_error_deg"] = (0.62 * df["theta_error_deg"]).round(3)
    df = df[~((df["gripper"] == "tri") & (df["trial"] > df["trial"].max() - 2))]
    df.to_csv(path, index=False)
    return path


def _pull(path: Path) -> Path:
    """The shipped pull reconstruction, grippers renamed, forces scaled by 1.07."""
    df = pd.read_csv(DATA / "trials" / "pull.csv")
    df["gripper"] = df["gripper"].map(RENAME)
    df["force_N"] = (1.07 * df["force_N"]).round(5)
    df.to_csv(path, index=False)
    return path


def _space(path: Path) -> Path:
    """The thesis chip's design space with 4–5 contacts, μ = 0.4 and rim5's release model."""
    text = (DATA / "design" / "thesis_chip.toml").read_text()
    text = text.replace('name = "thesis_chip"', 'name = "user_chip"')
    text = re.sub(r"^count = \[3, 6\]", "count = [4, 5]", text, flags=re.M)
    text = re.sub(r"^mu = 0\.3 ", "mu = 0.4 ", text, flags=re.M)
    text = text.replace('"../machines/placement_model.toml"',
                        json.dumps(str(DATA / "machines" / "placement_model.toml")))
    text = text.replace('placement_gripper = "four_point"',
                        f"placement_gripper = {json.dumps(str(RIM5))}")
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> dict:
    d = tmp_path_factory.mktemp("other_inputs")
    grasps = [str(RIM5), str(_grasp_quad(d / "quad.toml"))]
    return {"dir": d, "grasps": grasps, "placement": str(_placement(d / "placement.csv")),
            "pull": str(_pull(d / "pull.csv")), "space": str(_space(d / "space.toml"))}


def parameters(stem: str, i: dict) -> dict:
    """Each notebook's non-thesis inputs, with parameters small enough for a test."""
    return {
        "01_workspace_wrench_matrix": dict(grasp_files=i["grasps"]),
        "02_grasp_wrench_space": dict(grasp_files=i["grasps"], mu=0.4, tilt_step_deg=2.0,
                                      rays=[4, 8, 16]),
        "03_plate_shear": dict(grasp_files=i["grasps"], meshes=[4, 8], refine_meshes=[4, 8, 16]),
        "04_pull_tests": dict(data_path=i["pull"], data_note="test data"),
        "05_placement": dict(data_path=i["placement"], candidate="rim5", n_bootstrap=200,
                             n_reconstructions=2, data_note="test data"),
        "06_machine_emulator": dict(program=str(DATA / "gcode" / "a3_corrected.gcode"),
                                    gripper=str(RIM5), sweep_gripper=str(RIM5),
                                    trials_path=i["placement"], n_trials=6, n_large=400,
                                    z_feeds_mm_s=[5, 150], plays_mm=[0.0, 0.05]),
        "07_design_space": dict(space_file=i["space"], n=48, n_variant=24, mu_values=[0.4],
                                counts=[5]),
        "08_robustness": dict(grasp_files=i["grasps"], samples=8, design_space_file=i["space"],
                              design_candidates=128, design_samples=32),
    }[stem]


STEMS = ["01_workspace_wrench_matrix", "02_grasp_wrench_space", "03_plate_shear",
         "04_pull_tests", "05_placement", "06_machine_emulator", "07_design_space",
         "08_robustness"]


@pytest.mark.parametrize("stem", STEMS)
def test_notebook_states_its_own_run(stem, inputs):
    out = inputs["dir"] / stem
    done = execute_notebook(ROOT / "notebooks" / f"{stem}.ipynb", out,
                            **parameters(stem, inputs))
    md = markdown_outputs(done)
    assert md.strip(), "the notebook printed no Markdown"
    assert leaks(md) == [], f"{stem} prints thesis numbers or sentences: {leaks(md)}"
    ledger = out / "ledger" / f"{stem}.csv"
    if ledger.is_file():
        rows = pd.read_csv(ledger, keep_default_na=False)
        # Appendix A.2's rows are computed from A.2's own stated contacts, not from the inputs
        rows = rows[~rows["id"].str.startswith("A2.")]
        assert set(rows["status"]) <= {"other-inputs"}, "a run on other inputs was scored"
    if stem == "05_placement":
        # the comparison table is named after this run's candidate
        assert (out / "tables" / "ch4_rim5_tests.csv").is_file()
        assert not (out / "tables" / "ch4_four_point_tests.csv").exists()
