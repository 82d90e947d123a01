"""``gam plate``: Kirchhoff plate under uniform load, any edges and point supports (§3.4–3.5).

    gam plate --size A B --nu NU --edges XXXX [--points corners | x:y,x:y,...]
              [--method auto|series|fem] [--mesh N] [--thickness T]
              [--q N_PER_MM2 | --total-load N] [--json]
    gam plate --grasp NAME|FILE.toml [--reading points|table|text] [--nu NU] [--mesh N] ...
              [--uncertainty NAME|U.toml [--samples N] [--seed S]]

With ``--grasp`` the supports come from the grasp file (gam.plate.grasps.supports_for_grasp):
point contacts are point supports at their (x, y) on an otherwise free plate (``points``, the
default); a face grasp keeps its edge reading; ``table`` / ``text`` are Table 3.3's and §3.4's
readings of the thesis' three designs. The chip's size and thickness are the file's ``[chip]``;
the supports used are printed (``supports`` in JSON). The value designs are compared by is the
finite shear "Q_far": the largest max(|Qx|, |Qy|) at distance >= t from the corners and supports.

With ``--grasp`` and ``--uncertainty`` (a file ``data/uncertainty/*.toml`` or its name) the
point supports move with N sampled contacts (the same samples ``gam gws --uncertainty`` draws
for that seed; gam.plate.robust): Q_far's nominal value, mean, median, 5 % and 95 % quantiles
and maximum, a bootstrap interval on the 95 % quantile (the bad tail: more shear is worse), and
the samples that failed (collinear supports, a contact off the chip) or were near-singular (a
support carrying more than 10 times the load), counted, never raised. A face grasp's edge
supports do not move: it says so and reports the nominal value. ``--samples`` is at most
gam.plate.robust.MAX_SAMPLES; the ``robust`` object of the JSON holds it all.

Sizes, thickness and point coordinates are in millimetres, points measured from the corner
(x, y) = (0, 0); edges are four letters S/C/F for x = 0, x = a, y = 0, y = b. Results are
dimensionless (a = the side along x): w D/(q a⁴), M/(q a²), Q/(q a), V/(q a), R/(q a²), maxima
of absolute values over the plate. A quantity that grows without bound under mesh refinement
(next to a point support, at a clamped–free corner) is null and listed under "singular", with
the points where it is singular under "singular_points" (mm). With a load (``--q`` in N/mm² or
``--total-load`` in N spread over the plate) the results are also given in units: shear forces in
N/mm, shear stresses τ = 3Q/(2t) in kPa, moments in N·mm/mm, reactions in N, deflection in µm.
"""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING

from .. import limits
from ..errors import InputError
from ..facts import MM, PLATE_READINGS
from ..grasp import load_grasp
from ..grippers import resolve_grasp_path
from ..io import guard_outputs, to_json
from . import COMMANDS, ascii_float, ascii_int, option_int, uncertainty_options

# The solvers (gam.plate: scikit-fem, scipy, numba, pandas; 2 s of CPU) and the uncertainty
# model (scipy.stats) are imported where a plate is built, not here: the parser, and a refused
# option, need only the limits, the readings and the defaults.
if TYPE_CHECKING:
    from ..plate import Plate

#: key -> label of the text output, coefficient and (with a load) unit
_LABELS = {"w_max": ("w D/(q a^4)", "um"), "Mx_max": ("Mx/(q a^2)", "N mm/mm"),
           "My_max": ("My/(q a^2)", "N mm/mm"), "Qx_max": ("Qx/(q a)", "N/mm"),
           "Qy_max": ("Qy/(q a)", "N/mm"), "Vx_max": ("Vx/(q a)", "N/mm"),
           "Vy_max": ("Vy/(q a)", "N/mm"), "corner_reaction": ("R_corner/(q a^2)", "N")}
_UNIT_KEY = {"um": "um", "N mm/mm": "N", "N/mm": "N_per_mm", "N": "N"}


def _points(text: str | None, a: float, b: float) -> tuple:
    if text is None or text.strip() == "":
        return ()
    if text.strip().lower() == "corners":
        return ((0.0, 0.0), (a, 0.0), (0.0, b), (a, b))
    items = text.split(",")
    if len(items) > limits.PLATE_MAX_POINTS:
        raise InputError(f"{len(items)} points, more than {limits.PLATE_MAX_POINTS}",
                         field="--points")
    pts = []
    for item in items:
        parts = item.split(":")
        if len(parts) != 2:
            raise InputError(f"point {item!r} is not x:y (mm), e.g. --points 0:0,5:0,2.5:5",
                             field="--points")
        try:
            x, y = float(parts[0]) * MM, float(parts[1]) * MM
        except ValueError:
            raise InputError(f"point {item!r}: coordinates must be numbers (mm)",
                             field="--points") from None
        if not (-1e-9 <= x <= a + 1e-9 and -1e-9 <= y <= b + 1e-9):
            raise InputError(f"point {item!r} is off the {a / MM:g}×{b / MM:g} mm plate "
                             "(0 ≤ x ≤ a, 0 ≤ y ≤ b)", field="--points")
        pts.append((x, y))
    return tuple(pts)


