"""Draw the layers of bearing-crosscheck from its own imports: ``python docs/architecture.py``.

Every module is put in the room of its job (the rooms and their floors are `ROOMS`, the same
layers import-linter holds, ``pyproject.toml``); the import graph (grimp, import-linter's own)
is folded onto the rooms: how many module imports go from each room to each other room.
Writes ``docs/architecture.png`` (the picture in the README) and ``docs/architecture.json``
(the rooms' modules and their imports; ``tests/test_architecture.py`` checks that it matches the
code, so the picture cannot go stale).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

#: (room, module prefixes, floor): floors from the top, rooms on one floor import nothing of each other.
ROOMS = [
    ("cli", ["comparisons.cli", "comparisons"], 0),
    ("sweeps", ["comparisons.sweeps"], 1),
    ("report", ["comparisons.report"], 2),
    ("regression", ["comparisons.regression"], 2),
    ("run", ["comparisons.run"], 3),
    ("metrics", ["comparisons.metrics"], 3),
    ("units", ["comparisons.units", "comparisons.quantities"], 4),
    ("plotting", ["comparisons.plotting"], 4),
    ("formatting", ["comparisons.formatting"], 4),
    ("engines", ["engines"], 5),
    ("analytic.runners", ["analytic.runners"], 6),
    ("analytic.solver", ["analytic.solver"], 7),
    ("analytic.equations", ["analytic.equations"], 8),
    ("analytic types", ["analytic.case", "analytic.trajectory", "analytic.errors", "analytic"], 9),
]
JOBS = {
    "cli": "the command line", "sweeps": "parameter sweeps, local or Dask", "report": "the validation report",
    "regression": "baselines, check, matrix", "run": "registry, runner, provenance", "metrics": "discrepancy metrics",
    "units": "case files with units", "plotting": "shared figures", "formatting": "numbers and tables",
    "engines": "adapters (entry points)", "analytic.runners": "reference runs", "analytic.solver": "DOP853 + events",
    "analytic.equations": "one module per model", "analytic types": "Case, Trajectory, errors",
}
LEFT_OUT = ("analytic.derivation",)  # test-only


def room_of(module: str) -> str | None:
    """The room a module belongs to: the longest matching prefix."""
    best = None
    for room, prefixes, _ in ROOMS:
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and (best is None or len(prefix) > len(best[1])):
                best = (room, prefix)
    return best[0] if best else None


def graph() -> dict:
    """The rooms with their modules and the arrows between rooms, from the import graph."""
    import grimp

    g = grimp.build_graph("analytic", "engines", "comparisons")
    modules = sorted(m for m in g.modules if not m.startswith(LEFT_OUT))
    rooms: dict[str, list[str]] = {room: [] for room, _, _ in ROOMS}
    for m in modules:
        rooms[room_of(m)].append(m)
    links: dict[tuple[str, str], int] = {}
    for m in modules:
        for dep in g.find_modules_directly_imported_by(m):
            a, b = room_of(m), room_of(dep)
            if dep.startswith(LEFT_OUT) or a == b or b is None:
                continue
            links[(a, b)] = links.get((a, b), 0) + 1
    return {"rooms": rooms, "links": [[a, b, n] for (a, b), n in sorted(links.items())]}


def draw(data: dict, path: Path) -> None:
    """Left: the floors, each room with its job and size; right: which room imports which (a cell per
    pair, the number of module imports in it), rooms in floor order, so that a layered house leaves the
    triangle below the diagonal empty."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyBboxPatch

    names = [room for room, _, _ in ROOMS]
    counts = {tuple(a): n for *a, n in data["links"]}
    fig, (left, right) = plt.subplots(1, 2, figsize=(14, 7.2), gridspec_kw={"width_ratios": [1.0, 1.15]})
    colours = {"comparisons": "#dbe9f6", "engines": "#fde7c8", "analytic": "#dff0d8"}

    def package(room: str) -> str:
        return "analytic" if room.startswith("analytic") else "engines" if room == "engines" else "comparisons"

    floors: dict[int, list[str]] = {}
    for room, _, floor in ROOMS:
        floors.setdefault(floor, []).append(room)
    width, height = 3.1, 0.7
    for floor, rooms in floors.items():
        span = len(rooms) * (width + 0.25) - 0.25
        for k, room in enumerate(rooms):
            x, y = -span / 2 + k * (width + 0.25), -floor
            left.add_patch(FancyBboxPatch((x, y - height / 2), width, height, boxstyle="round,pad=0.02",
                                          fc=colours[package(room)], ec="0.3", lw=1.0))
            n = len(data["rooms"][room])
            left.text(x + width / 2, y + 0.12, room, ha="center", va="center", fontsize=9.5, weight="bold")
            left.text(x + width / 2, y - 0.17, f"{JOBS[room]} ({n})", ha="center", va="center", fontsize=7, color="0.25")
    left.set_xlim(-5.2, 5.2)
    left.set_ylim(-max(floors) - 0.6, 0.6)
    left.set_axis_off()
    left.set_title("floors: a room imports only rooms below it", fontsize=10)
    n = len(names)
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            c = counts.get((a, b), 0)
            fc = "#3b6ea5" if c else ("#f4f4f4" if j < i else "white")
            right.add_patch(plt.Rectangle((j, n - 1 - i), 1, 1, fc=fc, ec="0.85", lw=0.5))
            if c:
                right.text(j + 0.5, n - 0.5 - i, str(c), ha="center", va="center", fontsize=7, color="white")
    right.plot([0, n], [n, 0], color="0.6", lw=0.8, ls=":")
    right.set_xlim(0, n)
    right.set_ylim(0, n)
    right.set_xticks([k + 0.5 for k in range(n)], names, rotation=90, fontsize=8)
    right.set_yticks([n - 0.5 - k for k in range(n)], names, fontsize=8)
    right.set_aspect("equal")
    right.set_title("row imports column (number of module imports):\nnothing in the grey triangle, no room imports one above it", fontsize=10)
    fig.suptitle("bearing-crosscheck by job: drawn from its own imports by docs/architecture.py", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=85)
    plt.close(fig)


def main() -> int:
    sys.path.insert(0, str(REPO))
    data = graph()
    (HERE / "architecture.json").write_text(json.dumps(data, indent=1) + "\n")
    draw(data, HERE / "architecture.png")
    print(f"{len(data['links'])} room-to-room imports between {len(ROOMS)} rooms: docs/architecture.png, docs/architecture.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
