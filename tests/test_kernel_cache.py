"""The kernels' cache kept coherent across their source files (rodbvp.kernel_cache)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from rodbvp import kernel_cache

ROOT = Path(kernel_cache.__file__).resolve().parent


def _tree(tmp_path: Path) -> tuple[list[Path], Path]:
    """Two kernel sources in two folders and one cache directory holding their kernels' files,
    another module's and a bytecode file."""
    sources = []
    for package, name in (("energy", "kernels"), ("bvp", "schemes")):
        folder = tmp_path / package
        folder.mkdir()
        source = folder / f"{name}.py"
        source.write_text(f"# {name}\n@njit\n")
        sources.append(source)
    cache = tmp_path / "cache"
    cache.mkdir()
    for name in ("kernels.f-10.py311.nbi", "kernels.f-10.py311.1.nbc", "schemes.g-5.py311.nbi",
                 "other.h-1.py311.nbi", "kernels.cpython-311.pyc"):
        (cache / name).write_text("")
    return sources, cache


def test_an_edit_of_any_kernel_source_removes_every_kernels_cache_files(tmp_path):
    sources, cache = _tree(tmp_path)
    directories = {cache: sources}
    # no fingerprint yet (a cache written before): the kernels' files go, the others stay
    removed = kernel_cache.purge_stale(sources, directories)
    assert sorted(path.name for path in removed) == ["kernels.f-10.py311.1.nbc", "kernels.f-10.py311.nbi",
                                                     "schemes.g-5.py311.nbi"]
    assert sorted(path.name for path in cache.iterdir()) == ["kernels.cpython-311.pyc", "other.h-1.py311.nbi",
                                                             kernel_cache.MARKER]
    # compiled again from the same sources: kept
    (cache / "kernels.f-10.py311.nbi").write_text("")
    assert kernel_cache.purge_stale(sources, directories) == []
    # the callee's file changes, not the caller's: the caller's cache goes too
    sources[1].write_text("# schemes, edited\n@njit\n")
    assert [path.name for path in kernel_cache.purge_stale(sources, directories)] == ["kernels.f-10.py311.nbi"]


@pytest.mark.slow
def test_the_fingerprint_is_in_every_directory_numba_caches_the_kernels_in(tmp_path):
    """Numba's own choice of cache directories (here under NUMBA_CACHE_DIR), not a guess:
    after a kernel is compiled in a fresh interpreter, every directory with its cache files
    holds the current fingerprint of the package's kernel sources."""
    cache = tmp_path / "numba"
    script = ("from rodbvp.problems.straight_rod import elastica_pinned\n"
              "problem, (t, y, p) = elastica_pinned(1.0, amplitude=0.3, nodes=5)\n"
              "problem.evaluate_bc(y[:, 0], y[:, -1], problem.full_parameters(p))\n")
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    subprocess.run([sys.executable, "-c", script], check=True, env=environment, timeout=600)
    holding = {path.parent for path in cache.rglob("*.nbi")}
    assert len(holding) >= 2  # the end conditions' and the equations' kernels, in their folders' directories
    expected = kernel_cache.fingerprint(kernel_cache.kernel_sources(ROOT))
    assert all((directory / kernel_cache.MARKER).read_text() == expected for directory in holding)


def test_every_compiled_kernel_is_in_the_fingerprint():
    """A module that compiles kernels outside KERNEL_PACKAGES, or that the fingerprint's
    selection misses, would be left out of it, and the kernels built on its code could load
    stale."""
    compiling = {path for path in ROOT.rglob("*.py")
                 if any(line.startswith("@njit") for line in path.read_text().splitlines())}
    assert compiling and compiling <= set(kernel_cache.kernel_sources(ROOT))
