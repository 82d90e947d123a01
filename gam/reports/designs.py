"""The designs of a notebook run: its grasp files resolved and loaded, and whether they are the
thesis' own inputs (so that thesis-only sentences print only then).

Light on purpose (the grasp model and the gripper registry only): every report imports it.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..facts import LISTING_MU, LISTING_N_RAYS, THESIS_GRIPPERS
from ..grasp import GraspConfig, load_grasp, replace
from ..grippers import order_grippers, resolve_grasp_path
from ..notebook import parameter_list


def grasp_paths(grasp_files, data_dir) -> list[Path]:
    """The grasp files of a run, resolved.

    Parameters
    ----------
    grasp_files : list of str or Path
        Paths ending in ``.toml``, or gripper names looked up in ``<data_dir>/grasps``.
    data_dir : str or Path
        The compendium's ``data`` directory.

    Returns
    -------
    list of Path
    """
    if isinstance(grasp_files, Path):
        grasp_files = [grasp_files]
    grasp_files = parameter_list(grasp_files, "grasp_files")
    if not grasp_files:
        raise InputError("expected a non-empty list of grasp files", field="grasp_files")
    return [resolve_grasp_path(g, Path(data_dir) / "grasps", field="grasp_files")
            for g in grasp_files]


def load_designs(grasp_files, data_dir, mu: float | None = None,
                 n_rays: int | None = None) -> dict[str, GraspConfig]:
    """Load the designs of a run, in display order (gam.grippers.order_grippers).

    Parameters
    ----------
    grasp_files : list of str or Path
        See :func:`grasp_paths`.
    data_dir : str or Path
        The compendium's ``data`` directory.
    mu : float, optional
        Friction coefficient for every design (default: each file's).
    n_rays : int, optional
        Rays per friction cone for every design (default: each file's).

    Returns
    -------
    dict of str to GraspConfig

    Raises
    ------
    InputError
        A bad file, or two files with the same gripper name.
    """
    cfgs = [load_grasp(p) for p in grasp_paths(grasp_files, data_dir)]
    over = {k: v for k, v in (("mu", mu), ("n_rays", None if n_rays is None else int(n_rays)))
            if v is not None}
    by_name: dict[str, GraspConfig] = {}
    for cfg in cfgs:
        if cfg.name in by_name:
            raise InputError(f"gripper {cfg.name!r} is also defined in {by_name[cfg.name].path}",
                             file=cfg.path, line=1, field="name")
        by_name[cfg.name] = replace(cfg, **over) if over else cfg
    return {n: by_name[n] for n in order_grippers(by_name)}


def is_thesis_run(grasp_files, data_dir, mu: float = LISTING_MU,
                  n_rays: int = LISTING_N_RAYS) -> bool:
    """Whether a run's inputs are the thesis': the three thesis grasp files of ``data_dir``, in
    any order, with Listing A.1's μ and number of rays.

    >>> is_thesis_run(["surface", "three_point", "four_point"], "data", mu=0.5)
    False
    """
    given = [p.resolve() for p in grasp_paths(grasp_files, data_dir)]
    return (len(given) == len(THESIS_GRIPPERS) and thesis_files(grasp_files, data_dir)
            == set(THESIS_GRIPPERS) and mu == LISTING_MU and int(n_rays) == LISTING_N_RAYS)


def thesis_files(grasp_files, data_dir) -> set[str]:
    """The thesis grippers whose own file (``data_dir/grasps/<name>.toml``) is among a run's
    grasp files (a copy elsewhere, even unchanged, is the user's)."""
    given = {p.resolve() for p in grasp_paths(grasp_files, data_dir)}
    return {g for g in THESIS_GRIPPERS
            if (Path(data_dir) / "grasps" / f"{g}.toml").resolve() in given}


def thesis_only(text: str, thesis: bool) -> str:
    """``text`` when the run's inputs are the thesis', else an empty string: for sentences
    about the thesis' designs that a run on other inputs must not print."""
    return text if thesis else ""
