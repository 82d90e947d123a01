"""The gripper registry: a gripper is any grasp file.

A gripper name is any identifier matching :data:`gam.facts.GRIPPER_NAME`
(``[A-Za-z][A-Za-z0-9_-]*``). A name is found as ``<grasp_dir>/<name>.toml``, where the grasp
directory defaults to the compendium's ``data/grasps``; a path ending in ``.toml`` is used as
given. The thesis' three designs (:data:`gam.facts.THESIS_GRIPPERS`) are ordinary entries of
``data/grasps``; they only come first in displays (:func:`order_grippers`).

>>> check_gripper_name("my_gripper-2", "gripper")
'my_gripper-2'
>>> order_grippers(["zeta", "four_point", "alpha", "surface"])
['surface', 'four_point', 'alpha', 'zeta']
"""

from __future__ import annotations

import os
from pathlib import Path

from .datadir import data_subdir
from .errors import InputError
from .facts import GRIPPER_NAME, THESIS_GRIPPERS
from .limits import MAX_NAME_LENGTH

#: File name suffix of a grasp file.
GRASP_SUFFIX = ".toml"


def default_grasp_dir() -> Path:
    """The directory where gripper names are looked up: ``data/grasps`` found by
    :func:`gam.datadir.data_subdir` (``$GAM_DATA_DIR``, upwards from the current directory,
    beside the package).

    Returns
    -------
    Path
        The grasp directory (it may not exist when none of the above does).
    """
    return data_subdir("grasps")


def check_gripper_name(name, field: str = "gripper", *, file=None, line=None) -> str:
    """Return ``name`` if it is a valid gripper name, else raise :class:`InputError`.

    Parameters
    ----------
    name : object
        The candidate name (anything that is not a string is rejected).
    field : str
        The field, column or option the name came from, for the error message.
    file : str or Path, optional
        The file the name came from, for the error message.
    line : int, optional
        Its line or row, for the error message.

    Returns
    -------
    str
        ``name``, unchanged.

    Raises
    ------
    InputError
        ``name`` does not match :data:`gam.facts.GRIPPER_NAME`.

    >>> check_gripper_name("3point")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gam.errors.InputError: field 'gripper': gripper name '3point' must be a letter followed by ...
    """
    if not isinstance(name, str) or not GRIPPER_NAME.fullmatch(name):
        raise InputError(f"gripper name {str(name)[:80]!r} must be a letter followed by "
                         "letters, digits, '_' or '-'", file=file, line=line, field=field)
    if len(name) > MAX_NAME_LENGTH:
        raise InputError(f"gripper name of {len(name)} characters; at most {MAX_NAME_LENGTH}",
                         file=file, line=line, field=field)
    return name


def resolve_grasp_path(name_or_path, grasp_dir=None, *, field: str = "gripper") -> Path:
    """The grasp file for a gripper name or path.

    Parameters
    ----------
    name_or_path : str or Path
        A gripper name (matching :data:`gam.facts.GRIPPER_NAME`) or a path ending in ``.toml``.
    grasp_dir : str or Path, optional
        Where names are looked up; default :func:`default_grasp_dir`.
    field : str
        The option or field the value came from, for the error message.

    Returns
    -------
    Path
        ``<grasp_dir>/<name>.toml`` for a name, the path itself for a ``.toml`` path. Whether the
        file exists is left to the loader, which names the missing file.

    Raises
    ------
    InputError
        The value is neither a gripper name nor a ``.toml`` path.

    >>> resolve_grasp_path("four_point", "data/grasps").as_posix()
    'data/grasps/four_point.toml'
    >>> resolve_grasp_path("mine/g.toml").as_posix()
    'mine/g.toml'
    """
    text = os.fspath(name_or_path) if isinstance(name_or_path, (str, os.PathLike)) else None
    if text is not None and text.endswith(GRASP_SUFFIX):
        return Path(text)
    if text is not None and GRIPPER_NAME.fullmatch(text):
        check_gripper_name(text, field)
        base = Path(grasp_dir) if grasp_dir is not None else default_grasp_dir()
        return base / f"{text}{GRASP_SUFFIX}"
    raise InputError(f"{str(name_or_path)[:80]!r} is neither a gripper name (a letter followed by letters, "
                     "digits, '_' or '-') nor a path to a .toml grasp file", field=field)


def order_grippers(names) -> list[str]:
    """Display order: the thesis grippers first (in :data:`THESIS_GRIPPERS` order), then the
    others sorted; duplicates dropped.

    Parameters
    ----------
    names : iterable of str
        Gripper names.

    Returns
    -------
    list of str
    """
    present = set(names)
    thesis = [g for g in THESIS_GRIPPERS if g in present]
    return thesis + sorted(present.difference(THESIS_GRIPPERS))


def thesis_grasp_paths(grasp_dir=None) -> list[Path]:
    """The grasp files of the thesis' three designs, in display order.

    Parameters
    ----------
    grasp_dir : str or Path, optional
        Default :func:`default_grasp_dir`.

    Returns
    -------
    list of Path
    """
    return [resolve_grasp_path(g, grasp_dir) for g in THESIS_GRIPPERS]
