"""``gam gws NAME|CONFIG.toml [--model L1|Linf] [--listing] [--uncertainty U.toml [--samples N]
[--seed S]] [--json]``: grasp wrench space quality.

``NAME`` is a gripper name looked up as ``data/grasps/NAME.toml`` (gam.grippers); a path
ending in ``.toml`` is used as given.

Prints the corrected ε (signed, torques about the configured reference — the chip's centre of
mass by default — no jitter) for the subspaces FxFyFz, TxTyTz, FzTyTz, FzTxTy and the full 6-D
set ("all"), with the failure direction of each; ``--listing`` adds Listing A.1's three printed
values under its own labels (its "FzTxTy" holds rows Ty, Tz, Fz). Keys name axes in the order
Fx, Fy, Fz, Tx, Ty, Tz. A bad config exits 2 with a message naming the file and the field.

``--uncertainty`` (a file ``data/uncertainty/*.toml`` or its name) adds, per subspace, ε under
that uncertainty model (gam.gws.robust, §2.3.3): the nominal ε, the mean and median of N
sampled ε, the robust ε₀.₀₅ (5 % quantile) with a bootstrap interval, P(force closure) =
P(ε > 0), the samples and how many failed (no certified hull); and ∂ε/∂x, ∂ε/∂y of the nominal
ε per contact, N/mm. ``--samples`` is at most gam.gws.robust.MAX_SAMPLES.
"""

from __future__ import annotations

import math

from .. import limits
from ..errors import InputError
from ..facts import MM
from ..grasp import WRENCH_MODELS, check_size, load_grasp, replace
from ..grippers import resolve_grasp_path
from ..io import guard_outputs, to_json
from . import COMMANDS, option_int, uncertainty_options

# gam.gws and gam.uncertainty (numba kernels, scipy.stats: ~1.5 s) are imported inside the
# functions that compute, so a file refused while it is read costs no more than reading it.


def register(sub) -> None:
    """Add ``gam gws`` to the sub-command parser ``sub``."""
    p = sub.add_parser(
        "gws", help=COMMANDS["gws"],
        description="Grasp wrench space quality of a grasp configuration (data/grasps/*.toml): "
        "the signed ε-metric (N) per subspace and in 6-D, the failure directions, and "
        "optionally the values Listing A.1 prints for the same grasp.")
    p.add_argument("config", metavar="NAME|CONFIG.toml",
                   help="gripper name (data/grasps/NAME.toml) or a grasp configuration file "
                   "(format: data/grasps/README.md)")
    p.add_argument("--model", choices=WRENCH_MODELS, default=None,
                   help="wrench model: L1 (union) or Linf (Minkowski sum); default: the config's")
    p.add_argument("--listing", action="store_true",
                   help="also give Listing A.1's three printed values (its own labels)")
    uncertainty_options(
        p, "also give ε, and its sensitivity to each contact's position, under this uncertainty "
        "model",
        f"samples with --uncertainty (1 to {limits.MAX_ROBUST_SAMPLES:,}; default "
        f"{limits.DEFAULT_ROBUST_SAMPLES})",
        "seed of the samples and the bootstrap (integer ≥ 0; default 0)",
        samples_default=str(limits.DEFAULT_ROBUST_SAMPLES), seed_default="0")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def robust_result(cfg, unc, samples: int, seed: int) -> dict:
    """The ``robust`` and ``sensitivity`` parts of the JSON document (ε in N, slopes in N/mm)."""
    from ..gws import robust as rb

    rob = rb.robust_epsilon(cfg, unc, samples, seed)
    keys = ("nominal", "mean", "median", "p05", "p05_ci", "p_force_closure", "samples", "failed")
    sens = [{"contact": s.contact,
             "d_eps_dx": {k: v * MM for k, v in s.d_eps_dx.items()},
             "d_eps_dy": {k: v * MM for k, v in s.d_eps_dy.items()}} for s in rb.sensitivity(cfg)]
    return {"uncertainty": {"file": unc.path, "name": unc.name, "samples": samples, "seed": seed,
                            "quantile": rb.ROBUST_QUANTILE, "ci_level": rb.CI_LEVEL,
                            "sensitivity_unit": "N/mm", "sensitivity_step_mm": rb.FD_STEP / MM},
            "robust": {s: {k: getattr(r, k) for k in keys} for s, r in rob.items()},
            "sensitivity": sens}


