"""``gam plate``: Kirchhoff plate under uniform load, any edges and point supports (§3.4–3.5).

    gam plate --size A B --nu NU --edges XXXX [--points corners | x:y,x:y,...]
              [--method auto|series|fem] [--mesh N] [--thickness T] [--json]

Sizes, thickness and point coordinates are in millimetres, points measured from the corner
(x, y) = (0, 0); edges are four letters S/C/F for x = 0, x = a, y = 0, y = b. Results are
dimensionless (a = the side along x): w D/(q a⁴), M/(q a²), Q/(q a), V/(q a), R/(q a²), maxima
of absolute values over the plate. A quantity that grows without bound under mesh refinement
(next to a point support, at a clamped–free corner) is null and listed under "singular".
"""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..io import to_json

from ..facts import MM


def _points(text: str | None, a: float, b: float) -> tuple:
    if text is None or text.strip() == "":
        return ()
    if text.strip().lower() == "corners":
        return ((0.0, 0.0), (a, 0.0), (0.0, b), (a, b))
    pts = []
    for item in text.split(","):
        parts = item.split(":")
        if len(parts) != 2:
            raise InputError(f"point {item!r} is not x:y (mm), e.g. --points 0:0,5:0,2.5:5",
                             field="--points")
        try:
            x, y = float(parts[0]) * MM, float(parts[1]) * MM
        except ValueError:
            raise InputError(f"point {item!r}: coordinates must be numbers (mm)",
                             field="--points") from None
        pts.append((x, y))
    return tuple(pts)


def register(sub) -> None:
    p = sub.add_parser(
        "plate", help="Kirchhoff plate: deflection, moments, shear forces, reactions",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--size", nargs=2, type=float, metavar=("A", "B"), default=(5.0, 5.0),
                   help="side lengths along x and y (mm); default 5 5, the thesis chip")
    p.add_argument("--thickness", type=float, default=0.5, metavar="T",
                   help="thickness (mm), for the shear stress; default 0.5")
    p.add_argument("--nu", type=float, default=0.3, help="Poisson's ratio; default 0.3")
    p.add_argument("--edges", default="SSSS",
                   help="S/C/F for the edges x=0, x=a, y=0, y=b; default SSSS")
    p.add_argument("--points", default=None,
                   help="point supports: 'corners' or x:y,x:y,... in mm from the corner (0,0)")
    p.add_argument("--method", default="auto", choices=("auto", "series", "fem"),
                   help="auto: Lévy series when two opposite edges are simply supported and "
                   "there are no points, else finite elements")
    p.add_argument("--mesh", type=int, default=16,
                   help="finite-element mesh density (cells per side); default 16")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..plate import Plate, analyse

    a, b = (float(v) * MM for v in args.size)
    if not (a > 0 and b > 0):
        raise InputError(f"--size must be two positive lengths (mm), got {args.size}",
                         field="--size")
    plate = Plate(a=a, b=b, t=float(args.thickness) * MM, nu=float(args.nu),
                  edges=str(args.edges), points=_points(args.points, a, b), q=1.0)
    res = analyse(plate, method=args.method, mesh=args.mesh)
    if args.json:
        print(to_json(res))
        return 0
    print(f"plate {a / MM:g} x {b / MM:g} mm, nu = {plate.nu:g}, edges {plate.edges} "
          f"(x=0, x=a, y=0, y=b), {len(plate.points)} point support(s), method {res['method']}")
    labels = {"w_max": "w D/(q a^4)", "Mx_max": "Mx/(q a^2)", "My_max": "My/(q a^2)",
              "Qx_max": "Qx/(q a)", "Qy_max": "Qy/(q a)", "Vx_max": "Vx/(q a)",
              "Vy_max": "Vy/(q a)", "corner_reaction": "R_corner/(q a^2)"}
    for key, label in labels.items():
        v = res[key]
        if v is None:
            far = res["far"][key]
            print(f"  max |{label:<17}| singular (max ~ h^-{res['rates'][key]:.2f}); "
                  f"{far:.5g} at >= {res['far_radius_mm']:g} mm from the singular point(s)")
        else:
            print(f"  max |{label:<17}| {v:.5g}")
    print(f"  edge-midpoint shear Q/(q a)  {res['edge_mid_shear']:.5g}")
    if res["point_reactions"]:
        print("  point reactions R/(q a^2)   " +
              " ".join(f"{r:.5g}" for r in res["point_reactions"]))
    print(f"  sum of reactions / (q a b)   {res['equilibrium']:.6f}")
    return 0
