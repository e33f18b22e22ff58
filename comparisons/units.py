"""Case files: TOML with units, read once with pint into an SI `Case`.

Dimensional values are strings with units (``"1.002 in"``, ``"10 lbf"``,
``"1 lbf*in*s**2"``, ``"45 deg"``); dimensionless ones may be plain numbers.  Tables
group keys for readability only: key names are flat and unique.  The
``[engines.<name>]`` tables hold engine-native numerical settings, converted to SI
magnitudes where they carry units.  Every problem is reported as a one-line
`CaseError` naming the field.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

from analytic.case import DIMENSIONS, Case
from analytic.errors import CaseError
import engines

from . import quantities

CASES_DIR = Path(__file__).parent / "cases"
_META_KEYS = ("name", "source")


@lru_cache(maxsize=1)
def registry():
    """The pint unit registry (created on first use: pint is slow to start).  Its parsed definitions are kept
    in pint's own cache folder (the user's cache directory, keyed by the definition files' content): ~15 ms
    instead of ~0.25 s at every start; without a writable cache folder, parsed as before."""
    import pint

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # no cache folder (read-only home, flexcache missing): the same registry, parsed
        return pint.UnitRegistry()


def builtin_cases() -> list[str]:
    """Names of the case files shipped in comparisons/cases/."""
    return sorted(p.stem for p in CASES_DIR.glob("*.toml"))


def to_si(key: str, value: Any, dimension: str | None, unit: str | None) -> float:
    """One value to an SI float, checked against `dimension` (None: any dimension)."""
    if isinstance(value, bool):
        raise CaseError(key, f"expected a number or a quantity string, got {value!r}")
    if isinstance(value, (int, float)):
        # an angle is dimensionless to pint, but a bare 45 is far more often degrees than radians
        if dimension not in (None, "") or (unit == "rad" and value != 0):
            raise CaseError(key, f"{value!r} needs a unit, e.g. \"{value} {_example_unit(unit)}\"")
        return float(value)
    memo_unit = unit if dimension is not None else quantities.BASE_UNITS
    if isinstance(value, str) and (known := quantities.recall(value, memo_unit)) is not None:
        return known  # converted (and checked) the same way at an earlier run
    ureg = registry()
    if hasattr(value, "dimensionality"):  # a pint Quantity passed from Python
        quantity = value
    elif isinstance(value, str):
        try:
            quantity = ureg.Quantity(value.strip())
        except Exception as exc:  # pint raises several types for bad strings
            example = "2e-4 s" if unit is None else ("0.5" if unit in ("", "1") else f"1.5 {_example_unit(unit)}")
            raise CaseError(key, f"cannot read {value!r} as a quantity ({type(exc).__name__}); write e.g. \"{example}\"") from None
    else:
        raise CaseError(key, f"expected a number or a quantity string, got {type(value).__name__}")
    if not isinstance(quantity, ureg.Quantity):
        quantity = ureg.Quantity(float(quantity))
    if dimension is not None:
        expected = ureg.Quantity(1, unit)
        if quantity.dimensionality != expected.dimensionality:
            example = f"e.g. {_example_unit(unit)}" if unit else "a pure number"
            raise CaseError(key, f"{value!r} has dimension {quantity.dimensionality}, expected {expected.dimensionality} ({example})")
        magnitude = quantity.to(unit).magnitude
    else:
        magnitude = quantity.to_base_units().magnitude
    try:
        magnitude = float(magnitude)
    except (TypeError, ValueError):
        raise CaseError(key, f"{value!r} is not a single number") from None
    if not math.isfinite(magnitude):
        raise CaseError(key, f"must be finite, got {value!r}")
    if isinstance(value, str):
        quantities.remember(value, memo_unit, magnitude)
    return magnitude


def engine_setting(key: str, value: Any) -> Any:
    """An engine setting (`key` = ``engines.<engine>.<setting>``): a quantity to SI in the unit the
    adapter's ``setting_units`` gives (a quantity for a setting without a unit is an error), a plain
    number as SI; booleans and words (``true``, ``bristle``) as given, for the engine to check
    against the type of its default."""
    if isinstance(value, (bool, int, float)):
        return value
    if isinstance(value, str) and value.strip().isidentifier():
        return value.strip()
    try:
        return float(value)  # a bare number (also as text, from --set or --param): SI
    except (TypeError, ValueError):
        pass
    engine, setting = key.split(".")[-2:] if key.count(".") >= 1 else ("", key)
    unit = engines.setting_unit(engine, setting)
    if unit is None:
        raise CaseError(key, f"{value!r}: {setting} is not a numerical setting of {engine or 'an engine'} with a unit; "
                        "give a plain number or a word")
    return to_si(key, value, unit, unit)


def _example_unit(unit: str | None) -> str:
    return {"m": "in", "N": "lbf", "m/s**2": "m/s**2", "kg*m**2": "lbf*in*s**2", "m/s": "in/s", "rad": "deg",
            "rad/s": "rad/s", "N*m": "in*lbf", "N*m/rad": "in*lbf/rad", "N*m*s/rad": "lbf*in*s/rad",
            "Pa*s": "Pa*s"}.get(unit or "", unit or "")


def flatten(data: Mapping[str, Any], where: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """Flat case keys and the engines tables of a parsed TOML document."""
    flat: dict[str, Any] = {}
    tables: dict[str, dict[str, Any]] = {}
    for key, value in data.items():
        if key == "tolerances":  # read by `load_tolerances`, not part of the Case
            if not isinstance(value, dict):
                raise CaseError("tolerances", "expected a [tolerances] table (metric = tolerance)")
            continue
        if key == "run":  # read by `load_run`, not part of the Case
            if not isinstance(value, dict) or set(value) - {"t_end", "models", "reference"}:
                raise CaseError("run", "expected a [run] table with t_end (e.g. t_end = \"60 s\"), models (the one-angle "
                                "models that apply) and a [run.reference] table of the reference model's options")
            continue
        if key == "engines":
            if not isinstance(value, dict) or not all(isinstance(v, dict) for v in value.values()):
                raise CaseError("engines", "expected [engines.<name>] tables of settings")
            tables = {name: dict(table) for name, table in value.items()}
        elif isinstance(value, dict):
            for sub, v in value.items():
                if isinstance(v, dict):
                    raise CaseError(f"{key}.{sub}", "tables nest one level only; case keys are flat")
                if sub in flat:
                    raise CaseError(sub, f"given twice in {where}")
                flat[sub] = v
        else:
            if key in flat:
                raise CaseError(key, f"given twice in {where}")
            flat[key] = value
    return flat, tables


def build_case(flat: Mapping[str, Any], tables: Mapping[str, Mapping[str, Any]], name: str) -> Case:
    """Check keys, convert values and build the validated `Case`."""
    known = set(DIMENSIONS) | set(_META_KEYS)
    for key in flat:
        if key not in known:
            hint = difflib.get_close_matches(key, sorted(known), n=1)
            raise CaseError(key, "unknown case key" + (f"; did you mean {hint[0]!r}?" if hint else ""))
    missing = [k for k in DIMENSIONS if k not in flat]
    if missing:
        raise CaseError(missing[0], f"missing (a case needs all of: {', '.join(DIMENSIONS)})")
    values = {key: to_si(key, flat[key], *DIMENSIONS[key]) for key in DIMENSIONS}
    known = engines.names()
    for engine in tables:
        if engine not in known:
            hint = difflib.get_close_matches(engine, known, n=1)
            raise CaseError(f"engines.{engine}", "no engine of that name" + (f"; did you mean {hint[0]!r}?" if hint else "")
                            + f"; engines: {', '.join(known)} (the reference models take no case settings)")
    settings = {engine: {k: engine_setting(f"engines.{engine}.{k}", v) for k, v in table.items()} for engine, table in tables.items()}
    try:
        return Case(**values, name=str(flat.get("name", name)), source=str(flat.get("source", "")), engines=settings)
    except CaseError as exc:
        given = flat.get(exc.field)
        raise CaseError(exc.field, f"{str(exc).split(': ', 1)[1]} (given {given!r})") from None


def read_case_file(path: Path) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    """Parse a case file into (flat keys, engines tables)."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise CaseError("case", f"{path.name} is not a text (UTF-8) TOML file") from None
    except FileNotFoundError:
        raise CaseError("case", f"no case file {str(path)!r}; built-in cases: {', '.join(builtin_cases())}") from None
    except OSError as exc:
        raise CaseError("case", f"cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError("case", f"{path.name} is not valid TOML: {exc}") from None
    return flatten(data, path.name)


def load_case(case: str | Path = "paper", **overrides: Any) -> Case:
    """A built-in case by name, or a case file by path, with keyword overrides.

    Overrides use the case keys (``bearing_radius="1.01 in"``) or ``"<engine>.<setting>"``
    for an engine setting (pass those through a dict: ``**{"pymunk-ring.segments": 720}``).

    >>> load_case("paper", bearing_radius="1.01 in").bearing_radius
    0.025654
    """
    path = Path(case)
    if path.suffix != ".toml" and not path.exists():
        if str(case) not in builtin_cases():
            hint = difflib.get_close_matches(str(case), builtin_cases(), n=1)
            raise CaseError("case", f"unknown case {str(case)!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
                            + f"; built-in: {', '.join(builtin_cases())}, or give a path to a .toml file")
        path = CASES_DIR / f"{case}.toml"
    flat, tables = read_case_file(path)
    for key, value in overrides.items():
        if "." in key:
            engine, setting = key.split(".", 1)
            tables.setdefault(engine, {})[setting] = value
        else:
            flat[key] = value
    return build_case(flat, tables, path.stem)


@dataclass(frozen=True)
class RunSpec:
    """How a case file asks to be run: its simulated time (None: the command's default), the reference
    models besides the reference that apply to the regime (None: not said), and the reference model's
    options for the regime (e.g. ``eps_limit = true``)."""

    t_end: float | None = None
    models: tuple[str, ...] | None = None
    reference: Mapping[str, Any] = field(default_factory=dict)


def _case_path(case: str | Path) -> Path:
    path = Path(case)
    if path.suffix != ".toml" and not path.exists():
        load_case(case)  # the one-line error for an unknown name
        path = CASES_DIR / f"{case}.toml"
    return path


def load_run(case: str | Path | Case = "paper") -> RunSpec:
    """The ``[run]`` table of a case file: ``t_end`` in SI, ``models`` and the ``[run.reference]`` options.

    >>> load_run("long-run").t_end, load_run("long-run").reference
    (60.0, {'eps_limit': True})
    """
    if not isinstance(case, (str, Path)):
        return RunSpec()
    path = _case_path(case)
    try:
        table = tomllib.loads(path.read_text(encoding="utf-8-sig")).get("run", {})
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise CaseError("case", f"cannot read {str(path)!r}: {exc}") from None
    t_end = None
    if "t_end" in table:
        t_end = to_si("run.t_end", table["t_end"], "[time]", "s")
        if not t_end > 0:
            raise CaseError("run.t_end", f"must be a positive time, got {table['t_end']!r}")
    reference = table.get("reference", {})
    if not isinstance(reference, dict):
        raise CaseError("run.reference", "expected a [run.reference] table of the reference model's options")
    models = table.get("models")
    if models is not None and not (isinstance(models, list) and all(isinstance(m, str) for m in models)):
        raise CaseError("run.models", f"expected a list of model names, got {models!r}")
    return RunSpec(t_end, None if models is None else tuple(models), dict(reference))


def load_tolerances(case: str | Path = "paper", units: Mapping[str, str] | None = None) -> dict[str, dict[str, float]]:
    """The ``[tolerances]`` table of a case file, converted once to the metrics' units.

    Returns ``{"*": {metric: value}, "<model>": {metric: value}}``: top-level keys apply
    to every model and ``[tolerances.<model>]`` sub-tables to one.  A value is a number
    (in the metric's unit) or a quantity string (``"0.1 deg"``) converted with pint to
    ``units[metric]``.  A case given as a `Case` object or without a table gives ``{}``.

    >>> load_tolerances("paper")
    {}
    """
    if not isinstance(case, (str, Path)):
        return {}
    path = _case_path(case)
    try:
        table = tomllib.loads(path.read_text()).get("tolerances", {})
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise CaseError("case", f"cannot read {str(path)!r}: {exc}") from None
    if not isinstance(table, dict):
        raise CaseError("tolerances", "expected a [tolerances] table (metric = tolerance)")
    units = dict(units or {})
    out: dict[str, dict[str, float]] = {}

    def convert(where: str, metric: str, value: Any) -> float:
        if units and metric not in units:
            hint = difflib.get_close_matches(metric, sorted(units), n=1)
            raise CaseError(where, "unknown metric" + (f"; did you mean {hint[0]!r}?" if hint else ""))
        unit = units.get(metric)
        if isinstance(value, bool):
            raise CaseError(where, f"expected a number or a quantity string, got {value!r}")
        if isinstance(value, (int, float)):
            number = float(value)
        elif isinstance(value, str):
            pint_unit = {"%": "percent", "count": "dimensionless", "1": "dimensionless", "": "dimensionless"}.get(unit or "", unit)
            number = quantities.recall(value, pint_unit)
            if number is None:
                try:
                    number = float(registry().Quantity(value.strip()).to(pint_unit).magnitude)
                except Exception as exc:  # pint raises several types
                    raise CaseError(where, f"cannot read {value!r} in {unit or 'a plain number'} ({type(exc).__name__})") from None
                quantities.remember(value, pint_unit, number)
        else:
            raise CaseError(where, f"expected a number or a quantity string, got {type(value).__name__}")
        if not math.isfinite(number) or number < 0:
            raise CaseError(where, f"must be a finite non-negative number, got {value!r}")
        return number

    for key, value in table.items():
        if isinstance(value, dict):
            out[key] = {m: convert(f"tolerances.{key}.{m}", m, v) for m, v in value.items()}
        else:
            out.setdefault("*", {})[key] = convert(f"tolerances.{key}", key, value)
    return out
