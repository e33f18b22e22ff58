"""Where a result comes from: library and engine versions, the machine and the source tree.

Every result and report records these (versions are read from package metadata, so nothing
is imported to learn them).
"""

from __future__ import annotations

import importlib.util
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

from analytic.runners.bookkeeping import library_versions

from . import registry

#: The libraries every result of the reference and the metrics depends on.
CORE = ("numpy", "scipy", "numba", "bearing-crosscheck")
#: What a report lists besides the engines' distributions.
REPORT_LIBRARIES = ("bearing-crosscheck", "numpy", "scipy", "numba", "matplotlib", "pint")


def core_versions() -> dict[str, str]:
    """The versions of the libraries the reference and the metrics use (and Python's)."""
    return library_versions(*CORE)


def engine_distributions(names: list[str] | None = None) -> list[str]:
    """The distinct distributions engines need (`names`, default every registered one), sorted
    (their adapters' ``requires``)."""
    out = set()
    for name in registry.engine_names() if names is None else names:
        try:
            out.add(registry.distribution(name))
        except Exception:  # an adapter that does not load is reported where it is used
            continue
    return sorted(out)


def report_versions(engines: list[str]) -> dict[str, str]:
    """The libraries a report lists: `REPORT_LIBRARIES` and the distributions of its `engines` (no Python)."""
    versions = library_versions(*REPORT_LIBRARIES, *engine_distributions(engines))
    versions.pop("python")
    return versions


def software(model: str) -> dict[str, str]:
    """The installed versions a model's or engine's results depend on: a task keyed by them is run
    again after an update instead of being reused."""
    engine = registry.distribution(model)
    return library_versions("bearing-crosscheck", "numpy", *([engine] if engine else ["scipy", "numba"]))


def engine_package(name: str) -> dict[str, str]:
    """An engine's distribution: name, installed version and the file its module is imported from
    (so a run in an isolated layer can prove it used the layer's version)."""
    requires = registry.adapter_class(name).requires
    version = library_versions(requires.distribution)[requires.distribution]
    spec = importlib.util.find_spec(requires.import_name)
    return {"name": requires.distribution, "version": version,
            "file": str(Path(spec.origin).resolve()) if spec and spec.origin else ""}


def process_age() -> float | None:
    """Seconds since this process started (Linux: from ``/proc``), None where that cannot be read."""
    try:
        with open("/proc/self/stat") as f:
            start_ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as f:
            uptime = float(f.read().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def machine_info() -> dict[str, Any]:
    return {"platform": platform.platform(), "machine": platform.machine(), "processor": platform.processor() or "unknown",
            "cpu_count": os.cpu_count(), "python": sys.version.split()[0], "implementation": platform.python_implementation()}


def source_state() -> dict[str, Any]:
    """The git commit of the source tree and its uncommitted changes under analytic/, engines/, comparisons/."""
    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", "analytic", "engines", "comparisons"],
                                capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return {"commit": "unknown (no git)"}
    if commit.returncode != 0:
        return {"commit": "unknown (not a git checkout)"}
    return {"commit": commit.stdout.strip(), "uncommitted": sorted(line[3:] for line in status.stdout.splitlines() if line.strip())}
