"""Numba's on-disk cache of the compiled kernels, kept coherent across their source files.

Numba caches each compiled function beside the state of its own source file and loads it again
while that file is unchanged, with the compiled code of every function it calls built in.  A
kernel that calls one from another file (the collocation equations call the rod's equations,
the end conditions their core point, the equations the energy) is therefore loaded stale when
only the callee's file changed -- Numba documents that its invalidation does not follow calls
across files -- and mixing such stale code with fresh code has also ended in a crash on
loading ("NRT_adapt_ndarray_to_python: 'descr' is NULL", seen after an edit of
``rodbvp/bvp/problem.py`` and cured by removing the cache files).

:func:`ensure_coherent` makes the kernel files one unit: a fingerprint of all their sources is
kept in each directory Numba caches them in, and where it differs (a kernel source was edited,
or the package replaced) that directory's cache files of rodbvp's kernels are removed, so that
every kernel is compiled afresh and together.  It runs once per process, when the energy
kernels (which every kernel that calls across files imports first) are imported; it costs
reading and hashing the kernel sources, about a millisecond.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

#: The subpackages whose modules hold compiled kernels.
KERNEL_PACKAGES = ("energy", "equations", "bc", "bvp")
#: What marks a module that compiles kernels.
KERNEL_DECORATOR = "@njit"
#: The file, in each cache directory, that holds the fingerprint its kernels were compiled from.
MARKER = "rodbvp-kernels.fingerprint"
#: The suffixes of Numba's cache files (index and data).
CACHE_SUFFIXES = (".nbi", ".nbc")


def kernel_sources(root: Path) -> list[Path]:
    """The Python files of the kernel subpackages under the package directory ``root`` that
    compile kernels (an edit of another module there, one with no compiled code, keeps the
    cache)."""
    return sorted(path for package in KERNEL_PACKAGES for path in (root / package).glob("*.py")
                  if KERNEL_DECORATOR in path.read_text())


def fingerprint(sources: list[Path]) -> str:
    """A hash of the sources' names and contents."""
    digest = hashlib.blake2b(digest_size=16)
    for path in sources:
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def _cache_directory(source: Path) -> Path | None:
    """The directory Numba caches the kernels of ``source`` in (its own choice among the
    user's NUMBA_CACHE_DIR, the source's __pycache__ and the user-wide cache), or None where
    it finds none."""
    from numba.core.caching import CacheImpl

    for locator_class in CacheImpl._locator_classes:
        locator = locator_class.from_function(_cache_directory, str(source))
        if locator is not None:
            return Path(locator.get_cache_path())
    return None


def purge_stale(sources: list[Path], directories: dict[Path, list[Path]]) -> list[Path]:
    """Remove, from every cache directory (mapped to the sources it holds kernels of) whose
    marker is not the sources' :func:`fingerprint`, the cache files of those sources'
    kernels, and mark it with the fingerprint; the files removed."""
    current = fingerprint(sources)
    removed = []
    for directory, held in directories.items():
        marker = directory / MARKER
        try:
            if marker.read_text() == current:
                continue
        except OSError:
            pass
        modules = {source.stem for source in held}
        for path in directory.iterdir():
            if path.suffix in CACHE_SUFFIXES and path.name.split(".", 1)[0] in modules:
                path.unlink(missing_ok=True)
                removed.append(path)
        try:
            marker.write_text(current)
        except OSError:  # a directory Numba can read but not write: it recompiles in memory
            pass
    return removed


@cache
def ensure_coherent() -> list[Path]:
    """Purge the stale cache files of rodbvp's kernels (module docstring), once per process;
    the files removed (none where the cache's internals are not what this expects)."""
    sources = kernel_sources(Path(__file__).resolve().parent)
    by_folder: dict[Path, list[Path]] = {}
    for source in sources:
        by_folder.setdefault(source.parent, []).append(source)
    directories: dict[Path, list[Path]] = {}
    try:
        for held in by_folder.values():  # Numba caches the files of one folder in one directory
            directory = _cache_directory(held[0])
            if directory is not None:
                directories.setdefault(directory, []).extend(held)
    except (ImportError, AttributeError, OSError):
        return []
    return purge_stale(sources, directories)
