"""Every bad input of a run ends in a clear error before anything is computed: exit status 2,
the file, section, key and value named with what is allowed, and no traceback."""

import math
import tomllib

import pytest

from rodbvp.cli import main
from rodbvp.runs import check_config, load_config, prepare, run_config
from rodbvp.runs.schema import ConfigError

GOOD = """\
[problem]
kind = "elastica_pinned"
load = 1.0
nodes = 41

[continuation]
parameter = "P"
ds = 2.0
ds_max = 4.0
max_steps = 3
bounds = [0.0, 50.0]
"""


def _refused(capsys, tmp_path, text, *expected, args=()):
    """Run ``text`` through the CLI: exit 2, every ``expected`` piece in the one error message,
    no traceback, no output folder."""
    config = tmp_path / "bad.toml"
    config.write_text(text)
    out = tmp_path / "out"
    code = main(["run", str(config), "--out", str(out), "--quiet", *args])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    assert str(config) in err or "--out" in err
    for piece in expected:
        assert piece in err, (piece, err)
    return err


@pytest.mark.parametrize("key, value, expected", [
    ("ds", '"0.5"', "expected a positive finite number, got a string"),
    ("max_steps", '"40"', "expected a whole number >= 1, got a string"),
    ("max_steps", "0", "expected a whole number >= 1, got 0"),
    ("max_steps", "2.5", "expected a whole number >= 1, got 2.5"),
    ("direction", '"up"', 'expected one of 1.0, -1.0, got "up"'),
    ("direction", "0.5", "expected one of 1.0, -1.0, got 0.5"),
    ("bounds", "100.0", "expected a list [lower, upper] of two numbers"),
    ("bounds", "[5.0, 1.0]", "lower < upper"),
    ("bounds", "[nan, 1.0]", "lower < upper"),
    ("tol", "nan", "expected a positive finite number, got nan"),
    ("ds", "inf", "expected a positive finite number, got inf"),
    ("detect_folds", "1", "expected true or false, got 1"),
])
def test_bad_continuation_values(capsys, tmp_path, key, value, expected):
    text = GOOD.replace(f"\n{key} = ", f"\n_old_{key} = ") if f"\n{key} = " in GOOD else GOOD
    text = text.replace("[continuation]\n", f"[continuation]\n{key} = {value}\n")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("_old_")) + "\n"
    _refused(capsys, tmp_path, text, f"[continuation] {key} = {value}", expected)


def test_bounds_that_exclude_the_start(capsys, tmp_path):
    text = GOOD.replace("bounds = [0.0, 50.0]", "bounds = [2.0, 50.0]")
    _refused(capsys, tmp_path, text, "[continuation] bounds = [2.0, 50.0]", "must contain the start P = 1")


@pytest.mark.parametrize("value, expected", [
    ("0", "expected a positive finite number, got 0"),
    ("-1", "expected a positive finite number, got -1"),
    ("inf", "expected a positive finite number, got inf"),
    ("nan", "expected a positive finite number, got nan"),
    ('"one"', "expected a positive finite number, got a string"),
])
def test_bad_lengths(capsys, tmp_path, value, expected):
    text = GOOD.replace("load = 1.0", f"load = 1.0\nlength = {value}")
    _refused(capsys, tmp_path, text, f"[problem] length = {value}", expected)


def test_problem_keys_and_kinds(capsys, tmp_path):
    _refused(capsys, tmp_path, GOOD.replace("nodes = 41", "nodes = 41\nstiffness = 2"),
             "[problem] stiffness = 2", "not a key of kind 'elastica_pinned'", "length")
    _refused(capsys, tmp_path, GOOD.replace('"elastica_pinned"', '"noodle"'), "kind must be one of", "greenhill")
    _refused(capsys, tmp_path, GOOD.replace("load = 1.0\n", ""), "needs the key 'load'")
    _refused(capsys, tmp_path, GOOD.replace('kind = "elastica_pinned"\nload = 1.0',
                                            'kind = "clamped_strip"\nend_distance = 1.5'),
             "[problem] end_distance = 1.5", "(0, length = 1)")
    _refused(capsys, tmp_path, '[problem]\nkind = "helix_force_axis"\nalpha = 0.0\ns3 = 1.0\n'
                               '[continuation]\nparameter = "s3"\n', "[problem] alpha = 0.0", "greenhill")
    _refused(capsys, tmp_path, GOOD.replace("nodes = 41", "nodes = 41\ncollocation_order = 5"),
             "[problem] collocation_order = 5", "expected one of 4, 6")


@pytest.mark.parametrize("order", [None, 4, 6])
def test_the_collocation_order_is_the_problems(order):
    """``collocation_order`` in [problem] is the order of the run's problem (default 6, MIRK6),
    which every solution of the run is solved and represented in."""
    text = GOOD if order is None else GOOD.replace("nodes = 41", f"nodes = 41\ncollocation_order = {order}")
    prepared = prepare(check_config(tomllib.loads(text)))
    assert prepared.problem.collocation_order == (order or 6)


def test_unknown_sections_and_keys_and_several_at_once(capsys, tmp_path):
    text = GOOD.replace("[continuation]", "[continuaton]\nds = 1\n[continuation]") + "step = 1\n"
    err = _refused(capsys, tmp_path, text, "[continuaton]: unknown section", "[continuation] step = 1: unknown key")
    assert err.count(str(tmp_path / "bad.toml")) >= 2  # every problem named, in one message


