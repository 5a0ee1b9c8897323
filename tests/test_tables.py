"""Critical-twist tables: the families as boundary-value problems, their classification, the
table and its command, and the classical limits (issue: helix families)."""

import numpy as np
import pandas as pd
import pytest

from rodbvp.cli import main
from rodbvp.exact.helix import Helix
from rodbvp.exact.predictions import critical_twist, tan_roots
from rodbvp.problems.helix_problems import clamped_helix, force_axis_problem, pinned_helix
from rodbvp.bvp.problem import ProblemDefinitionError
from rodbvp.tables import critical_twist_table, to_markdown
from rodbvp.tables.cli import parse_alpha, TableArgumentError
from rodbvp.tables.families import critical_twists_of, family_mode

CHI3 = 2 / 3
LENGTH = 2 * np.pi
#: The two computed columns agree with the paper's formula and with each other to this.
TABLE_RTOL = 1e-6
#: Greenhill's clamped rod: M L / B = 2 x1 (x1 the first root of tan x = x), i.e. rho0 s3 = x1/pi
#: for L = 2 pi rho0 (Landau-Lifshitz; SPEC section 3), and the hinged one M L / B = 2 pi.
GREENHILL_CLAMPED = 4.493409457909064 / np.pi
GREENHILL_HINGED = 1.0


class _Serial:
    """A concurrent.futures-like executor that runs in this process (any executor works)."""

    def submit(self, fn, *args, **kwargs):
        from concurrent.futures import Future

        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


@pytest.fixture(scope="module")
def quarter_table():
    """The table at alpha = pi/4, families I-III modes 1-2 and both supports, in this process."""
    return critical_twist_table(["I", "II", "III"], [1, 2], [np.pi / 4], CHI3, supports=("clamped", "pinned"),
                                executor=_Serial())


@pytest.mark.slow
def test_three_columns_agree(quarter_table):
    """s3 from the paper, from the linearised problem and by continuation agree to 1e-6 on
    every admissible row; the loads are the helix's at that twist."""
    families = quarter_table[quarter_table["family"].isin(["I", "II", "III"])]
    for _, row in families.iterrows():
        prediction = critical_twist(row["family"], row["mode"], row["root"], row["alpha"], chi3=CHI3)
        if not prediction.admissible or prediction.double_root:
            continue
        for column in ("s3_linearized", "s3_continuation"):
            assert row[column] == pytest.approx(prediction.s3, rel=TABLE_RTOL), (row["family"], row["mode"], column)
        helix = Helix(alpha=row["alpha"], chi3=CHI3, s3=row["s3_paper"])
        assert row["f0"] == pytest.approx(helix.force) and row["nu0"] == pytest.approx(helix.tension)
    assert not (quarter_table["family"] == "other").any()


@pytest.mark.slow
def test_support_rows_agree_and_pinned_meets_family_one(quarter_table):
    """The two critical twists nearest zero on each side of the clamped and pinned helices:
    continuation and linearised problem agree; the pinned helix has family I's points among
    its critical twists (SPEC section 3), the clamped helix none of the families'."""
    supports = quarter_table[quarter_table["family"].isin(["clamped", "pinned"])]
    assert len(supports) == 8
    np.testing.assert_allclose(supports["s3_continuation"], supports["s3_linearized"], rtol=TABLE_RTOL)
    pinned = supports[supports["family"] == "pinned"]
    assert pinned["note"].str.contains("equals family I").sum() >= 2
    assert not supports[supports["family"] == "clamped"]["note"].str.contains("equals").any()


def test_markdown_rendering(quarter_table):
    text = to_markdown(quarter_table)
    assert text.count("\n") == len(quarter_table) + 2
    assert "| pi/4 |" in text


@pytest.mark.slow
def test_problem_a_parity_and_problem_c_family_two():
    """Problem (a)'s critical twists split by the parity of the null mode's delta rho: odd at
    family I's wavenumbers (QL = 2 pi n), even at family III's (tan(QL/2) = QL/2); problem (c)
    gives family II (QL = pi n); no other singular point turns up in range."""
    run = critical_twists_of("a", np.pi / 8, 1.0, wavenumber_limit=2.6)
    for point in run.located:
        assert point.family in ("I", "III") and not point.note
        assert point.parity == ("odd" if point.family == "I" else "even")
    assert {(p.family, p.mode) for p in run.located} >= {("I", 1), ("III", 1), ("I", 2), ("III", 2)}
    assert not [w for w in run.warnings if "BP" in w]
    run = critical_twists_of("c", np.pi / 8, 1.0, wavenumber_limit=1.6)
    assert {p.family for p in run.located} == {"II"}
    assert {p.mode for p in run.located} >= {1, 2, 3}


