"""gam — Grasp Analysis Methodology compendium.

SI units inside the package (m, N, N·m, Pa); millimetres only at the edges (configs, plots,
CLI) where the thesis uses them. One job per module:

contacts   contact models, friction cones, the listing's normal-tilt rule (§2.3.3)
wrenches   grasp matrix, L1 / L∞ wrench sets (§2.3.3, eq. 2.7–2.11)
quality    convex hull, signed ε-metric, failure direction (§2.3.4)
workspace  chip, safe zones, wafer (§3.1.1)
grasp      grasp configurations from TOML (data/grasps)
thesis     faithful ports of the thesis' own procedures (Listing A.1, Appendix A.2)
plate      Kirchhoff plate solvers (§3.4–3.5)
trials     trial CSV schemas and statistics (Chapter 4)
emulator   G-code pick-and-place machine emulator (Appendix A.3)
plotting   figures
ledger     the reproduction ledger
io         atomic, deterministic result writing
errors     input errors that name the file, line/row and field
cli        the `gam` command
"""

__version__ = "0.1.0"