def result(cfg, model=None, listing=False) -> dict:
    """The CLI's JSON document for a loaded config."""
    from ..gws import SUBSPACES, evaluate, listing_values

    ev = evaluate(cfg, model=model)
    out = {"epsilon": {k: ev["epsilon"][k] for k in SUBSPACES},
           "failure_direction": {k: ev["failure_direction"][k] for k in SUBSPACES}}
    if listing:
        out["listing"] = listing_values(cfg, model=model)
    return out


def _fmt_dir(d) -> str:
    return "—" if d is None else "(" + ", ".join(f"{round(v, 3) + 0.0:+.3f}" for v in d) + ")"


def run(args) -> int:
    """``gam gws``: ε per subspace of one grasp file, as text or JSON; exit status."""
    path = resolve_grasp_path(args.config, field="NAME|CONFIG.toml")
    samples = option_int(args.samples, "--samples", 1, limits.MAX_ROBUST_SAMPLES, "a sample count")
    seed = option_int(args.seed, "--seed", 0, 2 ** 63 - 1, "a seed")
    guard_outputs({}, {"NAME|CONFIG.toml": path})
    cfg = load_grasp(path)
    if args.model is not None:
        check_size(cfg, args.model, field="--model")
    unc = None
    if args.uncertainty is not None:
        from ..uncertainty import load_uncertainty, resolve_uncertainty_path

        unc = load_uncertainty(resolve_uncertainty_path(args.uncertainty, field="--uncertainty"))
        if args.model not in (None, "L1"):
            raise InputError("--uncertainty samples the L1 wrench model only", field="--model")
    doc = result(cfg, model=args.model, listing=args.listing)
    from ..gws import LISTING_KEYS, SUBSPACES          # loaded by result()
    if unc is not None:
        doc.update(robust_result(replace(cfg, wrench_model=args.model or cfg.wrench_model), unc,
                                 samples, seed))
    if args.json:
        print(to_json(doc))
        return 0
    model = args.model or cfg.wrench_model
    print(f"{cfg.name} ({cfg.status}) — {path}")
    print(f"  {cfg.k} contacts, tilt {math.degrees(cfg.tilt):g} deg, mu {cfg.mu:g}, "
          f"{cfg.n_rays} rays, force bound {cfg.force_bound:g} N, {model}, "
          f"torques about the {'centre of mass' if cfg.torque_reference == 'com' else 'centroid'}"
          f"{', suction' if cfg.suction else ''}")
    print(f"  {'subspace':<9} {'epsilon (N)':>12}  failure direction")
    for k in SUBSPACES:
        print(f"  {k:<9} {doc['epsilon'][k]:>12.6f}  {_fmt_dir(doc['failure_direction'][k])}")
    if args.listing:
        print("  Listing A.1 (centroid torques, |distance|; its 'FzTxTy' holds rows Ty, Tz, Fz):")
        for k in LISTING_KEYS:
            print(f"  {k:<9} {doc['listing'][k]:>12.6f}")
    if unc is not None:
        _print_robust(doc)
    return 0


def _print_robust(doc: dict) -> None:
    from ..gws import SUBSPACES

    u = doc["uncertainty"]
    print(f"  under {u['name']} ({u['file']}), {u['samples']} samples, seed {u['seed']}:")
    print(f"  {'subspace':<9} {'nominal':>9} {'mean':>9} {'p05':>9} {'p05 95% CI':>19} "
          f"{'P(FC)':>6} {'failed':>6}")
    for k, r in doc["robust"].items():
        lo, hi = r["p05_ci"]
        print(f"  {k:<9} {r['nominal']:>9.5f} {r['mean']:>9.5f} {r['p05']:>9.5f} "
              f"{lo:>9.5f}–{hi:<9.5f} {r['p_force_closure']:>6.3f} {r['failed']:>6d}")
    print(f"  sensitivity of the nominal ε to each contact's position, N/mm "
          f"(central differences, ±{u['sensitivity_step_mm']:g} mm), dε/dx | dε/dy:")
    print("  " + f"{'contact':<22}" + "".join(f"{k:>16}" for k in SUBSPACES))
    for s in doc["sensitivity"]:
        cells = "".join(f"{_z(s['d_eps_dx'][k]):>+8.4f}|{_z(s['d_eps_dy'][k]):<+7.4f}"
                        for k in SUBSPACES)
        print(f"  {s['contact']:<22}{cells}")


def _z(v: float) -> float:
    """``v`` rounded to the printed 4 decimals, without a negative zero."""
    return round(v, 4) + 0.0
