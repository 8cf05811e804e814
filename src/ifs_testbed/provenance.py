"""Where a result came from: project version and commit, library versions, platform."""

from __future__ import annotations

import platform
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from . import __version__

KEY_LIBRARIES = ("jsbsim", "control", "slycot", "numpy", "scipy")
"""The libraries whose versions can change a design or a flight: part of every cache key (the
design's Riccati solve is scipy's, its norms SLICOT's through python-control)."""
LIBRARIES = (*KEY_LIBRARIES, "pandas", "matplotlib")


@lru_cache(maxsize=1)
def git_commit(cwd: Path | None = None) -> str:
    """The commit of the checkout the command runs in (``+dirty`` when it has local changes)."""
    for where in (cwd, Path(__file__).resolve().parent, Path.cwd()):
        if where is None:
            continue
        try:
            sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                                 text=True, timeout=5, check=True).stdout.strip()
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                   cwd=where, capture_output=True, text=True, timeout=5).stdout
            return sha + ("+dirty" if dirty.strip() else "")
        except (OSError, subprocess.SubprocessError):
            continue
    return "unknown (not run from a git checkout)"


def package_version(name: str) -> str:
    """The installed version of distribution ``name``, or "not installed"."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def library_versions(names: tuple[str, ...] = LIBRARIES) -> dict[str, str]:
    """Installed versions of the libraries a result depends on."""
    return {name: package_version(name) for name in names}


@lru_cache(maxsize=1)
def _recorded_versions() -> tuple[tuple[str, str], ...]:
    """The versions :func:`provenance` records, read once per process: the metadata reads cost
    10 ms and every run records them (issue 27). The cache keys read theirs afresh
    (:func:`key_versions`, once per batch)."""
    return tuple(library_versions().items())


def key_versions() -> dict[str, str]:
    """The versions that go into the run and design cache keys (:data:`KEY_LIBRARIES`): after an
    upgrade of any of them, cached runs and designs are redone instead of reused."""
    return library_versions(KEY_LIBRARIES)


def provenance() -> dict[str, object]:
    """Version, commit, Python, platform and library versions of this process."""
    return {"ifs_testbed": __version__, "commit": git_commit(), "python": platform.python_version(),
            "platform": platform.platform(), "libraries": dict(_recorded_versions())}
