"""Regenerate the anisotropic convergence table and twist survey of docs/ANISOTROPIC.md.

Anisotropic rods, chi2 = k2/k1 = 1 + eps (``Sec:Anisorods``), the force-axis helix problems of
:mod:`rodbvp.problems.anisotropic_helix` about the helix of tilt alpha = pi/4, rho0 = 1,
L = 2 pi rho0, chi3 = 2/3.  Each located value is found the same way: at a twist ``start`` where
the isotropic problem is regular, continue in chi2 from 1 to 1 + eps (the isotropic helix is the
start; chi2 has an exact Jacobian column), then continue in s3 = s3(-L/2) at fixed chi2 towards
the isotropic critical twist it should converge to, and stop at the first special point of the
expected type (the continuation locates BPs as roots of det A, LPs as roots of the tangent's
s3 component; ``rodbvp.continuation``).

Usage::

    python docs/derivations/anisotropic_table.py            # the convergence table (~6 min, 1 core)
    python docs/derivations/anisotropic_table.py --quick    # eps = 0.2 and 0.05 only
    python docs/derivations/anisotropic_table.py --survey   # special points in s3 at chi2 = 1.05, 1.2, 2
    python docs/derivations/anisotropic_table.py --chi2     # continuations in chi2 at fixed twists
    ... --json results.json                                 # also write what was located

The measured order of a located value x(eps) is the least-squares slope of log|x(eps) - x(0)|
against log eps over the table's eps, x(0) its isotropic limit (computed, not assumed: the
isotropic critical twist of :func:`rodbvp.exact.predictions.critical_twist`, or the twist
q rho0 = m where the phase condition Delta kappa2 = 0 is no gauge); the pairwise orders
log(d_i / d_{i+1}) / log(eps_i / eps_{i+1}) are printed too.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass

import numpy as np

from rodbvp.continuation import Continuation, ContinuationSettings
from rodbvp.exact.helix import Helix
from rodbvp.exact.predictions import anisotropic_critical_twist, critical_twist
from rodbvp.problems.anisotropic_helix import (
    anisotropic_force_axis_problem,
    phase_degenerate_twist,
    switch_on_anisotropy,
)

ALPHA = np.pi / 4
CHI3 = 2.0 / 3.0
RADIUS = 1.0
#: The eps of the convergence table (the issue's), and those of --quick.
EPSILONS = (0.2, 0.05, 0.01, 0.002)
QUICK_EPSILONS = (0.2, 0.05)
#: The chi2 of the twist survey (the issue's).
SURVEY_CHI2 = (1.05, 1.2, 2.0)
#: solve_bvp tolerance along the branches and of the located points: their error (~1e-7 in s3)
#: is far below the smallest shift in the table (eps = 0.002: ~5e-5).
TOL = 1e-7
#: Continuation steps in s3 (scaled arclength): small enough that a fold or a BP closer than
#: ~0.02 in s3 to another is not stepped over, large enough to reach it in < 100 steps.
DS, DS_MAX, MAX_STEPS = 0.03, 0.08, 100


@dataclass(frozen=True)
class Target:
    """One located value of the table: where to switch the anisotropy on, which way to look,
    what to stop at, and the isotropic value it should tend to."""

    label: str
    kind: str
    phase: str
    start: float
    bound: float
    stop: tuple[str, ...]
    limit: float
    limit_label: str
    #: a second search from the other side, (start, bound): the value is the nearer of the two
    #: points found (an imperfect bifurcation folds on one side, which may change with eps)
    other_side: tuple[float, float] | None = None


def _geometry() -> Helix:
    return Helix(alpha=ALPHA, radius=RADIUS, chi3=CHI3)


def _gauge_twist(m: int) -> float:
    """s3 where q rho0 = m, q L = 2 pi m: Delta kappa2 = 0 holds for every phase of the helix
    (the symmetric phase condition is no gauge); it is the paper's family I, n = 2m, '+' twist."""
    value = phase_degenerate_twist(_geometry(), m)
    paper = float(anisotropic_critical_twist("I", 2 * m, "+", ALPHA, RADIUS, CHI3).s3)
    assert abs(value - paper) <= 1e-12 * abs(paper)
    return value


