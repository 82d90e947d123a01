"""Notebook 07 on synthetic input with a known best: a design space whose every candidate is
the four-point corner grasp, so the front is that grasp and its ε is gam gws's."""


import pandas as pd
import pytest
from conftest import ROOT, execute_notebook

from gam import gws
from gam.grasp import load_grasp

pytestmark = pytest.mark.notebooks

NB = ROOT / "notebooks" / "07_design_space.ipynb"

KNOWN = """name = "known_best"
[chip]
size_mm = [5.0, 5.0]
thickness_mm = 0.5
rim_mm = 0.5
gap_mm = 0.5
[contacts]
count = 4
inset_mm = 0.3
sites_per_side = 2
height_mm = 0.25
[grasp]
tilt_deg = -12.0
mu = 0.3
n_rays = 8
force_bound_N = 0.75
suction = true
wrench_model = "L1"
[gripper]
stopper_clearance_mm = 0.05
wall_mm = 0.2
[objectives]
epsilon = ["FzTxTy"]
shear = true
[plate]
mesh = 6
"""


def test_notebook_finds_the_known_best(tmp_path):
    space = tmp_path / "known.toml"
    space.write_text(KNOWN)
    out = tmp_path / "results"
    execute_notebook(NB, out, space_file=str(space), n=8, n_variant=4, mu_values=[0.3],
                     counts=[4])
    four = load_grasp(ROOT / "data" / "grasps" / "four_point.toml")
    known = gws.evaluate(four, subspaces=("FzTxTy",))["epsilon"]["FzTxTy"]
    front = pd.read_csv(out / "tables" / "design_front.csv")
    assert len(front) == 1 and front["k"].iloc[0] == 4
    assert front["eps_FzTxTy_N"].iloc[0] == pytest.approx(known, rel=1e-5)   # CSV keeps 6 digits
    st = pd.read_csv(out / "tables" / "design_thesis_standing.csv").set_index("design")
    assert st.loc["four_point", "shear_coef"] == pytest.approx(front["shear_coef"].iloc[0], rel=1e-5)
    assert st.loc["four_point", "dominated_by"] == 0
    written = sorted((out / "design").glob("design_*.toml"))
    assert written
    assert gws.evaluate(load_grasp(written[0]), subspaces=("FzTxTy",))["epsilon"][
        "FzTxTy"] == pytest.approx(known, rel=1e-12)
    assert (out / "ledger" / "07_design_space.csv").read_text().count("\n") == 1   # header only
