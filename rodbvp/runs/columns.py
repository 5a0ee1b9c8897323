"""What every column of a branch table means: name, symbol, unit, description.

One table serves the reference page (docs/CONFIG.md), the axis labels of the figures
(:func:`axis_label`) and the check of ``[plot]`` keys against the columns a problem writes
(:func:`table_columns`).  Quantities are scaled by the bending stiffness k (= B): forces by
k/length^2, moments and torques by k/length, energies by k/length.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Column:
    name: str
    #: matplotlib mathtext, without the dollars ("" for bookkeeping columns)
    symbol: str
    unit: str
    description: str
    #: short physical name for an axis label
    label: str = ""

    def axis_label(self) -> str:
        name = self.label or self.description
        symbol = f" ${self.symbol}$" if self.symbol else ""
        unit = f" [{self.unit}]" if self.unit and self.unit != "1" else ""
        return f"{name}{symbol}{unit}"


_COLUMNS = [
    Column("branch", "", "", "branch number (1 is the branch of the start; switched branches follow)"),
    Column("point", "", "", "index of the point on its branch (0 is its first point)"),
    Column("label", "", "", "label of a special point (AUTO's numbering across the run); empty for regular points"),
    Column("type", "", "", "EP (end point), LP (fold), BP (branch point), UZ (user event), empty for regular points"),
    Column("status", "", "", "special points: located, bracketed (detected, not located: point is empty) or "
                             "unconfirmed"),
    Column("step", "", "", "continuation step at which the row was written"),
    Column("ds", "", "", "arclength step that reached the point (scaled coordinates)"),
    Column("parameter", "", "", "name of the continuation parameter"),
    Column("value", "", "", "value of the continuation parameter (its own column says what it is)"),
    Column("s3", "s_3", "1/length", "axial intrinsic torque S_3/k at the first end, s3 = chi3 (kappa3 - c3)",
           "axial torque"),
    Column("f", "f", "1/length^2", "force magnitude |F|/k (conserved along the rod)", "force"),
    Column("j", "j", "1/length", "axial torque J = F.S/|F| (conserved; empty where F = 0 to round-off)", "axial torque"),
    Column("nu", r"\nu", "1/length^2", "intrinsic tension nu = mu/k (Lagrange multiplier of the length)",
           "intrinsic tension"),
    Column("energy", "h", "1/length", "elastic energy of the rod / k", "energy"),
    Column("L", "L", "length", "rod length", "length"),
    Column("P", "P", "1/length^2", "compressive end load P/B (elastica)", "compressive load"),
    Column("twist", r"\Delta\theta", "rad", "imposed twist: the end rotation about the tangent "
                                           "(= kappa3 L on the straight rod, the ring and the helix)", "twist"),
    Column("M", "M", "1/length", "dead axial end couple M/B (hinged Greenhill rod)", "twisting moment"),
    Column("angle", r"\psi_0", "rad", "angle of the first clamp (clamped strip)", "clamp angle"),
    Column("amplitude", r"\max|\Delta\kappa|", "1/length",
           "largest change of the material curvatures along the rod from the trivial solution at the same "
           "parameters (or from the first point of branch 1 where the problem knows no trivial solution); "
           "0 on the trivial branch, continuous at branch points", "amplitude"),
    Column("displacement", r"\max|\Delta\mathbf{r}|", "length",
           "largest distance of the centreline from the trivial solution's at the same parameters (empty where "
           "the problem knows no trivial solution)", "displacement"),
    Column("end_X", "X(L/2)", "length", "frame layouts: x of the second end (in space)", "end position"),
    Column("end_Y", "Y(L/2)", "length", "frame layouts: y of the second end", "end position"),
    Column("end_Z", "Z(L/2)", "length", "frame layouts: z of the second end", "end position"),
    Column("end_rotation", r"\psi(-L/2)", "rad", "planar layouts: tangent angle at the first end", "end rotation"),
    Column("end_x", "x(L/2)", "length", "planar layouts: x of the second end", "end position"),
    Column("end_z", "z(L/2)", "length", "planar layouts: z of the second end (the end shortening is L - end_z)",
           "end position"),
    Column("rho_range", r"\Delta\rho", "length", "cylindrical layouts: max - min of the radius about the force "
                                                 "axis (0 on the helix)", "radius range"),
    Column("bp_test", "", "", "branch-point test: sign(det A) sigma_min(A) of the bordered shooting matrix"),
    Column("sigma_min", r"\sigma_{min}", "1", "smallest singular value of the bordered shooting matrix",
           "smallest singular value"),
    Column("lp_test", "", "", "fold test: the parameter component of the unit tangent"),
    Column("kernel_dimension", "", "", "dimension of the kernel at a located BP (2: symmetry-induced double kernel)"),
    Column("niter", "", "", "corrector iterations of solve_bvp at the point"),
    Column("tol", "", "", "the collocation tolerance the point's corrector was solved at (with `adapt_tol`: "
                          "chosen along the branch)"),
    Column("error", "", "1", "with `adapt_tol`: the point's estimated relative error in the loads and parameters "
                             "(Richardson against the corrector on every other node; empty at located special points, which meet "
                             "their segment's tolerance on the finer of its end meshes)"),
    Column("bracket_low", "", "", "special points: parameter at the start of the segment it was detected on"),
    Column("bracket_high", "", "", "special points: parameter at the end of that segment"),
    Column("contact", "", "length", "with contact_thickness: the smallest gap between non-neighbouring points of "
                                    "the rod less its thickness (0 at self-contact); user events of the Python API "
                                    "add a column each, likewise"),
]
#: column name -> Column
COLUMNS: dict[str, Column] = {c.name: c for c in _COLUMNS}

#: The files of an output folder.
OUTPUT_FILES = (
    ("points.csv", "every point of every branch, one row each, written as it is computed (`\\n` line endings)"),
    ("special_points.csv", "the special points (EP, LP, BP, UZ), located or only bracketed"),
    ("points.parquet", "points.csv as Parquet, rewritten when a branch ends (needs pyarrow: "
                       "`pip install -e \".[parquet]\"`)"),
    ("solutions/b{branch}_p{point}.npz", "mesh t, states y, parameters p and their names at every point "
                                         "(restart and shapes)"),
    ("solutions/b{branch}_branch.npz", "what continuing a branch needs: its scales, amplitude reference, origin"),
    ("run_state.json", "the run's config and every branch and switch, done / running / pending (--resume)"),
    ("summary.md", "what was found: every special point with its loads beside the prediction"),
    ("summary.txt", "the short summary printed at the end"),
    ("summary.json", "the summary as data"),
    ("bifurcation.png", "the bifurcation diagram of [plot] x, y"),
    ("shapes.png", "the rod at points of the last branch beside the trivial solution (problems with a centreline)"),
)

#: Measures of the shape that every row has after the parameters.
SHAPE_COLUMNS = ("amplitude", "displacement")
#: Columns of the analysis that every row has after the measures.
TEST_COLUMNS = ("bp_test", "sigma_min", "lp_test", "kernel_dimension", "niter", "tol", "error")
BRACKET_COLUMNS = ("bracket_low", "bracket_high")


def table_columns(problem, events=()) -> list[str]:
    """The columns a continuation of ``problem`` writes, in order (as
    :func:`rodbvp.continuation.measures.table_row` builds its rows), with the columns of the
    events named in ``events``."""
    from rodbvp.continuation.branch import BASE_COLUMNS
    from rodbvp.continuation.measures import layout_measures

    names = list(BASE_COLUMNS)
    for name in list(problem.parameter_names) + list(SHAPE_COLUMNS) + list(layout_measures(problem.equations.layout)) \
            + list(TEST_COLUMNS) + list(events) + list(BRACKET_COLUMNS):
        if name not in names:
            names.append(name)
    return names


def column(name: str) -> Column:
    """The description of a column (a generic one for columns not in the table)."""
    return COLUMNS.get(name, Column(name, "", "", name))


def axis_label(name: str, parameter: str | None = None) -> str:
    """An axis label in physical names and units; ``value`` is labelled as ``parameter``."""
    if name == "value" and parameter:
        return column(parameter).axis_label()
    return column(name).axis_label()


__all__ = ["COLUMNS", "Column", "OUTPUT_FILES", "axis_label", "column", "table_columns"]
