"""``spindle_demo``: the main job of ``make demo`` on the embedded default configuration.

For now this is the modal analysis of the spindle (the ``spindle_modes`` report at 0 rpm and at
the configured speed, about the static equilibrium under gravity). ``--duration`` and ``--out``
are accepted for the running twin that replaces it and are ignored until then.
"""
from __future__ import annotations

import sys
from typing import Sequence

from ..model import EquilibriumError
from .common import config_from_args, finite_float, parser, run
from .spindle_modes import DEFAULT_CONFIG_NAME, analyse, render

PROG = "spindle_demo"


def build_parser():
    p = parser(PROG, "Demo on the default spindle: its natural frequencies at 0 rpm and at the "
                     "configured speed, about the static equilibrium under gravity.")
    p.add_argument("--duration", type=finite_float, metavar="S",
                   help="simulated seconds of the running twin (ignored for now)")
    p.add_argument("--out", metavar="DIR", help="output directory (ignored for now)")
    return p


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    cfg = config_from_args(args)
    if args.duration is not None or args.out is not None:
        print(f"{PROG}: note: --duration and --out are ignored until the running twin exists; "
              "showing the modal analysis", file=sys.stderr)
    speeds = sorted({0.0, cfg.speed_rpm})
    result = analyse(cfg, speeds, cfg.model.coupling, "equilibrium")
    print(render(result, args.config or DEFAULT_CONFIG_NAME))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return run(PROG, lambda: _main(argv), errors=(EquilibriumError,))


if __name__ == "__main__":
    raise SystemExit(main())