def targets() -> list[Target]:
    """The located values of the convergence table (docs/ANISOTROPIC.md)."""
    iso_I = float(critical_twist("I", 1, "+", ALPHA, RADIUS, CHI3).s3)
    iso_II1 = float(critical_twist("II", 1, "+", ALPHA, RADIUS, CHI3).s3)
    iso_III = float(critical_twist("III", 1, "+", ALPHA, RADIUS, CHI3).s3)
    return [
        Target("(a) symmetric: BP near family I n = 1", "a", "symmetric", 1.75, 2.2, ("BP",), iso_I,
               "isotropic I n=1 (+)"),
        Target("(a) symmetric: BP near q rho0 = 1", "a", "symmetric", 0.9, 1.3, ("BP",), _gauge_twist(1),
               "q rho0 = 1 (paper's I n=2)"),
        Target("(a) symmetric: BP near q rho0 = 2", "a", "symmetric", 1.55, 1.8, ("BP",), _gauge_twist(2),
               "q rho0 = 2 (paper's I n=4)"),
        Target("(a) start: fold nearest family I n = 1", "a", "start", 1.75, 2.05,
               ("BP", "LP"), iso_I, "isotropic I n=1 (+)", other_side=(2.1, 1.75)),
        Target("(a) start: LP near family III n = 1", "a", "start", 2.1, 2.7, ("BP", "LP"), iso_III,
               "isotropic III n=1 (+)"),
        Target("(c) start: LP near the double root of family II n = 1", "c", "start", 1.2, 0.8, ("BP", "LP"),
               iso_II1, "isotropic II n=1 (double root)"),
    ]


def follow(kind: str, phase: str, start: float, chi2: float, lower: float, upper: float, direction: float,
           stop: tuple[str, ...] = (), tol: float = TOL, max_steps: int = MAX_STEPS):
    """Continue in s3 from ``start`` at fixed chi2 within [lower, upper]: the branch."""
    problem, guess = switch_on_anisotropy(Helix(alpha=ALPHA, radius=RADIUS, chi3=CHI3, s3=start), kind, chi2,
                                          phase, tol=tol)
    settings = ContinuationSettings(ds=DS, ds_max=DS_MAX, max_steps=max_steps, bounds=(lower, upper), tol=tol,
                                    stop_at=stop)
    engine = Continuation(problem, "s3", settings)
    return engine.run(engine.start_point(guess), direction=direction)


def locate(target: Target, eps: float, tol: float = TOL) -> dict:
    """The first special point of ``target``'s type at chi2 = 1 + eps (or none in range); with
    ``other_side`` the nearer to the limit of the first points found from either side."""
    searches = [(target.start, target.bound)] + ([target.other_side] if target.other_side else [])
    row = {"label": target.label, "eps": eps, "limit": target.limit, "limit_label": target.limit_label,
           "type": "", "value": np.nan, "searches": []}
    for start, bound in searches:
        lower, upper = sorted((start, bound))
        branch = follow(target.kind, target.phase, start, 1.0 + eps, lower - 1e-9, upper + 1e-9,
                        float(np.sign(bound - start)), target.stop, tol)
        found = [p for p in branch.points[1:] if p.type in target.stop]
        steepest = min(branch.points, key=lambda p: abs(p.lp_test))
        search = {"start": start, "bound": bound, "stop": f"{branch.stop.name}: {branch.stop_detail}",
                  "found": [(p.type, p.parameter) for p in found],
                  "steepest_s3": steepest.parameter, "steepest_lp_test": steepest.lp_test}
        row["searches"].append(search)
        if found and (not row["type"] or abs(found[0].parameter - target.limit) < abs(row["value"] - target.limit)):
            row.update(type=found[0].type, value=found[0].parameter, sigma_min=found[0].sigma_min,
                       side=f"from s3 = {start}")
    return row


