"""The numba cache directory is keyed by every module the compiled kernels come from, wherever it sits:
numba itself notices a change of a function's own file only, not of a function it calls elsewhere."""

import shutil
from pathlib import Path

import analytic

PACKAGE = Path(analytic.__file__).parent


def _copy(tmp_path: Path) -> Path:
    root = tmp_path / "analytic"
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__"))
    return root


def test_an_unchanged_copy_has_the_same_key(tmp_path):
    assert analytic._numba_cache_dir(_copy(tmp_path)) == analytic._numba_cache_dir()


def test_changing_only_an_equation_module_misses_the_cache(tmp_path):
    root = _copy(tmp_path)
    before = analytic._numba_cache_dir(root)
    with open(root / "equations" / "dahl.py", "a") as f:
        f.write("\n# a comment, nothing else\n")
    assert analytic._numba_cache_dir(root) != before


def test_every_module_with_compiled_code_is_in_the_key(tmp_path):
    root = _copy(tmp_path)
    compiled = [p for p in root.rglob("*.py") if "@njit" in p.read_text()]
    assert {p.relative_to(root).as_posix() for p in compiled} >= {
        "equations/coulomb.py", "equations/dahl.py", "equations/friction_circle.py", "equations/viscous.py",
        "equations/pendulum.py", "solver/dispatch.py", "solver/dop853.py"}
    for path in compiled:
        before = analytic._numba_cache_dir(root)
        path.write_text(path.read_text() + "\n")
        assert analytic._numba_cache_dir(root) != before, path
