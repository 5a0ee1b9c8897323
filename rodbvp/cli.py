"""Command line: ``rodbvp helix`` (closed forms of a twisted helix, checked by the compiled
equations) and ``rodbvp run CONFIG.toml`` (a scripted continuation run)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

import numpy as np

#: Mesh points of the fine grid on which ``rodbvp helix`` evaluates the residual.
HELIX_RESIDUAL_POINTS = 2001


def helix_report(alpha: float, rho: float, chi3: float, s3: float, c3: float = 0.0) -> dict:
    """Closed-form helix quantities and the residual of the compiled equations on it."""
    from rodbvp.equations.system import RodEquations
    from rodbvp.exact.helix import Helix

    helix = Helix(alpha=alpha, radius=rho, chi3=chi3, s3=s3, c3=c3)
    length = helix.default_length
    s = np.linspace(-length / 2, length / 2, HELIX_RESIDUAL_POINTS)
    equations = RodEquations(helix.energy_model())
    y = helix.state(s)
    dyds = helix.state_derivative(s)
    residuals = equations.residuals(y, dyds, helix.tension)
    worst = max(float(np.abs(residuals[k]).max()) for k in ("E1", "E2", "torque_constraint"))
    # E_I carries three powers of curvature; scale by the largest rate in the problem.
    scale = max(helix.curvature, abs(helix.kappa3), abs(helix.q), 1.0 / rho) ** 3
    report = helix.summary()
    report["residual"] = worst
    report["residual_relative"] = worst / scale
    return report


def _cmd_helix(args: argparse.Namespace) -> int:
    from rodbvp.exact.helix import HelixGeometryError

    try:
        report = helix_report(args.alpha, args.rho, args.chi3, args.s3, args.c3)
    except (HelixGeometryError, ValueError) as error:
        print(f"rodbvp helix: {error}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        width = max(len(k) for k in report)
        for key, value in report.items():
            print(f"{key:<{width}}  {value:.12g}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from rodbvp.runs.runner import ConfigError, run_config

    try:
        run_config(args.config, out=args.out, progress=not args.quiet)
    except ConfigError as error:
        print(f"rodbvp run: {error}", file=sys.stderr)
        return 2
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rodbvp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    helix = sub.add_parser("helix", help="loads, energy and residual of a twisted circular helix")
    helix.add_argument("--alpha", type=float, required=True, help="tilt angle (0 line, pi/2 circle)")
    helix.add_argument("--rho", type=float, default=1.0, help="radius rho0 (default 1)")
    helix.add_argument("--chi3", type=float, default=2.0 / 3.0, help="twist/bend stiffness ratio")
    helix.add_argument("--s3", type=float, required=True, help="scaled axial intrinsic torque s3")
    helix.add_argument("--c3", type=float, default=0.0, help="spontaneous twist (default 0)")
    helix.add_argument("--json", action="store_true", help="print one JSON object")
    helix.set_defaults(handler=_cmd_helix)

    run = sub.add_parser("run", help="run a scripted continuation from a TOML config")
    run.add_argument("config", help="path of the TOML config")
    run.add_argument("--out", default=None, help="output folder (default: from the config)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(handler=_cmd_run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