def measured_order(eps: np.ndarray, shifts: np.ndarray) -> tuple[float, list[float]]:
    """(least-squares slope of log|shift| on log eps, pairwise orders)."""
    eps, shifts = np.asarray(eps, float), np.abs(np.asarray(shifts, float))
    slope = float(np.polyfit(np.log(eps), np.log(shifts), 1)[0])
    pairwise = [float(np.log(shifts[i] / shifts[i + 1]) / np.log(eps[i] / eps[i + 1])) for i in range(len(eps) - 1)]
    return slope, pairwise


def table(epsilons=EPSILONS) -> list[dict]:
    rows = []
    for target in targets():
        for eps in epsilons:
            t0 = time.time()
            row = locate(target, eps)
            row["seconds"] = round(time.time() - t0, 1)
            rows.append(row)
            print(f"{target.label:58s} eps = {eps:<6g} {row['type'] or '--':2s} s3 = {row['value']:.9f} "
                  f"shift = {row['value'] - target.limit:+.3e} ({row['seconds']} s)", flush=True)
    return rows


def markdown(rows: list[dict], epsilons) -> str:
    lines = ["| located value | limit s3(0) | " + " | ".join(f"eps = {e:g}" for e in epsilons)
             + " | measured order |",
             "|---|---|" + "---|" * len(epsilons) + "---|"]
    for target in targets():
        mine = [r for r in rows if r["label"] == target.label]
        cells, shifts, used = [], [], []
        for eps in epsilons:
            r = next((r for r in mine if r["eps"] == eps), None)
            if r is None or not r["type"]:
                cells.append("none")
                continue
            shift = r["value"] - target.limit
            cells.append(f"{r['type']} {r['value']:.7f} ({shift:+.2e})")
            shifts.append(shift)
            used.append(eps)
        if len(used) >= 2:
            slope, pairwise = measured_order(np.array(used), np.array(shifts))
            order = f"{slope:.3f} (pairwise {', '.join(f'{p:.2f}' for p in pairwise)})"
        else:
            order = "--"
        lines.append(f"| {target.label} | {target.limit:.7f} ({target.limit_label}) | " + " | ".join(cells)
                     + f" | {order} |")
    return "\n".join(lines)


# -- the survey: the twist at fixed chi2 ------------------------------------------------------
#: One start per problem on the tension side (s3 > tau0 = 1/2 at alpha = pi/4), regular for the
#: isotropic problem: below the first isotropic critical twist of (a) and between those of (c).
SURVEY_STARTS = {"a": 1.2, "c": 1.4}
#: The s3 range surveyed: from just above tau0 (the force axis) past family III n = 1 of (a).
TENSION_RANGE = (0.56, 2.7)
#: Survey steps: longer than the table's, which must not step over a fold (the survey reports
#: every BP and LP it meets, and ends at the first LP: beyond it the branch is no longer the
#: deformed helix).
SURVEY_DS, SURVEY_DS_MAX, SURVEY_MAX_STEPS = 0.05, 0.2, 80


