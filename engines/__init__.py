"""Engine adapters: the journal-in-bearing contact in general-purpose engines.

Adapters are found through the entry-point group ``bearing_crosscheck.engines`` (engine name
-> ``module:Class``).  The built-in ones (``exudyn_adapter``, ``pymunk_adapter``) are
registered the same way, in this project's ``pyproject.toml``, so another package adds an
engine by declaring an entry point in its own metadata, never by editing this one.  Loading an
entry point imports the adapter's module only, which imports its engine on first use: a
missing engine package disables that engine alone, and its class's ``requires`` says how to
install it.  The contract an adapter meets is written in `engines.base`.

May import: the problem's types from `analytic` (`Case`, `Trajectory`, errors), never its
equations (import-linter holds it: an engine that borrowed the reference's physics would no
longer be an independent check).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import metadata

GROUP = "bearing_crosscheck.engines"


@lru_cache(maxsize=1)
def entry_points() -> dict[str, metadata.EntryPoint]:
    """Every registered engine by name, sorted by name (the first registration of a name wins)."""
    found: dict[str, metadata.EntryPoint] = {}
    for ep in metadata.entry_points(group=GROUP):
        found.setdefault(ep.name, ep)
    return dict(sorted(found.items()))


def names() -> list[str]:
    """The registered engine names, sorted."""
    return list(entry_points())


def setting_unit(engine: str, setting: str) -> str | None:
    """The SI unit of `engine`'s numerical `setting` ("" for a pure number; None: not a registered
    engine, or not a numerical setting of it)."""
    ep = entry_points().get(engine)
    if ep is None:
        return None
    from .base import setting_units

    try:
        return setting_units(ep.load()).get(setting)
    except Exception:  # an adapter that does not load is reported where it runs
        return None
