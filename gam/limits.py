"""The limits every input is checked against before any work is done.

One table of numbers, so that every loader and every command states the same limits and the
format READMEs (``data/README.md``, ``data/grasps/README.md``, ``data/design/README.md``) can
quote them. Two kinds:

* **sizes** a user can type (file sizes, nesting, counts, meshes, resamples): derived from what
  this compendium's development machine (2 cores, a few GB) evaluates in under 10 s and 1 GB,
  so that a typo can never hang the machine or ask for terabytes;
* **physical ranges** of grasp quantities: far wider than any MEMS gripper needs, narrow enough
  that every product the solvers form stays a normal double (``force_bound_N = 1e200`` would
  otherwise reach qhull as 1e400 = inf).

Nothing here imports the rest of ``gam``.
"""

from __future__ import annotations

#: Largest input file (TOML, G-code aside) read, bytes: grasp and design files are a few KB.
MAX_TOML_BYTES = 1 << 20
#: Deepest nesting of tables and arrays in a TOML file (ours use 2).
MAX_TOML_DEPTH = 32
#: Most decimal digits of an integer in a TOML file (int64 has 19).
MAX_INT_DIGITS = 19
#: Integers a user types (trial numbers, seeds, counts) fit in int64.
INT64_MAX = 2**63 - 1

#: Largest trial or ledger CSV read, bytes (the thesis' reconstructions are ~100 KB).
MAX_CSV_BYTES = 64 << 20
#: Longest CSV field, characters (a note of a ledger row is a few hundred).
MAX_CSV_FIELD = 10_000
#: Most grippers in one trial CSV (each is a group with its own statistics).
MAX_GRIPPERS = 1_000
#: Longest gripper name, characters (it becomes part of file names and ledger ids).
MAX_NAME_LENGTH = 64

#: Rays per friction cone: 32 rays on 4 contacts evaluate in ~5 s, 64 in ~16 s.
MAX_RAYS = 32
#: Contacts in one grasp.
MAX_CONTACTS = 32
#: Points of an L1 wrench set (contacts × rays): 8 rays on 32 contacts take ~7 s.
MAX_L1_POINTS = 256
#: Points of an L∞ wrench set, (n_rays + 1)^k (× 2 with suction): 13,122 take ~8 s.
LINF_MAX_POINTS = 20_000

#: Physical ranges: field -> (low, high), in the units of the grasp file's keys.
MU = (0.0, 10.0)
FORCE_BOUND_N = (1e-6, 1e4)
TORQUE_SCALE_MM = (1e-3, 1e3)
CHIP_SIZE_MM = (0.1, 300.0)
CHIP_THICKNESS_MM = (0.01, 10.0)
GAP_MM = (0.0, 10.0)
CLEARANCE_MM = (0.0, 10.0)

#: Plate command: side lengths (mm), thickness (mm), FEM mesh (cells per side: 48 takes ~7 s
#: of CPU and 0.7 GB, 64 over 1 GB).
PLATE_SIZE_MM = (0.01, 1e4)
PLATE_THICKNESS_MM = (1e-4, 1e3)
#: The plate's aspect ratio a/b stays within 1/100–100 (the series and meshes assume both sides
#: resolve).
PLATE_MAX_ASPECT = 100.0
PLATE_MAX_MESH = 48
#: The least mesh density a refinement study can start from (its coarsest mesh is mesh/3).
PLATE_MIN_MESH = 6
#: Default mesh density of ``gam.plate.plate_maxima`` (the finest of its three meshes).
PLATE_DEFAULT_MESH = 24
#: Robust plate shear (``gam plate --uncertainty``), samples unless told otherwise: a power of
#: two (Sobol's balance); 64 keep the three thesis designs to about ten seconds (50 ms per
#: sample on one core).
PLATE_DEFAULT_ROBUST_SAMPLES = 64
#: Most samples one robust plate evaluation may draw: each is k solves of the plate's ~7000
#: DOFs (10–30 ms), so 4096 samples take one to two minutes.
PLATE_MAX_ROBUST_SAMPLES = 2 ** 12
#: Most point supports on a plate.
PLATE_MAX_POINTS = 64
#: Uniform load magnitude, N/mm² (1e3 N/mm² = 1 GPa), and total load, N.
PLATE_MAX_Q = 1e3
PLATE_MAX_TOTAL_LOAD = 1e9

#: Largest magnitude of a trial CSV's measurements, in the column's unit: a placement error of
#: a metre or a pull of 10 kN is a typo on a 5 mm chip, and 1e308 would make every RMS inf.
TRIAL_BOUNDS = {"x_error_mm": 1e3, "y_error_mm": 1e3, "displacement_mm": 1e3, "force_N": 1e4}

#: Bootstrap resamples (10,000 on the thesis' 30 placements take ~1 s), and resampled values in
#: all (resamples × placements × 3 axes; scipy draws a gripper's resamples at once).
MAX_BOOTSTRAP = 100_000
#: Bootstrap resamples of the placement RMS intervals unless --bootstrap says otherwise.
DEFAULT_BOOTSTRAP = 9999
MAX_BOOTSTRAP_DRAWS = 30_000_000

#: Seeds of random streams (bootstrap, Sobol scrambling, NSGA-II): numpy's legacy seeding,
#: which pymoo uses, takes 32-bit unsigned integers.
MAX_SEED = 2**32 - 1

#: Design search: candidates of one sweep, population × generations of one optimisation.
MAX_CANDIDATES = 10_000_000
MAX_EVALUATIONS = 10_000_000
#: Sampled grippers of one robust ε (``--samples``): 2^16 wrench sets of the four-point grasp
#: are about 0.1 GB, and the 6-D hulls of that many take minutes.
MAX_ROBUST_SAMPLES = 2 ** 16
#: Sampled grippers per robust ε unless --samples says otherwise (gam gws, gam design).
DEFAULT_ROBUST_SAMPLES = 256
#: Robust design search (``--uncertainty``): candidates × samples per candidate. 10⁴ × 256
#: take about 2–3 min on the 2-core machine with 2 workers, so 10⁸ is hours, not days.
MAX_SAMPLED_GRASPS = 100_000_000
#: Largest NSGA-II population (each generation holds it in memory at once).
MAX_POPULATION = 100_000
#: Most Dask worker processes per core of this machine.
WORKERS_PER_CORE = 2
#: Seconds to wait for a Dask scheduler to answer.
SCHEDULER_TIMEOUT_S = 3
