"""Fixtures shared by every test folder."""

from importlib import metadata

import pytest

import engines
from comparisons.run import registry


def _clear_caches() -> None:
    registry.adapter_class.cache_clear()
    registry.get.cache_clear()


@pytest.fixture
def register_engines(monkeypatch):
    """``register_engines({name: "module:Class"})`` adds adapters to the entry-point group
    ``bearing_crosscheck.engines`` for this test only, as another package's metadata would."""
    def register(mapping):
        found = dict(engines.entry_points())
        found.update({name: metadata.EntryPoint(name, value, engines.GROUP) for name, value in mapping.items()})
        monkeypatch.setattr(engines, "entry_points", lambda: dict(sorted(found.items())))
        _clear_caches()

    yield register
    _clear_caches()