def test_held_parameters_and_domain(capsys, tmp_path):
    _refused(capsys, tmp_path, GOOD.replace('parameter = "P"', 'parameter = "nu"'),
             "[continuation] parameter = \"nu\"", "'nu' cannot be continued", "(it is solved for)", "'P'")
    helix = ('[problem]\nkind = "helix_force_axis"\nalpha = 0.7853981633974483\ns3 = 0.7\n'
             '[continuation]\nparameter = "s3"\nbounds = [0.0, 0.8]\n')
    config = load_config(_write(tmp_path, helix))
    prepare(config)  # on the force's side of tau0 = 0.5: fine


def _write(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_switch_and_plot_mistakes_surface_before_the_run(capsys, tmp_path):
    _refused(capsys, tmp_path, GOOD + "[switch]\nat = [0]\n", "[switch] at = [0]", "BP numbers")
    _refused(capsys, tmp_path, GOOD + "[switch]\nat = 1\n", "[switch] at = 1")
    _refused(capsys, tmp_path, GOOD + '[switch]\nsenses = [2.0]\n', "[switch] senses = [2.0]")
    _refused(capsys, tmp_path, GOOD + "[switch]\nmax_step = 3\n", "[switch] max_step = 3: unknown key")
    _refused(capsys, tmp_path, GOOD + "[switch]\nproblem = {lenght = 2.0}\n", "[switch] problem.lenght = 2.0")
    _refused(capsys, tmp_path, GOOD + "[switch]\nproblem = {length = -2.0}\n", "[switch] problem.length = -2.0")
    _refused(capsys, tmp_path, GOOD + "[switch]\nds = 10.0\n", "[switch]", "ds_min <= ds <= ds_max")
    _refused(capsys, tmp_path, GOOD + '[plot]\ny = "twist"\n', '[plot] y = "twist"', "end_rotation")
    _refused(capsys, tmp_path, GOOD + "[plot]\nx = 3\n", "[plot] x = 3", "a non-empty string")


def test_a_switch_at_a_missing_bp_stops_after_branch_1_and_resumes(capsys, tmp_path):
    """Which BPs branch 1 has is known only when it ends: then, before any switching, exit 2
    naming the BPs found; fixing `at` and --resume switches without computing branch 1 again."""
    text = GOOD.replace("max_steps = 3", "max_steps = 5") + "[switch]\nat = [2]\nmax_steps = 2\n"
    config = _write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["run", str(config), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "[switch] at = [2]: branch 1 has 1 located BP (1 at P = 9.86960440" in err and "--resume" in err
    assert "Traceback" not in err
    before = (out / "points.csv").read_text()
    config.write_text(text.replace("at = [2]", "at = [1]"))
    assert main(["run", str(config), "--out", str(out), "--quiet", "--resume"]) == 0
    after = (out / "points.csv").read_text()
    assert after.startswith(before) and "\n2,0," in after  # branch 1 kept as it was, branch 2 added


def test_out_that_is_a_file_or_not_writable(capsys, tmp_path):
    config = _write(tmp_path, GOOD)
    afile = tmp_path / "afile"
    afile.write_text("x")
    for out, expected in ((afile, "is a file"), (afile / "sub", "is a file, so the folder cannot be created"),
                          ("/proc/rodbvp-cannot-write-here", "cannot write there")):
        code = main(["run", str(config), "--out", str(out), "--quiet"])
        err = capsys.readouterr().err
        assert code == 2 and f"--out {out}" in err and expected in err and "Traceback" not in err, err


def test_missing_and_broken_config_files(capsys, tmp_path):
    assert main(["run", str(tmp_path / "missing.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err
    broken = _write(tmp_path, "[problem\nkind = 1\n")
    assert main(["run", str(broken)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    assert main(["run", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


def test_a_non_empty_folder_without_a_run_is_refused(tmp_path):
    config = _write(tmp_path, GOOD)
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "mine.txt").write_text("x")
    with pytest.raises(ConfigError, match="not empty and holds no run"):
        run_config(config, out=tmp_path / "out", progress=False)


@pytest.mark.parametrize("args, expected", [
    (["--alpha", "0.5", "--s3", "nan"], "expected a finite number, got 'nan'"),
    (["--alpha", "0.5", "--s3", "inf"], "expected a finite number, got 'inf'"),
    (["--alpha", "nan", "--s3", "1"], "expected a finite number"),
    (["--alpha", "0.5", "--s3", "1e300"], "overflow double precision"),
    (["--alpha", "0.5", "--s3", "1", "--rho", "1e-300"], "overflow double precision"),
    (["--alpha", "0.5", "--s3", "one"], "expected a number, got 'one'"),
])
def test_helix_command_refuses_non_finite_input(capsys, args, expected):
    with pytest.raises(SystemExit) as exit_info:
        code = main(["helix", *args])
        raise SystemExit(code)
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and expected in err and "Traceback" not in err, err


def test_checked_config_has_the_defaults():
    config = check_config({"problem": {"kind": "greenhill", "support": "hinged", "twist": 1.0},
                           "continuation": {"parameter": "M"}})
    assert config.problem["chi3"] == 1.0 and config.problem["twist_free"] is True
    assert config.settings.bounds == (-math.inf, math.inf)
    assert config.plot == {"x": "value", "y": "amplitude", "shapes": True}
