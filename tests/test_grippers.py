"""The gripper registry: names, paths, display order."""

from pathlib import Path

import pytest

from gam.errors import InputError
from gam.facts import THESIS_GRIPPERS
from gam.grippers import (
    check_gripper_name,
    default_grasp_dir,
    order_grippers,
    resolve_grasp_path,
    thesis_grasp_paths,
)

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["a", "Mine", "my_gripper", "gripper-2", "x9_y-z"])
def test_valid_names(name):
    assert check_gripper_name(name, "gripper") == name


@pytest.mark.parametrize("name", ["", "9a", "_a", "-a", "a b", "a.toml", "a/b", None, 3])
def test_invalid_names_name_the_field(name):
    with pytest.raises(InputError) as exc:
        check_gripper_name(name, "column 'gripper'", file="lab.csv", line=4)
    assert str(exc.value).startswith("lab.csv:4: field 'column 'gripper''")


def test_name_resolves_in_given_dir(tmp_path):
    assert resolve_grasp_path("mine", tmp_path) == tmp_path / "mine.toml"


def test_toml_path_is_kept_as_given(tmp_path):
    p = tmp_path / "sub" / "design.toml"
    assert resolve_grasp_path(p) == p
    assert resolve_grasp_path(str(p), "/elsewhere") == p


@pytest.mark.parametrize("bad", ["a b", "x.csv", "../up", "", 5])
def test_neither_name_nor_path(bad):
    with pytest.raises(InputError) as exc:
        resolve_grasp_path(bad, field="--gripper")
    assert "field '--gripper'" in str(exc.value)


def test_default_dir_is_the_compendiums(monkeypatch, tmp_path):
    monkeypatch.delenv("GAM_DATA_DIR", raising=False)
    monkeypatch.chdir(REPO / "notebooks")
    assert default_grasp_dir() == REPO / "data" / "grasps"
    monkeypatch.chdir(tmp_path)           # outside the checkout: the one beside the package
    assert default_grasp_dir() == REPO / "data" / "grasps"
    monkeypatch.setenv("GAM_DATA_DIR", str(tmp_path))
    assert default_grasp_dir() == tmp_path / "grasps"


def test_thesis_paths_exist(monkeypatch):
    monkeypatch.delenv("GAM_DATA_DIR", raising=False)
    paths = thesis_grasp_paths()
    assert [p.stem for p in paths] == list(THESIS_GRIPPERS)
    assert all(p.is_file() for p in paths)


def test_order():
    assert order_grippers(["b", "four_point", "a", "surface", "a"]) == ["surface", "four_point", "a", "b"]
    assert order_grippers(reversed(THESIS_GRIPPERS)) == list(THESIS_GRIPPERS)
    assert order_grippers([]) == []