def register(sub) -> None:
    """Add ``gam plate`` to the sub-command parser ``sub``."""
    p = sub.add_parser(
        "plate", help=COMMANDS["plate"],
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grasp", default=None, metavar="NAME|FILE.toml",
                   help="derive chip and supports from a grasp file (not with --size, "
                   "--thickness, --edges, --points)")
    p.add_argument("--reading", default="points", choices=PLATE_READINGS,
                   help="with --grasp: points (point supports at the contacts; default), or "
                   "table / text (Table 3.3 / §3.4, thesis designs and face grasps)")
    p.add_argument("--size", nargs=2, type=ascii_float, metavar=("A", "B"), default=None,
                   help="side lengths along x and y (mm); default 5 5, the thesis chip")
    p.add_argument("--thickness", type=ascii_float, default=None, metavar="T",
                   help="thickness (mm), for the shear stress; default 0.5")
    p.add_argument("--nu", type=ascii_float, default=0.3, help="Poisson's ratio; default 0.3")
    p.add_argument("--edges", default=None,
                   help="S/C/F for the edges x=0, x=a, y=0, y=b; default SSSS")
    p.add_argument("--points", default=None,
                   help="point supports: 'corners' or x:y,x:y,... in mm from the corner (0,0)")
    p.add_argument("--method", default="auto", choices=("auto", "series", "fem"),
                   help="auto: Lévy series when two opposite edges are simply supported and "
                   "there are no points, else finite elements")
    p.add_argument("--mesh", type=ascii_int, default=limits.PLATE_DEFAULT_MESH,
                   help="finite-element mesh density (cells per side) of the finest of the "
                   f"three meshes solved (mesh/3, 2 mesh/3, mesh), 6–{limits.PLATE_MAX_MESH}; "
                   f"default {limits.PLATE_DEFAULT_MESH}")
    load = p.add_mutually_exclusive_group()
    load.add_argument("--q", type=ascii_float, default=None, metavar="N_PER_MM2",
                      help="uniform load, N/mm²: also report N/mm, kPa, N and µm")
    load.add_argument("--total-load", type=ascii_float, default=None, metavar="N",
                      help="total force spread uniformly over the plate, N (q = N/(a b))")
    uncertainty_options(
        p, "with --grasp: also give Q_far with the point supports moved by this uncertainty "
        "model's samples",
        f"samples with --uncertainty (1 to {limits.PLATE_MAX_ROBUST_SAMPLES:,}; default "
        f"{limits.PLATE_DEFAULT_ROBUST_SAMPLES})",
        "seed of the samples and the bootstrap with --uncertainty (integer ≥ 0; default 0)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _load(args, a: float, b: float) -> float | None:
    """The uniform load in Pa from --q or --total-load, or None without a load."""
    for value, name, q in ((args.q, "--q", lambda v: v * 1e6),
                           (args.total_load, "--total-load", lambda v: v / (a * b))):
        if value is not None:
            if not (math.isfinite(value) and value != 0):
                raise InputError(f"must be a finite non-zero number, got {value}", field=name)
            top = limits.PLATE_MAX_Q if name == "--q" else limits.PLATE_MAX_TOTAL_LOAD
            if abs(value) > top or abs(value) < 1e-12 * top:
                raise InputError(f"|{value:g}| is outside {1e-12 * top:g}–{top:g}", field=name)
            return q(value)
    return None


def _within(value: float, lo: float, hi: float, option: str, unit: str) -> float:
    """``value`` if finite and in [lo, hi], else InputError naming ``option``."""
    if not (math.isfinite(value) and lo <= value <= hi):
        raise InputError(f"{value:g} {unit} is outside {lo:g}–{hi:g} {unit}", field=option)
    return value


def _check_args(args) -> None:
    """Every size the user typed, against :mod:`gam.limits`, before any allocation (a grasp
    file's chip is checked by its loader)."""
    if args.size is not None:
        for v in args.size:
            _within(float(v), *limits.PLATE_SIZE_MM, "--size", "mm")
        a, b = args.size
        if max(a / b, b / a) > limits.PLATE_MAX_ASPECT:
            raise InputError(f"aspect ratio {max(a / b, b / a):g} is more than "
                             f"{limits.PLATE_MAX_ASPECT:g}", field="--size")
    if args.thickness is not None:
        _within(float(args.thickness), *limits.PLATE_THICKNESS_MM, "--thickness", "mm")
    if not math.isfinite(args.nu):
        raise InputError(f"{args.nu} is not a finite number", field="--nu")
    if not limits.PLATE_MIN_MESH <= args.mesh <= limits.PLATE_MAX_MESH:
        raise InputError(f"{args.mesh} is outside {limits.PLATE_MIN_MESH}–{limits.PLATE_MAX_MESH} "
                         "cells per side", field="--mesh")


def _points_text(points) -> str:
    return ", ".join(f"({x:g}, {y:g})" for x, y in points)


def _line(key: str, res: dict, dim: dict | None) -> str:
    label, unit = _LABELS[key]
    v = res[key]
    if v is None:
        far = res["far"][key]
        where = _points_text(res["singular_points"].get(key, []))
        rate = res["rates"][key]
        growth = (f"max ~ h^-{rate:.2f} +- {res['rate_spread'][key]:.2f}" if rate is not None
                  else "grows under refinement; rate not converged")
        text = (f"  max |{label:<17}| singular at {where} mm ({growth}); "
                f"{far:.5g} at >= {res['far_radius_mm']:g} mm from there")
        if dim is not None:
            text += f" = {dim['far'][f'{key}_{_UNIT_KEY[unit]}']:.5g} {unit}"
            if f"tau_{key}_kPa" in dim["far"]:
                text += f", tau = {dim['far'][f'tau_{key}_kPa']:.5g} kPa"
        return text
    text = f"  max |{label:<17}| {v:.5g}"
    if dim is not None:
        text += f"  = {dim[f'{key}_{_UNIT_KEY[unit]}']:.5g} {unit}"
        if f"tau_{key}_kPa" in dim:
            text += f", tau = {dim[f'tau_{key}_kPa']:.5g} kPa"
    return text


def _text(plate: Plate, res: dict, dim: dict | None, supports=None) -> list[str]:
    lines = [] if supports is None else [
        f"grasp {supports.grasp}, reading {supports.reading}: {supports.description}"]
    lines += [f"plate {plate.a / MM:g} x {plate.b / MM:g} mm, nu = {plate.nu:g}, edges "
             f"{plate.edges} (x=0, x=a, y=0, y=b), {len(plate.points)} point support(s), "
             f"method {res['method']}"]
    if dim is not None:
        ld = dim["load"]
        lines.append(f"  load q = {ld['q_N_per_mm2']:.5g} N/mm^2 = {ld['q_kPa']:.5g} kPa, "
                     f"q a = {ld['qa_N_per_mm']:.5g} N/mm, total {ld['total_N']:.5g} N")
    lines += [_line(key, res, dim) for key in _LABELS]
    mid = f"  edge-midpoint shear Q/(q a)  {res['edge_mid_shear']:.5g}"
    if dim is not None:
        mid += (f"  = {dim['edge_mid_shear_N_per_mm']:.5g} N/mm, "
                f"tau = {dim['tau_edge_mid_shear_kPa']:.5g} kPa")
    lines.append(mid)
    far = f"  shear at >= {res['Q_far_radius_mm']:g} mm from corners and supports Q/(q a)  {res['Q_far']:.5g}"
    if dim is not None:
        far += f"  = {res['Q_far'] * dim['load']['qa_N_per_mm']:.5g} N/mm"
    lines.append(far)
    if res["point_reactions"]:
        lines.append("  point reactions R/(q a^2)   "
                     + " ".join(f"{r:.5g}" for r in res["point_reactions"]))
    lines.append(f"  sum of reactions / (q a b)   {res['equilibrium']:.6f}")
    return lines


def _grasp_plate(args, q_of):
    """(Plate, Supports) from --grasp: chip and supports from the grasp file."""
    given = [o for o, v in (("--size", args.size), ("--thickness", args.thickness),
                            ("--edges", args.edges), ("--points", args.points)) if v is not None]
    if given:
        raise InputError(f"{', '.join(given)} cannot be combined with --grasp: the grasp file's "
                         "[chip] and contacts define the plate", field="--grasp")
    path = resolve_grasp_path(args.grasp, field="--grasp")
    guard_outputs({}, {"--grasp": path})          # stdout may not be redirected onto it
    cfg = load_grasp(path)
    from ..plate.grasps import plate_for_grasp, supports_for_grasp   # once the file is read

    supports = supports_for_grasp(cfg, args.reading)
    q = q_of(cfg.chip.size_x, cfg.chip.size_y)
    plate = plate_for_grasp(cfg, args.reading, nu=float(args.nu), q=1.0 if q is None else q)
    return plate, supports, q


def _plain_plate(args, q_of):
    if args.reading != "points":
        raise InputError("--reading needs --grasp", field="--reading")
    size = args.size if args.size is not None else (5.0, 5.0)
    a, b = (float(v) * MM for v in size)
    if not (a > 0 and b > 0):
        raise InputError(f"--size must be two positive lengths (mm), got {size}",
                         field="--size")
    q = q_of(a, b)
    from ..plate import Plate                  # the solvers, once the options are checked

    plate = Plate(a=a, b=b, t=float(0.5 if args.thickness is None else args.thickness) * MM,
                  nu=float(args.nu), edges=str("SSSS" if args.edges is None else args.edges),
                  points=_points(args.points, a, b), q=1.0 if q is None else q)
    return plate, None, q


def _robust_args(args):
    """(Uncertainty or None, samples, seed) of --uncertainty/--samples/--seed, checked before
    any solve."""
    if args.uncertainty is None:
        given = [o for o, v in (("--samples", args.samples), ("--seed", args.seed)) if v is not None]
        if given:
            raise InputError(f"{', '.join(given)} needs --uncertainty", field=given[0])
        return None, 0, 0
    if args.grasp is None:
        raise InputError("--uncertainty needs --grasp: the supports move with a grasp file's "
                         "contacts", field="--uncertainty")
    samples = option_int(args.samples if args.samples is not None
                         else str(limits.PLATE_DEFAULT_ROBUST_SAMPLES),
                         "--samples", 1, limits.PLATE_MAX_ROBUST_SAMPLES, "a sample count")
    seed = option_int(args.seed if args.seed is not None else "0", "--seed", 0, 2 ** 63 - 1,
                      "a seed")
    from ..uncertainty import load_uncertainty, resolve_uncertainty_path

    unc = load_uncertainty(resolve_uncertainty_path(args.uncertainty, field="--uncertainty"))
    return unc, samples, seed


def _robust_text(r: dict) -> list[str]:
    u = r["uncertainty"]
    lines = [f"  under {u['name']} ({u['file']}), {r['samples']} samples, seed {u['seed']}: "
             f"{r['note']}",
             f"  Q_far/(q a): nominal {r['nominal']:.5g}, mean {r['mean']:.5g}, median "
             f"{r['median']:.5g}, p05 {r['p05']:.5g}, p95 {r['p95']:.5g} (the bad tail; "
             f"{100 * r['ci_level']:g}% CI {r['p95_ci'][0]:.5g}–{r['p95_ci'][1]:.5g}), "
             f"max {r['max']:.5g}"]
    if "p95_N_per_mm" in r:
        lines.append(f"  in N/mm: nominal {r['nominal_N_per_mm']:.5g}, p95 {r['p95_N_per_mm']:.5g}, "
                     f"max {r['max_N_per_mm']:.5g}")
    lines.append(f"  failed {r['failed']}, near-singular {r['near_singular']} (a support "
                 f"carrying > {r['near_singular_reaction']:g} x the load; kept)")
    return lines


def run(args) -> int:
    """``gam plate``: solve one plate and print its maxima; exit status."""
    _check_args(args)
    unc, samples, seed = _robust_args(args)

    def q_of(a, b):
        return _load(args, a, b)

    build = _grasp_plate if args.grasp is not None else _plain_plate
    plate, supports, q = build(args, q_of)
    from ..plate import dimensional, plate_maxima    # the solvers, once the input is checked

    res = plate_maxima(plate, method=args.method, mesh=args.mesh)
    dim = None if q is None else dimensional(res, plate)
    robust = None
    if unc is not None:
        from ..plate import robust as prb

        cfg = load_grasp(resolve_grasp_path(args.grasp, field="--grasp"))
        r = prb.robust_shear(cfg, unc, samples, seed, reading=args.reading, mesh=args.mesh,
                             nu=float(args.nu))
        qa = None if q is None else q * plate.a * 1e-3          # N/mm, as dimensional's
        robust = {**r.to_dict(qa),
                  "uncertainty": {"file": unc.path, "name": unc.name, "samples": samples,
                                  "seed": seed}}
    if args.json:
        out = res if dim is None else {**res, "dimensional": dim}
        if supports is not None:
            out = {**out, "supports": supports.to_dict()}
        if robust is not None:
            out = {**out, "robust": robust}
        print(to_json(out))
        return 0
    print("\n".join(_text(plate, res, dim, supports)))
    if robust is not None:
        print("\n".join(_robust_text(robust)))
    return 0