@pytest.mark.slow
def test_problem_b_is_family_two_too():
    """Problem (b) (rho at the ends, |F| and J held) is singular at family II's twists as well."""
    run = critical_twists_of("b", np.pi / 4, 1.0, wavenumber_limit=1.6)
    located = [p for p in run.located if p.family == "II" and p.mode >= 2]
    for point in located:
        expected = critical_twist("II", point.mode, point.root, np.pi / 4, chi3=CHI3).s3
        assert point.s3 == pytest.approx(expected, rel=TABLE_RTOL)
    assert {p.mode for p in located} >= {2, 3}


def test_family_mode_reads_the_wavenumber():
    """The mode from QL: family I at 2 pi n, III at twice the n-th root of tan x = x, II at pi n;
    a parity that contradicts the family is said."""
    x = tan_roots(3)
    assert family_mode("a", 2 * np.pi * 2 / LENGTH, LENGTH, "odd") == ("I", 2, "")
    assert family_mode("a", 2 * x[2] / LENGTH, LENGTH, "even") == ("III", 3, "")
    assert family_mode("c", 3 * np.pi / LENGTH, LENGTH, "odd") == ("II", 3, "")
    assert "parity" not in family_mode("a", 1.0, LENGTH, "odd")[2]
    assert "mixed" in family_mode("a", 1.0, LENGTH, "mixed")[2]
    assert "fits no family" in family_mode("a", 1.1, LENGTH, "odd")[2]


@pytest.mark.slow
def test_classical_limits():
    """alpha -> 0: family III tends to Greenhill's clamped rod (rho0 s3 -> x1/pi), family I n = 1
    to the hinged one (rho0 s3 -> 1), the clamped helix to Greenhill's clamped rod too, each
    linearly in alpha; at the circle family I n = 2 is Michell's chi3 kappa3 rho = sqrt(3)."""
    gaps = {}
    for alpha in (0.04, 0.02):
        run = critical_twists_of("a", alpha, 1.0, wavenumber_limit=1.5, s3_limit=2.0)
        values = {(p.method, p.family): p.s3 for p in run.located if p.mode == 1 and p.root == "+"}
        clamped = critical_twists_of("clamped", alpha, 1.0, supports_count=1, s3_limit=2.0)
        first = min(p.s3 for p in clamped.located if p.method == "continuation")
        gaps[alpha] = (values["continuation", "III"] - GREENHILL_CLAMPED, values["continuation", "I"] - GREENHILL_HINGED,
                       first - GREENHILL_CLAMPED)
    for small, large in zip(gaps[0.02], gaps[0.04]):
        assert 0 < small < large and small / large == pytest.approx(0.5, abs=0.02)
    run = critical_twists_of("a", np.pi / 2, 1.0, wavenumber_limit=2.1, s3_limit=2.0)
    michell = [p.s3 for p in run.located if (p.family, p.mode) == ("I", 2) and p.method == "continuation"]
    assert michell == [pytest.approx(np.sqrt(3), rel=1e-9)]


def test_table_command_and_its_errors(tmp_path):
    """``rodbvp table`` writes the CSV and its Markdown; bad arguments exit 2 naming the option."""
    out = tmp_path / "sub" / "table.csv"
    assert main(["table", "--families", "I", "--modes", "1", "--alphas", "pi/4", "--jobs", "1",
                 "--out", str(out)]) == 0
    table = pd.read_csv(out)
    assert list(table["root"]) == ["+", "-"]
    assert {"model", "family", "mode", "root", "alpha", "rho", "chi3", "s3_paper", "s3_linearized",
            "s3_continuation", "f0", "j0", "nu0", "h0", "note"} <= set(table.columns)
    np.testing.assert_allclose(table["s3_continuation"], table["s3_paper"], rtol=TABLE_RTOL)
    assert out.with_suffix(".md").read_text().startswith("| model |")
    for bad in (["--alphas", "0"], ["--alphas", "pie/4"], ["--families", "IV"], ["--modes", "0"],
                ["--chi3", "-1"], ["--model", "anisotropic"]):
        assert main(["table", *bad, "--out", str(tmp_path / "x.csv")]) == 2


def test_alphas_are_read_as_multiples_of_pi():
    assert parse_alpha("pi/8") == pytest.approx(np.pi / 8)
    assert parse_alpha("3pi/8") == parse_alpha("3*pi/8") == pytest.approx(3 * np.pi / 8)
    assert parse_alpha("0.5") == 0.5
    with pytest.raises(TableArgumentError, match="outside"):
        parse_alpha("pi")


def test_frame_helices_refuse_the_circle():
    """At alpha = pi/2 the frame helices are singular at every twist: refused, with the reason."""
    with pytest.raises(ProblemDefinitionError, match="twisted_ring"):
        clamped_helix(Helix(alpha=np.pi / 2))
    with pytest.raises(ProblemDefinitionError, match="no longer controls the twist"):
        pinned_helix(Helix(alpha=np.pi / 2))


def test_force_axis_problems_refuse_a_force_free_helix():
    with pytest.raises(ProblemDefinitionError, match="carries a force"):
        force_axis_problem(Helix(alpha=np.pi / 4, s3=0.5), "a")  # s3 = tau0
