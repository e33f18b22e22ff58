"""The notebooks run top to bottom: each jupytext script in notebooks/ is converted in memory
and executed with nbclient; any cell error fails the test (see notebooks/README.md).

The kernel is the Python running the tests (a kernelspec written to a temporary directory
with ``sys.executable``, so no installed or user kernelspec is involved), started in
notebooks/ with the repository on PYTHONPATH, so the working tree is what runs.  The numba
kernels are compiled once before the first notebook (a cold cache costs ~40 s, which is
not the notebooks' time).  Notebook 3 runs a second time with the engine packages hidden,
to check that it still runs, with a note, where an engine is unavailable.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

pytestmark = pytest.mark.slow  # about a minute and a half in all (still part of CI)

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py"))
KERNEL = "bearing-crosscheck-tests"
CELL_TIMEOUT = 120  # s per cell
BUDGET = 120  # s per notebook: twice the one-minute target, so a loaded CI machine does not fail it
ENGINE_PACKAGES = ("exudyn", "pymunk")


@pytest.fixture(scope="session")
def kernel_dir(tmp_path_factory) -> Path:
    """A kernelspec directory with one kernel: this interpreter running ipykernel."""
    from ipykernel.kernelspec import write_kernel_spec

    kernels = tmp_path_factory.mktemp("kernels")
    write_kernel_spec(kernels / KERNEL, overrides={"display_name": "bearing-crosscheck tests"})
    return kernels


@pytest.fixture(scope="session")
def warm_numba() -> None:
    """Compile (or load) the reference's numba kernels once, in this process: the cache is on disk."""
    from comparisons import load_case, simulate

    case = load_case("paper")
    for model in ("coulomb", "dahl", "friction-circle", "viscous", "viscous-power"):
        simulate(model, case, t_end=0.01)


@pytest.fixture(scope="session")
def hidden_engines(tmp_path_factory) -> Path:
    """A directory of stand-in engine packages whose import fails, as if they were not installed."""
    stubs = tmp_path_factory.mktemp("no-engines")
    for name in ENGINE_PACKAGES:
        (stubs / name).mkdir()
        (stubs / name / "__init__.py").write_text(f"raise ImportError('{name} hidden by tests/test_notebooks.py')\n")
    return stubs


def execute(path: Path, kernel_dir: Path, extra_path: tuple[Path, ...] = ()):
    """Run the notebook at `path` in a fresh kernel; returns (the executed notebook, its wall time).
    Raises nbclient's CellExecutionError on the first failing cell."""
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from jupyter_core.utils import run_sync

    nb = jupytext.read(path)
    km = AsyncKernelManager(kernel_name=KERNEL, kernel_spec_manager=KernelSpecManager(kernel_dirs=[str(kernel_dir)]))
    client = nbclient.NotebookClient(nb, km=km, kernel_name=KERNEL, timeout=CELL_TIMEOUT, allow_errors=False,
                                     resources={"metadata": {"path": str(path.parent)}})
    pythonpath = [*map(str, extra_path), str(ROOT)] + ([os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])
    start = time.perf_counter()
    try:
        client.execute(env={**os.environ, "PYTHONPATH": os.pathsep.join(pythonpath)})
    finally:  # nbclient leaves a kernel it was given running
        if km.has_kernel:
            run_sync(km.shutdown_kernel)(now=True)
    return nb, time.perf_counter() - start


def texts(nb) -> str:
    """Everything the notebook printed."""
    return "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))


def images(nb) -> int:
    """Number of figures in the outputs."""
    return sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))


def test_notebooks_found():
    assert [p.name[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04"], NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path: Path, kernel_dir: Path, warm_numba: None, record_property) -> None:
    nb, elapsed = execute(path, kernel_dir)
    record_property("runtime_s", round(elapsed, 1))
    print(f"{path.name}: {elapsed:.1f} s")
    assert images(nb) >= 3, "figures missing: %matplotlib inline must come after importing comparisons.plotting"
    assert elapsed < BUDGET, f"{path.name} took {elapsed:.0f} s; keep each notebook under a minute"


def test_engine_notebook_without_engines(kernel_dir: Path, warm_numba: None, hidden_engines: Path) -> None:
    path = next(p for p in NOTEBOOKS if p.name.startswith("03_"))
    nb, _ = execute(path, kernel_dir, extra_path=(hidden_engines,))
    out = texts(nb)
    for engine in ("exudyn", "exudyn-stiction", "pymunk-ring", "pymunk-tangent"):
        assert f"{engine}: not available" in out, out[:2000]
    assert "No engine is installed here" in out


def test_kernel_is_this_interpreter(kernel_dir: Path) -> None:
    import json

    spec = json.loads((kernel_dir / KERNEL / "kernel.json").read_text())
    assert spec["argv"][0] == sys.executable
