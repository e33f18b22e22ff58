"""The picture of the layers (docs/architecture.png, README) is the code's: its data, docs/architecture.json,
is what the import graph gives today, and every import points down a floor."""

import importlib.util
import json
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("architecture", REPO / "docs" / "architecture.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_picture_is_drawn_from_the_imports_of_today():
    arch = _script()
    committed = json.loads((REPO / "docs" / "architecture.json").read_text())
    assert arch.graph() == committed, "the layers changed: run `python docs/architecture.py` and commit the picture"


def test_every_import_goes_down_a_floor_and_every_module_has_a_room():
    arch = _script()
    data = arch.graph()
    floor = {room: f for room, _, f in arch.ROOMS}
    upward = [(a, b) for a, b, _ in data["links"] if floor[a] >= floor[b]]
    assert not upward
    assert all(modules for modules in data["rooms"].values())
