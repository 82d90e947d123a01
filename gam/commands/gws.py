"""``gam gws NAME|CONFIG.toml [--model L1|Linf] [--listing] [--json]``: grasp wrench space quality.

``NAME`` is a gripper name looked up as ``data/grasps/NAME.toml`` (gam.grippers); a path
ending in ``.toml`` is used as given.

Prints the corrected ε (signed, torques about the configured reference — the chip's centre of
mass by default — no jitter) for the subspaces FxFyFz, TxTyTz, FzTyTz, FzTxTy and the full 6-D
set ("all"), with the failure direction of each; ``--listing`` adds Listing A.1's three printed
values under its own labels (its "FzTxTy" holds rows Ty, Tz, Fz). Keys name axes in the order
Fx, Fy, Fz, Tx, Ty, Tz. A bad config exits 2 with a message naming the file and the field.
"""

from __future__ import annotations

import math

from ..grasp import WRENCH_MODELS, check_size, load_grasp
from ..grippers import resolve_grasp_path
from ..gws import LISTING_KEYS, SUBSPACES, evaluate, listing_values
from ..io import guard_outputs, to_json
from . import COMMANDS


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
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def result(cfg, model=None, listing=False) -> dict:
    """The CLI's JSON document for a loaded config."""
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
    guard_outputs({}, {"NAME|CONFIG.toml": path})
    cfg = load_grasp(path)
    if args.model is not None:
        check_size(cfg, args.model, field="--model")
    doc = result(cfg, model=args.model, listing=args.listing)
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
    return 0
