"""Command line of rodbvp.

* ``rodbvp run CONFIG.toml --out DIR`` -- a scripted continuation run (docs/CONFIG.md);
* ``rodbvp sweep SWEEP.toml --out DIR`` -- independent runs over a grid, on a process pool;
* ``rodbvp kinds`` -- the problem kinds, their keys and continuation parameters;
* ``rodbvp reference`` -- the config reference (the text of docs/CONFIG.md);
* ``rodbvp plots`` -- regenerate the figures of the top-level plots/ folder;
* ``rodbvp helix`` -- closed forms of a twisted helix, checked by the compiled equations;
* ``rodbvp table`` -- critical-twist tables (rodbvp.tables).

Exit status: 0 done, 1 a run that failed on the way (what it computed is kept), 2 a config,
an option or an output folder that cannot be used (nothing computed), 130 interrupted.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from rodbvp.runs.figures import FigureWorker

#: Mesh points of the fine grid on which ``rodbvp helix`` evaluates the residual.
HELIX_RESIDUAL_POINTS = 2001
#: Where the config schema is described.
REFERENCE = "docs/CONFIG.md (or `rodbvp reference`; `rodbvp kinds` lists the problem kinds)"
#: The files ``rodbvp run`` names after its summary, those of them that the folder holds
#: (shapes.png is drawn for problems with a centreline, points.parquet written where pyarrow is).
RUN_OUTPUTS = ("summary.md", "points.csv", "special_points.csv", "bifurcation.png", "shapes.png", "points.parquet")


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


def _finite(text: str) -> float:
    """argparse type: a finite number (nan and inf are refused with exit status 2)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _cmd_helix(args: argparse.Namespace) -> int:
    from rodbvp.exact.helix import HelixGeometryError

    given = f"alpha = {args.alpha:g}, rho = {args.rho:g}, chi3 = {args.chi3:g}, s3 = {args.s3:g}, c3 = {args.c3:g}"
    try:
        with np.errstate(over="raise", invalid="raise"):
            report = helix_report(args.alpha, args.rho, args.chi3, args.s3, args.c3)
    except (HelixGeometryError, ValueError) as error:
        print(f"rodbvp helix: {error}", file=sys.stderr)
        return 2
    except (OverflowError, FloatingPointError):
        report = None
    if report is None or not all(math.isfinite(v) for v in report.values()):
        print(f"rodbvp helix: the helix's loads overflow double precision for {given}; keep |s3|, |c3| and "
              "1/rho well below 1e150", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        width = max(len(k) for k in report)
        for key, value in report.items():
            print(f"{key:<{width}}  {value:.12g}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from rodbvp.runs.figures import FigureWorker

    figures = FigureWorker.start()  # first: it imports matplotlib while the run imports its own
    try:
        return _run(args, figures)
    finally:
        if figures is not None:
            figures.close()


def _run(args: argparse.Namespace, figures: FigureWorker | None) -> int:
    from rodbvp.runs.runner import ConfigError, RunError, RunInterrupted, run_config

    try:
        folder = run_config(args.config, out=args.out, progress=not args.quiet, resume=args.resume,
                            overwrite=args.overwrite, precompile=True, figures=figures)
    except ConfigError as error:
        print(f"rodbvp run: {error}", file=sys.stderr)
        return 2
    except RunError as error:
        print(f"rodbvp run: {error}", file=sys.stderr)
        return 1
    except RunInterrupted as interrupted:
        print(f"rodbvp run: {interrupted.message}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("rodbvp run: interrupted before anything was computed", file=sys.stderr)
        return 130
    if not args.quiet:
        summary = folder / "summary.txt"
        if summary.exists():
            print(summary.read_text(), end="")
        written = [name for name in RUN_OUTPUTS if (folder / name).exists()]
        print(f"output folder: {folder}  ({', '.join(written)})")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from rodbvp.runs.schema import ConfigError
    from rodbvp.runs.sweeps import sweep_config

    try:
        result = sweep_config(args.config, out=args.out, max_workers=args.workers, progress=not args.quiet,
                              overwrite=args.overwrite)
    except ConfigError as error:
        print(f"rodbvp sweep: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rodbvp sweep: interrupted; the runs that finished are kept in their folders", file=sys.stderr)
        return 130
    if not args.quiet:
        print(result.report())
    return 1 if result.failures else 0


def _cmd_kinds(args: argparse.Namespace) -> int:
    from rodbvp.runs.problems import KINDS, kinds_listing

    if args.kind is not None and args.kind not in KINDS:
        print(f"rodbvp kinds: no kind {args.kind!r}; the kinds: {', '.join(KINDS)}", file=sys.stderr)
        return 2
    print(kinds_listing(args.kind))
    return 0


def _cmd_reference(args: argparse.Namespace) -> int:
    from rodbvp.runs.schema import reference_markdown

    print(reference_markdown(), end="")
    return 0


def _cmd_plots(args: argparse.Namespace) -> int:
    from rodbvp.plots.paper import regenerate
    from rodbvp.runs.precompile import precompile_kernels
    from rodbvp.runs.runner import ConfigError, RunError

    try:
        precompile_kernels(announce=None if args.quiet else sys.stderr)
        written = regenerate(out=args.out, runs=args.runs, workers=args.workers, quiet=args.quiet)
    except (ConfigError, RunError) as error:
        print(f"rodbvp plots: {error}", file=sys.stderr)
        return 2 if isinstance(error, ConfigError) else 1
    if not args.quiet:
        for path in written:
            print(path)
    return 0


def _cmd_table(args: argparse.Namespace) -> int:
    tables = _tables_cli()
    if tables is None:
        print("rodbvp table: not available in this version (rodbvp.tables.cli is missing)", file=sys.stderr)
        return 2
    return tables.run(args)


def _tables_cli():
    """rodbvp.tables.cli, or None where it does not exist yet."""
    try:
        from rodbvp.tables import cli as tables_cli
    except ImportError:
        return None
    if not (hasattr(tables_cli, "add_arguments") and hasattr(tables_cli, "run")):
        return None
    return tables_cli


def build_parser(table_arguments: bool = True) -> argparse.ArgumentParser:
    """The parser; ``table_arguments`` adds the options of ``rodbvp table`` (importing
    rodbvp.tables, so only when that command is asked for)."""
    parser = argparse.ArgumentParser(prog="rodbvp", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a scripted continuation from a TOML config",
                         description="Run a scripted continuation from a TOML config: branch 1, then the switches "
                                     "at its branch points; progress on stderr, the summary and the output folder "
                                     f"on stdout at the end.  The config schema: {REFERENCE}.",
                         epilog="Exit status: 0 done, 1 the run failed on the way (what it computed is kept), "
                                "2 a config or folder that cannot be used (nothing computed), 130 interrupted "
                                "(resume with --resume).")
    run.add_argument("config", help="path of the TOML config")
    run.add_argument("--out", default=None, help="output folder (default: [run] output, else runs/NAME)")
    mode = run.add_mutually_exclusive_group()
    mode.add_argument("--resume", action="store_true",
                      help="continue the run in --out: its unfinished branch, then every pending switch")
    mode.add_argument("--overwrite", action="store_true", help="discard the run in --out and start again")
    run.add_argument("--quiet", action="store_true", help="print nothing (no progress, no summary)")
    run.set_defaults(handler=_cmd_run)

    sweep = sub.add_parser("sweep", help="independent runs over a grid of config values, on a process pool",
                           description="Run every combination of the lists in a sweep config's [sweep] tables "
                                       f"as an independent run, on a local process pool.  Schema: {REFERENCE}.")
    sweep.add_argument("config", help="path of the sweep config (a run config plus [sweep.*] tables)")
    sweep.add_argument("--out", default=None, help="output folder (default: [run] output, else runs/NAME)")
    sweep.add_argument("--workers", type=int, default=None, help="processes (default: the CPU count)")
    sweep.add_argument("--overwrite", action="store_true", help="discard the runs in --out and start again")
    sweep.add_argument("--quiet", action="store_true", help="print nothing")
    sweep.set_defaults(handler=_cmd_sweep)

    kinds = sub.add_parser("kinds", help="the problem kinds a config can name, their keys and parameters")
    kinds.add_argument("kind", nargs="?", default=None, help="one kind only")
    kinds.set_defaults(handler=_cmd_kinds)

    reference = sub.add_parser("reference", help="print the config reference (docs/CONFIG.md)")
    reference.set_defaults(handler=_cmd_reference)

    plots = sub.add_parser("plots", help="regenerate the paper-style figures of plots/",
                           description="Run the shipped configs and a small helix sweep (cached in --runs), then "
                                       "draw every figure of the top-level plots/ folder.")
    plots.add_argument("--out", default="plots", help="figure folder (default plots/)")
    plots.add_argument("--runs", default="runs/plots", help="where the runs behind the figures go (reused)")
    plots.add_argument("--workers", type=int, default=1, help="processes for the helix sweep (default 1)")
    plots.add_argument("--quiet", action="store_true", help="print nothing")
    plots.set_defaults(handler=_cmd_plots)

    helix = sub.add_parser("helix", help="loads, energy and residual of a twisted circular helix")
    helix.add_argument("--alpha", type=_finite, required=True, help="tilt angle (0 line, pi/2 circle)")
    helix.add_argument("--rho", type=_finite, default=1.0, help="radius rho0 (default 1)")
    helix.add_argument("--chi3", type=_finite, default=2.0 / 3.0, help="twist/bend stiffness ratio")
    helix.add_argument("--s3", type=_finite, required=True, help="scaled axial intrinsic torque s3")
    helix.add_argument("--c3", type=_finite, default=0.0, help="spontaneous twist (default 0)")
    helix.add_argument("--json", action="store_true", help="print one JSON object")
    helix.set_defaults(handler=_cmd_helix)

    table = sub.add_parser("table", help="critical-twist tables per family, mode and tilt")
    tables_cli = _tables_cli() if table_arguments else None
    if tables_cli is not None:
        tables_cli.add_arguments(table)
    table.set_defaults(handler=_cmd_table)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(table_arguments=argv[:1] == ["table"]).parse_args(argv)
    try:
        return args.handler(args)
    except BrokenPipeError:  # e.g. `rodbvp kinds | head`
        sys.stderr.close()
        return 0


def console() -> None:
    """The ``rodbvp`` console script: :func:`main`, then the interpreter's exit with the cyclic
    garbage collector's objects frozen (``gc.freeze``).  Tearing the modules down otherwise runs
    the collector over the millions of objects that NumPy, SciPy, Numba, pandas and matplotlib
    leave, pass after pass: 0.55-0.70 s of exit after a warm ``rodbvp run`` here, 0.08 s
    frozen.  Everything is still freed and every exit handler runs; only cycles are left to the
    process's end.  (Not in :func:`main`, which tests call in-process.)"""
    status = main()
    gc.freeze()
    sys.exit(status)


if __name__ == "__main__":
    console()