def survey(chi2_values=SURVEY_CHI2, problems=(("a", "symmetric"), ("a", "start"), ("c", "start"))):
    """Every special point on the branches continued in s3 from each start, both ways, until the
    first LP, a bound or max_steps."""
    rows = []
    for chi2 in chi2_values:
        for kind, phase in problems:
            start = SURVEY_STARTS[kind]
            for direction in (+1.0, -1.0):
                t0 = time.time()
                problem, guess = switch_on_anisotropy(Helix(alpha=ALPHA, radius=RADIUS, chi3=CHI3, s3=start), kind,
                                                      chi2, phase)
                settings = ContinuationSettings(ds=SURVEY_DS, ds_max=SURVEY_DS_MAX, max_steps=SURVEY_MAX_STEPS,
                                                bounds=TENSION_RANGE, stop_at=("LP",))
                engine = Continuation(problem, "s3", settings)
                branch = engine.run(engine.start_point(guess), direction=direction)
                special = [(p.type, p.parameter) for p in branch.points[1:] if p.type in ("BP", "LP")]
                rows.append({"chi2": chi2, "kind": kind, "phase": phase, "start": start, "direction": direction,
                             "special": special, "end": branch.points[-1].parameter, "stop": branch.stop.name,
                             "seconds": round(time.time() - t0, 1)})
                print(f"chi2 = {chi2} ({kind}, {phase}) from {start} {direction:+.0f}: "
                      f"{[(k, round(v, 6)) for k, v in special]} -> {branch.stop.name} at "
                      f"{branch.points[-1].parameter:.4f} ({time.time() - t0:.0f} s)", flush=True)
    return rows


#: Twists of the chi2 continuations: below every isotropic critical twist of (a) (1.2) and
#: between its family I n = 1 and family III n = 1 (2.1), on the tension side.
CHI2_TWISTS = (1.2, 2.1)
#: The chi2 each continuation aims at, from 1.
CHI2_TARGETS = (2.0, 0.5)
#: Steps of the continuations in chi2 (scaled arclength).
CHI2_DS, CHI2_DS_MAX, CHI2_MAX_STEPS = 0.05, 0.2, 60


def chi2_continuations(problems=(("a", "start"), ("a", "symmetric"), ("c", "start"))) -> list[dict]:
    """At fixed s3(-L/2), continue in chi2 from the isotropic helix towards 2 and 1/2: every
    special point on the way and where the branch ends."""
    rows = []
    for kind, phase in problems:
        for s3 in CHI2_TWISTS:
            for target in CHI2_TARGETS:
                t0 = time.time()
                problem, guess = anisotropic_force_axis_problem(Helix(alpha=ALPHA, radius=RADIUS, chi3=CHI3, s3=s3),
                                                                kind, phase=phase)
                settings = ContinuationSettings(ds=CHI2_DS, ds_max=CHI2_DS_MAX, max_steps=CHI2_MAX_STEPS,
                                                bounds=(min(target, 1.0) - 1e-9, max(target, 1.0) + 1e-9))
                engine = Continuation(problem, "chi2", settings)
                branch = engine.run(engine.start_point(guess), direction=np.sign(target - 1.0))
                special = [(p.type, p.parameter) for p in branch.points[1:] if p.type in ("BP", "LP")]
                end = branch.points[-1]
                rows.append({"kind": kind, "phase": phase, "s3": s3, "target": target, "special": special,
                             "end": end.parameter, "end_nu": end.solution.nu, "stop": branch.stop.name,
                             "seconds": round(time.time() - t0, 1)})
                print(f"({kind}, {phase}) s3 = {s3} chi2 -> {target}: {[(k, round(v, 6)) for k, v in special]} "
                      f"{branch.stop.name} at chi2 = {end.parameter:.6f}, nu = {end.solution.nu:.6f} "
                      f"({time.time() - t0:.0f} s)", flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="eps = 0.2 and 0.05 only")
    parser.add_argument("--survey", action="store_true", help="the twist survey at chi2 = 1.05, 1.2, 2")
    parser.add_argument("--chi2", action="store_true", help="continuations in chi2 at fixed twists")
    parser.add_argument("--json", help="write the located points to this file")
    args = parser.parse_args()
    if args.survey:
        rows = survey()
    elif args.chi2:
        rows = chi2_continuations()
    else:
        epsilons = QUICK_EPSILONS if args.quick else EPSILONS
        rows = table(epsilons)
        print(markdown(rows, epsilons))
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"targets": [asdict(t) for t in targets()], "rows": rows}, handle, indent=1, default=float)


if __name__ == "__main__":
    main()
