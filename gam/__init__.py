"""gam — Grasp Analysis Methodology compendium.

SI units inside the package (m, N, N·m, Pa); millimetres only at the edges (grasp files, CSVs,
plots, CLI) where the thesis uses them. The package is layered; each layer imports only from the
layers below it (checked by ``make contracts``, ``[tool.importlinter]`` in pyproject.toml):

Entry points
    cli           the ``gam`` command; commands/ holds one module per sub-command
    jit           compiles the numba kernels ahead of use (``python -m gam.jit``)
Reports (what notebooks say, computed from their runs)
    reports       designs, gws, plate, pull, placement, emulator, design
Above the domains
    design        grasp design search: spaces, candidates, objectives, sweeps on Dask, NSGA-II
    plotting      figures, in one style; draws what it is given
Domains (none imports another)
    gws           grasp wrench space: contacts, wrenches, exact hulls, signed ε, Listing A.1 (§2.3, §3.3)
    plate         Kirchhoff plate bending and edge shear (§3.4–3.5)
    trials        trial CSV schemas, provenance, statistics, reconstruction (Chapter 4)
    emulator      G-code pick-and-place machine emulator (Appendix A.3)
Shared below every domain
    grasp         the grasp design: one gripper file (data/grasps/*.toml)
    uncertainty   what is uncertain about a grasp (data/uncertainty/*.toml, §2.3.3)
    ledger        the reproduction ledger
    grippers      gripper names and their grasp files
    placement     the placement record Chapter 4 and the emulator share
    notebook      one-line errors in notebooks
    tomlreader    TOML reading with errors naming file, line and field
    workspace     chip, safe zones, wafer (§3.1.1)
    io            atomic, deterministic result writing; outputs never onto inputs (guard_outputs)
    inputs        input files: regular files of bounded size only
    csvtable      CSV tables read as text and validated by pandera (trial CSVs, ledger parts)
    datadir       where the compendium's data/ directory is
    errors        input errors that name the file, line/row and field
    facts         units, the thesis' grippers, the §3.1.2 requirement, the §4.1 lever
    limits        every size limit and physical range inputs are checked against
"""

__version__ = "0.1.0"
