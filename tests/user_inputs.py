"""A user's own inputs, one home for every test that runs a notebook on them: grasp files (five
rim contacts, a four-contact layout of their own, and two frictionless designs whose ε is known
in closed form), placement and pull CSVs derived from the shipped ones with renamed grippers and
changed values, a pick-and-place program whose times are known by hand, a smaller design
space and another μ.

:func:`write` puts the files in one directory; :func:`parameters` gives each notebook's
parameters for them. ``conftest.on_user_inputs`` runs a notebook on them once per test run, so
that test modules checking different things of the same run (test_other_inputs: no thesis
number in what it prints; test_ch3_notebooks: the closed-form designs; test_emulator_notebook:
the program's hand-computed times) share one execution.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
RIM5 = ROOT / "tests" / "data" / "grasps" / "rim5.toml"
#: Two side-face contacts in the gap plus two on the rim.
GAP_RIM = ROOT / "tests" / "data" / "grasps" / "gap_rim.toml"

#: Four frictionless contacts at the corners (±2.2, ±2.2, 0.25) mm, tilted −45° towards the
#: centroid, force bound 0.75 N, the suction column Fz = −0.75 N, L1. The forces are
#: (±0.375, ±0.375, 0.75/√2) N, so conv in FxFyFz is a square pyramid with its apex at
#: (0, 0, −0.75) N; its nearest facets contain an edge x = 0.375 N (z = c) and the apex, at a
#: distance 0.375·0.75/√(0.375² + (c + 0.75)²) from the origin.
C45 = 0.75 / math.sqrt(2)
EPS_SYM45 = 0.375 * 0.75 / math.hypot(0.375, C45 + 0.75)

#: A one-chip pick and place on the Hyrel profile whose event times test_emulator_notebook
#: computes by hand (rest-to-rest trapezoids): pick at (250, 250) mm, place at (200.5, 200) mm,
#: travel height 2 mm, dwell 400 ms, no G28 before the end (the first one is charged 0 s).
PROGRAM = """T0
M660 H0 Z0
G28
G0 Z2
G0 X250 Y250
G0 Z0.5
G4 P400
G0 Z2
G0 X200 Y200
G0 X200.5
G0 Z0.5
G4 P400
G0 Z2
M2
"""

#: The shipped trial CSVs' grippers, renamed.
RENAME = {"surface": "flat", "three_point": "tri", "four_point": "rim5"}


def synthetic_design(name: str, tilt_deg: float, side_face: bool = False) -> str:
    """The test config GOOD (Listing A.1's corner contacts) made frictionless, with torques about
    the centre of mass; ``side_face`` moves the first contact onto the side face x = +2.5 mm."""
    from test_grasp_config import GOOD

    text = (GOOD.replace('name = "demo"', f'name = "{name}"')
            .replace("tilt_deg = -90", f"tilt_deg = {tilt_deg}")
            .replace('torque_reference = "centroid"', 'torque_reference = "com"')
            .replace('wrench_model = "L1"', 'wrench_model = "L1"\ncontact_model = "PWoF"'))
    return text.replace("[2.2, 2.2, 0.25]", "[2.5, 0.0, 0.0]") if side_face else text


def write_synthetic(d: Path) -> list[str]:
    """``sym45`` (ε = :data:`EPS_SYM45` in FxFyFz) and ``Flat-1`` (vertical frictionless forces
    and the suction: collinear in FxFyFz, so ε is exactly 0; one contact touches the side face
    x = +2.5 mm, in the dicing gap) in ``d``; returns their paths."""
    (d / "sym45.toml").write_text(synthetic_design("sym45", -45))
    (d / "Flat-1.toml").write_text(synthetic_design("Flat-1", -90, side_face=True))
    return [str(d / "sym45.toml"), str(d / "Flat-1.toml")]


def _grasp_quad(path: Path) -> Path:
    """A four-contact design of the user's own: contacts at (±2.1, ±2.1) mm, tilt −25°."""
    text = (DATA / "grasps" / "four_point.toml").read_text()
    text = re.sub(r'^name = .*$', 'name = "quad"', text, count=1, flags=re.M)
    text = text.replace('status = "recovered"', 'status = "assumed"')
    text = text.replace("tilt_deg = -12.0", "tilt_deg = -25.0").replace("2.2,", "2.1,")
    path.write_text(text)
    return path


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


def paths(d: Path) -> dict:
    """The user's files in ``d`` by role, as :func:`write` writes them."""
    return {"dir": d, "grasps": [str(RIM5), str(d / "quad.toml")],
            "synthetic": [str(d / "sym45.toml"), str(d / "Flat-1.toml")],
            "placement": str(d / "placement.csv"), "pull": str(d / "pull.csv"),
            "program": str(d / "synthetic.gcode"),
            "space": str(d / "space.toml"),
            # a face grasp of one's own, five rim contacts, side-face contacts in the gap and
            # the thesis' own four-point file (test_plate_notebook reads this run too)
            "plate_grasps": [str(d / "flat.toml"), str(RIM5), str(GAP_RIM),
                             str(DATA / "grasps" / "four_point.toml")]}


def write(d: Path) -> dict:
    """Write the user's files into ``d`` (created); returns :func:`paths`."""
    d.mkdir(parents=True, exist_ok=True)
    _grasp_quad(d / "quad.toml")
    text = (DATA / "grasps" / "surface.toml").read_text(encoding="utf-8")
    (d / "flat.toml").write_text(text.replace('name = "surface"', 'name = "flat"'),
                                 encoding="utf-8")
    write_synthetic(d)
    _placement(d / "placement.csv")
    _pull(d / "pull.csv")
    _space(d / "space.toml")
    (d / "synthetic.gcode").write_text(PROGRAM)
    return paths(d)


def parameters(stem: str, i: dict) -> dict:
    """Each notebook's non-thesis inputs, with parameters small enough for a test.

    Notebook 01 takes only grasp files, so its one run holds the user's designs and the
    closed-form ones: test_other_inputs reads what it prints, test_ch3_notebooks its contacts
    table. (Notebook 02 keeps them apart: the closed forms need μ = 0, at which Listing A.1's
    cones collapse onto the normals, and the user's run is at μ = 0.4.)
    """
    return {
        "01_workspace_wrench_matrix": dict(grasp_files=i["grasps"] + i["synthetic"]),
        "02_grasp_wrench_space": dict(grasp_files=i["grasps"], mu=0.4, tilt_step_deg=2.0,
                                      rays=[4, 8, 16]),
        # ν and load not the thesis', meshes 12 and gam plate's default 24 (test_plate_notebook
        # compares with gam plate there)
        "03_plate_shear": dict(grasp_files=i["plate_grasps"], nu=0.25, total_force_N=1.6,
                               meshes=[12, 24]),
        "04_pull_tests": dict(data_path=i["pull"], data_note="test data"),
        "05_placement": dict(data_path=i["placement"], candidate="rim5", n_bootstrap=200,
                             n_reconstructions=2, data_note="test data"),
        # the campaign of rim5 alone: notebook 05 reads it as a one-gripper lab file
        # (conftest.emulated_campaign); the program's times are computed by hand
        "06_machine_emulator": dict(program=i["program"], gripper=str(RIM5), grippers=[str(RIM5)],
                                    sweep_gripper=str(RIM5), trials_path=i["placement"],
                                    n_trials=6, n_large=400, z_feeds_mm_s=[5, 150],
                                    plays_mm=[0.0, 0.05]),
        "07_design_space": dict(space_file=i["space"], n=48, n_variant=24, mu_values=[0.4],
                                counts=[5]),
        "08_robustness": dict(grasp_files=i["grasps"], samples=8, design_space_file=i["space"],
                              design_candidates=128, design_samples=32),
    }[stem]


STEMS = ["01_workspace_wrench_matrix", "02_grasp_wrench_space", "03_plate_shear",
         "04_pull_tests", "05_placement", "06_machine_emulator", "07_design_space",
         "08_robustness"]
