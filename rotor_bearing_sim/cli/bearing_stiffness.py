"""``bearing_stiffness``: the displacement of one bearing carrying a given load, with its
stiffness K^b, ball loads and contact angles there (Section 3.1, Eqs 25-31, Appendix A).

"Carrying a load L" means the displacement q^b at which the elastic load on the outer ring
F^b(q^b) equals L (docs/conventions.md): L is the total, any preload reaction included.
"""
from __future__ import annotations

import argparse
import math
from typing import Sequence

import numpy as np

from ..config import DOF_NAMES, LOAD_NAMES, global_spec
from ..model import Bearing, bearing_displacement
from .common import UsageError, config_from_args, finite_float, parser, print_json, run
from .spindle_modes import MATRIX_UNITS, format_matrix, format_vector

PROG = "bearing_stiffness"


def build_parser() -> argparse.ArgumentParser:
    p = parser(PROG, "Solve the displacement at which one bearing's elastic load equals the "
                     "given load, and print it with K^b, ball loads and contact angles.")
    p.add_argument("--bearing", metavar="NAME",
                   help="bearing to analyse (default: the first of bearings.names)")
    p.add_argument("--load", type=finite_float, nargs=5, metavar=("FX", "FY", "FZ", "MX", "MY"),
                   required=True, help="load on the outer ring, bearing frame (N, N, N, N·m, "
                                       "N·m), preload reaction included")
    p.add_argument("--cage-angle-deg", type=finite_float, default=0.0, metavar="A",
                   help="cage angle ψc, the angle of ball 1 from X_s (deg; default 0)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    return p


def analyse(bearing: Bearing, load: Sequence[float], cage_angle_deg: float,
            max_deformation: float) -> dict:
    """Everything the CLI reports, as a JSON-ready dict (SI units, angles in degrees where the
    key says ``_deg``). Raises EquilibriumError if the bearing cannot carry the load."""
    psi = math.radians(cage_angle_deg)
    qb = bearing_displacement(bearing, load, psi, max_deformation)
    _, k, d, _ = bearing.evaluate(qb, None, psi)
    balls = bearing.ball_states(qb, psi)
    return {
        "bearing": bearing.name,
        "load": np.asarray(load, dtype=float),
        "cage_angle_deg": cage_angle_deg,
        "displacement": qb,
        "stiffness_matrix": k,
        "damping_matrix": d,
        "ball_angles_deg": np.degrees(balls["angle"]),
        "ball_loads": balls["load"],
        "ball_deformations": balls["deformation"],
        "contact_angles_deg": np.degrees(balls["contact_angle"]),
        "hertz_constant": bearing.hertz_constant,
        "free_contact_angle_deg": math.degrees(bearing.free_contact_angle),
        "preload_contact_angle_deg": math.degrees(bearing.preload_contact_angle),
    }


def render(result: dict, config_name: str) -> str:
    lines = [f"bearing '{result['bearing']}' of {config_name}",
             f"K-bar {result['hertz_constant']:.4e} N/m^1.5, free contact angle "
             f"{result['free_contact_angle_deg']:.3f} deg, preload contact angle "
             f"{result['preload_contact_angle_deg']:.3f} deg",
             "load: " + format_vector(result["load"], LOAD_NAMES, ("N", "N", "N", "N·m", "N·m"))
             + f"  at cage angle {result['cage_angle_deg']:g} deg",
             "displacement q^b: " + format_vector(result["displacement"], DOF_NAMES,
                                                  ("m", "m", "m", "rad", "rad")),
             f"stiffness matrix K^b ({MATRIX_UNITS}):",
             format_matrix(result["stiffness_matrix"]),
             "balls:",
             f"  {'ball':>4}{'angle_deg':>12}{'load_N':>12}{'contact_angle_deg':>19}"
             f"{'deformation_m':>15}"]
    for j, (psi, p, alpha, delta) in enumerate(zip(
            result["ball_angles_deg"], result["ball_loads"], result["contact_angles_deg"],
            result["ball_deformations"])):
        lines.append(f"  {j + 1:>4}{psi:12.2f}{p:12.3f}{alpha:19.3f}{delta:15.4e}")
    return "\n".join(lines)


MAX_LOAD = global_spec("rotor.static_force").high  # N, N·m: the schema's bound on loads


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    if args.config is None:
        raise UsageError("the following arguments are required: --config")
    cfg = config_from_args(args)
    names = [b.name for b in cfg.bearings]
    name = names[0] if args.bearing is None else args.bearing
    if name not in names:
        raise UsageError(f"argument --bearing: no bearing named {name!r} (bearings.names is "
                         f"{names})")
    if max(abs(v) for v in args.load) > MAX_LOAD:
        raise UsageError(f"argument --load {' '.join(f'{v:g}' for v in args.load)}: each "
                         f"component must be within ±{MAX_LOAD:g} (N, N·m)")
    bearing = Bearing(cfg.bearing(name), cfg.model)
    result = analyse(bearing, args.load, args.cage_angle_deg,
                     cfg.simulation.max_ball_deformation)
    if args.json:
        print_json(result)
    else:
        print(render(result, args.config))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return run(PROG, lambda: _main(argv))


if __name__ == "__main__":
    raise SystemExit(main())
