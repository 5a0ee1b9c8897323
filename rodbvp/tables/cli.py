"""``rodbvp table``: the critical-twist table as CSV, with a Markdown rendering beside it.

    rodbvp table --families I,II,III,clamped,pinned --modes 1,2,3 \\
        --alphas pi/64,pi/8,pi/4,3pi/8,pi/2 --chi3 0.6666666666666666 --out table.csv

Tilts are numbers (radians) or multiples of pi written ``pi/8``, ``3pi/8``, ``3*pi/8``.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import numpy as np

from rodbvp.tables.families import FAMILY_PROBLEM, SUPPORTS

#: A tilt written as a multiple of pi: "pi", "pi/8", "3pi/8", "3*pi/8".
_PI_MULTIPLE = re.compile(r"^\s*(\d+(?:\.\d*)?)?\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")


class TableArgumentError(ValueError):
    """A command-line value ``rodbvp table`` cannot use; the message names it."""


def parse_alpha(text: str) -> float:
    """A tilt from the command line: a number of radians or a multiple of pi."""
    match = _PI_MULTIPLE.match(text)
    if match:
        numerator = float(match.group(1) or 1.0)
        denominator = float(match.group(2) or 1.0)
        value = numerator * np.pi / denominator
    else:
        try:
            value = float(text)
        except ValueError:
            raise TableArgumentError(f"--alphas: {text!r} is neither a number nor a multiple of pi such as "
                                     "pi/8 or 3pi/8") from None
    if not (np.isfinite(value) and 0.0 < value <= np.pi / 2):
        raise TableArgumentError(f"--alphas: {text!r} = {value:.6g} lies outside (0, pi/2] (0 is the straight line, "
                                 "which carries no force; pi/2 the circle)")
    return value


def _list(text: str, name: str) -> list[str]:
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise TableArgumentError(f"--{name}: give at least one value, comma-separated")
    return items


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``rodbvp table``."""
    parser.add_argument("--model", default="isotropic", choices=("isotropic", "anisotropic"),
                        help="energy model (isotropic Kirchhoff rods; anisotropic: see --chi2)")
    parser.add_argument("--families", default="I,II,III,clamped,pinned",
                        help="comma-separated: I, II, III (the paper's families), clamped, pinned (supports)")
    parser.add_argument("--modes", default="1,2,3", help="comma-separated mode numbers n >= 1")
    parser.add_argument("--alphas", default="pi/64,pi/8,pi/4,3pi/8,pi/2",
                        help="comma-separated tilts in (0, pi/2]: radians or pi/8, 3pi/8, ...")
    parser.add_argument("--chi3", type=float, default=2.0 / 3.0, help="twist-to-bending stiffness k3/k")
    parser.add_argument("--rho", type=float, default=1.0, help="helix radius rho0 (L = 2 pi rho0)")
    parser.add_argument("--chi2", type=float, default=None, help="anisotropic model: k2/k1")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    parser.add_argument("--out", required=True, help="the CSV to write (a .md rendering goes beside it)")


def _parse(args: argparse.Namespace) -> dict:
    names = _list(args.families, "families")
    unknown = [n for n in names if n not in FAMILY_PROBLEM and n not in SUPPORTS]
    if unknown:
        raise TableArgumentError(f"--families: unknown {unknown}; choose from {sorted(FAMILY_PROBLEM)} and "
                                 f"{list(SUPPORTS)}")
    try:
        modes = [int(m) for m in _list(args.modes, "modes")]
    except ValueError:
        raise TableArgumentError(f"--modes: {args.modes!r} is not a list of whole numbers") from None
    if any(m < 1 for m in modes):
        raise TableArgumentError(f"--modes: mode numbers start at 1, got {modes}")
    for name, value in (("chi3", args.chi3), ("rho", args.rho)):
        if not (np.isfinite(value) and value > 0):
            raise TableArgumentError(f"--{name}: must be positive and finite, got {value}")
    if args.model == "anisotropic":
        raise TableArgumentError("--model anisotropic: the anisotropic rows need the continuation in chi2 away "
                                 "from the isotropic helix, which this version does not tabulate yet; the paper's "
                                 "anisotropic predictions are rodbvp.exact.predictions.anisotropic_critical_twist")
    if args.chi2 is not None:
        raise TableArgumentError("--chi2 belongs to --model anisotropic")
    if args.jobs is not None and args.jobs < 1:
        raise TableArgumentError(f"--jobs: at least 1, got {args.jobs}")
    out = Path(args.out)
    if out.exists() and out.is_dir():
        raise TableArgumentError(f"--out: {out} is a folder; give the path of a CSV file")
    return dict(families=[n for n in names if n in FAMILY_PROBLEM], supports=[n for n in names if n in SUPPORTS],
                modes=modes, alphas=[parse_alpha(a) for a in _list(args.alphas, "alphas")], chi3=args.chi3,
                radius=args.rho, out=out)


def run(args: argparse.Namespace) -> int:
    """Compute and write the table; 2 with a message for a bad argument."""
    try:
        options = _parse(args)
    except TableArgumentError as error:
        print(f"rodbvp table: {error}", file=sys.stderr)
        return 2
    from rodbvp.runs.precompile import precompile_kernels
    from rodbvp.tables.critical_twists import critical_twist_table, to_markdown
    from rodbvp.workers import process_pool

    out = options.pop("out")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.touch()
    except OSError as error:
        print(f"rodbvp table: --out: cannot write {out}: {error}", file=sys.stderr)
        return 2
    started = time.perf_counter()
    precompile_kernels(announce=sys.stderr)  # the pool's workers then load the kernels, not each compile them
    with process_pool(args.jobs) as executor:
        table = critical_twist_table(executor=executor, **options)
    table.to_csv(out, index=False, lineterminator="\n")
    markdown = out.with_suffix(".md")
    markdown.write_text(to_markdown(table))
    print(f"rodbvp table: {len(table)} rows in {time.perf_counter() - started:.1f} s -> {out}, {markdown}")
    return 0
