"""``rodbvp helix`` prints the closed forms of SPEC section 2 (derived here independently)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from rodbvp.cli import main
from rodbvp.exact.helix import Helix, HelixGeometryError


def _closed_forms(alpha, rho, chi3, s3):
    """The helix of eq:f0j0zeta0 and eq:istoten, c0 = c3 = 0."""
    kappa = np.sin(alpha) ** 2 / rho
    tau = np.sin(2 * alpha) / (2 * rho)
    ell = rho / np.sin(alpha)
    return {
        "kappa": kappa,
        "tau": tau,
        "q": s3 / chi3 - tau,
        "f": (s3 - tau) / ell,
        "j": ell * (kappa ** 2 + s3 * tau),
        "zeta": kappa ** 2 / 2 + tau * (s3 - tau),
        "nu": kappa ** 2 / 2 + tau * (s3 - tau) + s3 ** 2 / (2 * chi3),
        "energy": np.pi * rho * (kappa ** 2 + s3 ** 2 / chi3),
    }


def _run(capsys, *args):
    assert main(["helix", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_helix_command_matches_closed_forms(capsys, rng):
    for _ in range(20):
        alpha, rho = rng.uniform(0.05, np.pi / 2), rng.uniform(0.2, 4.0)
        chi3, s3 = rng.uniform(0.3, 1.5), rng.normal(scale=2.0)
        out = _run(capsys, "--alpha", repr(alpha), "--rho", repr(rho), "--chi3", repr(chi3), "--s3", repr(s3))
        for key, value in _closed_forms(alpha, rho, chi3, s3).items():
            assert out[key] == pytest.approx(value, rel=1e-12, abs=1e-13), key
        assert out["residual_relative"] <= 1e-12


def test_line_and_circle_limits(capsys):
    line = _run(capsys, "--alpha", "0", "--s3", "0.7", "--chi3", "0.5")
    assert line["kappa"] == 0 and line["f"] == 0 and line["j"] == pytest.approx(0.7)
    circle = _run(capsys, "--alpha", repr(np.pi / 2), "--rho", "2", "--s3", "0.3")
    assert circle["f"] == pytest.approx(0.3 / 2) and circle["j"] == pytest.approx(1 / 2)


def test_helix_refuses_impossible_geometry(capsys):
    assert main(["helix", "--alpha", "2.0", "--s3", "0"]) == 2
    assert "alpha" in capsys.readouterr().err
    with pytest.raises(HelixGeometryError, match="radius"):
        Helix(alpha=0.3, radius=-1.0)


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "rodbvp.cli", "helix", "--alpha", "0.6", "--s3", "1.0",
                          "--json"], capture_output=True, text=True, check=True).stdout
    assert json.loads(out)["residual_relative"] <= 1e-12


def test_console_script_exits_with_the_commands_status():
    """The installed ``rodbvp`` is :func:`rodbvp.cli.console` (main, then a frozen collector at
    exit), and its exit status is the command's."""
    from importlib.metadata import entry_points

    (script,) = entry_points(group="console_scripts", name="rodbvp")
    assert script.value == "rodbvp.cli:console"
    refused = subprocess.run([sys.executable, "-m", "rodbvp.cli", "helix", "--alpha", "2.0", "--s3", "0"],
                             capture_output=True, text=True)
    assert refused.returncode == 2 and "alpha" in refused.stderr
