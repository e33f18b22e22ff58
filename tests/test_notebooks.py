"""The notebooks run top to bottom: each jupytext script in notebooks/ is converted in memory
and executed with nbclient; any cell error fails the test (see notebooks/README.md).

The kernel is the Python running the tests (a kernelspec written to a temporary directory
with ``sys.executable``, so no installed or user kernelspec is involved), started in
notebooks/ with the repository on PYTHONPATH, so the working tree is what runs.  The numba
kernels are compiled once before the first notebook (a cold cache costs ~40 s, which is
not the notebooks' time).  Notebook 3 runs a second time with the engine packages hidden,
to check that it still runs, with a note, where an engine is unavailable.

Each notebook runs once per session (`executed`); each gets one extra cell at the
end, a *probe* that prints, as JSON, the values their text quotes or argues from (the notebook's
own variables), and the ``test_*_text`` tests check every statement of the Markdown against them:
a statement the outputs contradict fails here.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import sys
import time
from pathlib import Path

import pytest

from tests.kernel_replies import poll_kernel_replies_in_short_steps

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

pytestmark = pytest.mark.slow  # about a minute and a half in all (still part of CI)

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py"))
KERNEL = "bearing-crosscheck-tests"
CELL_TIMEOUT = 120  # s per cell
BUDGET = 120  # s per notebook: twice the one-minute target, so a loaded CI machine does not fail it
ENGINE_PACKAGES = ("exudyn", "pymunk", "mujoco")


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


PROBE_MARK = "<<probe>>"


def execute(path: Path, kernel_dir: Path, extra_path: tuple[Path, ...] = (), probe: str | None = None):
    """Run the notebook at `path` in a fresh kernel; returns (the executed notebook, its wall time).
    With `probe` (a Python expression over the notebook's variables), one more cell at the end prints
    it as JSON (`probed` reads it back).  Raises nbclient's CellExecutionError on the first failing cell."""
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from jupyter_core.utils import run_sync

    nb = jupytext.read(path)
    if probe is not None:
        nb.cells.append(nbformat_v4().new_code_cell(
            "import json as _json\n"
            "def _plain(o):\n"
            "    return o.tolist() if hasattr(o, 'tolist') else float(o)\n"
            f"print({PROBE_MARK!r} + _json.dumps({probe}, default=_plain))"))
    poll_kernel_replies_in_short_steps()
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


def nbformat_v4():
    import nbformat

    return nbformat.v4


def probed(nb) -> dict:
    """The probe cell's values (see `execute`)."""
    out = "".join(o.get("text", "") for o in nb.cells[-1].get("outputs", []))
    assert PROBE_MARK in out, out[-2000:]
    return json.loads(out.split(PROBE_MARK, 1)[1])


def markdown(nb) -> str:
    """All Markdown text of the notebook."""
    return "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")


def texts(nb) -> str:
    """Everything the notebook printed."""
    return "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))


def images(nb) -> int:
    """Number of figures in the outputs."""
    return sum("image/png" in o.get("data", {}) for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))


def test_notebooks_found():
    assert [p.name[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04"], NOTEBOOKS


# What the probe cell prints for each notebook (Python over the notebook's own variables): the numbers its
# text quotes or argues from.  Keep the names in step with the notebooks.
PROBES = {
    "01": """dict(
        counts=counts, failed=len(failed), first_kind=log[0]["kind"],
        n_release=release.normal_force[0] / MG, q1_overshoot=release.q1[i_q1] * DEG, t_overshoot=release.t[i_q1],
        q1_settled=settled.mean() * DEG, n_peak=release.normal_force[i_n] / MG, centripetal=centripetal / case.gravity,
        offset_plus=offset[sliding & (np.sign(tr.slip) == 1)].mean(), offset_minus=offset[sliding & (np.sign(tr.slip) == -1)].mean(),
        phi=math.degrees(math.atan(case.mu_kinetic)), f_measured=f_measured, f1=f1, n_slow_max=n_slow.max() / MG, n_bottom=n_bottom,
        per_end=per_end, long_start=long_start, long_end=long_end, n_phases=n_phases, longer=longer, shorter=shorter,
        side=[1.0 if q > 0 else -1.0 for q in ends.q2], chatter_periods=chatter_periods,
        residual=np.max(np.abs(residual)), projection=tr.meta["projection_energy_loss"], lost=lost[-1], work=-tr.friction_work[-1],
        eig_fast=fast_mode, eig_slow=slow, w0=w0, launch=np.median(launch), rms=rms,
        periods_per_half_swing=metrics.motion_summary(case, tr)["q1_frequency_hz"] * np.mean(np.diff(ends.t)),
        predicted_loss=predicted * DEG, mean_loss=metrics.motion_summary(case, tr)["mean_loss_per_half_swing_deg"],
        amplitudes=np.abs(ends.q2) * DEG, above_mg_share=above_mg_share,
        release_rolls=release_rolls, release_failed=release_failed, amplitude_factor=amplitude_factor,
        predicted_factor=predicted * amplitude_factor.mean() * DEG,
        predicted_effective=2 * effective / (MG * case.arm_length) * amplitude_factor.mean() * DEG)""",
    "02": """dict(
        steps=steps, q2_difference=q2_difference, rho_exact=rho_exact, rho_paper=case.mu_kinetic * case.journal_radius,
        final={n: float(a[-1] * DEG) for n, (t, a) in ends.items()},
        largest={n: float(np.max(np.abs(a[:a_ref.size] - a_ref[:a.size])) * DEG) for n, (t, a) in ends.items()},
        loss_first={n: float(-np.diff(a)[0] * DEG) for n, (t, a) in ends.items()},
        loss_last={n: float(-np.diff(a)[-1] * DEG) for n, (t, a) in ends.items()},
        X_max=X[first].max(), ratio_min=ratio[first].min(), ratio_median=np.median(ratio[first]),
        slow_limit=np.abs(vp.q2dot[moving][first][ratio[first] > 1]).max(), q_max=np.abs(vp.q2dot[moving][first]).max(),
        sliding_ratio=np.median(np.abs(w.friction_torque[w.phase == 'sliding']) / (case.journal_radius * w.normal_force[w.phase == 'sliding'])),
        rolling_min=opposing[rolling].min(), fn_min=ratio_fn.min(), fn_max=ratio_fn.max(), mu_s=case.mu_static, mu_k=case.mu_kinetic,
        dahl_min=dahl_opposing.min(), dahl_negative_ms=1e3 * np.sum(dahl_opposing < 0) * metrics.sampling_step(wd) / 2,
        tau_paper=case.dahl_saturation_torque, c_paper=case.viscous_coefficient, quasi_static=quasi_static, effective=effective,
        tau_fit=tau_fit, c_fit=c_fit, c_energy=c_energy,
        residual={f"{k[0]} {k[1]}": v for k, v in residual.items()}, fc_largest=fc_diff.max(),
        loss_ref=loss_ref, fc_loss=np.mean(-np.diff(fc)) * DEG,
        factor=math.exp(-c_fit * math.pi / (2 * I * omega)), fit_ratios=a_fit[1:] / a_fit[:-1],
        torque_ends=torque_ends, torque_bottom=torque_bottom, amplitude_factor=amplitude_factor,
        loss_effective=loss_effective.mean(), loss_measured=loss_measured.mean(),
        loss_small_swing=2 * effective / (MG * case.arm_length) * DEG, factor_drop=factor_drop)""",
    "04": """dict(
        clearances=CLEARANCES, phi_s=phi_s, mu={k: v for k, v in FRICTION.items()},
        per_end_median={k: [float(np.median(s["rolls"]["per_end"])) for (kk, c), s in sweep.items() if kk == k] for k in FRICTION},
        per_end_mean={k: [s["summary"]["mean_rolling_per_swing_end_ms"] for (kk, c), s in sweep.items() if kk == k] for k in FRICTION},
        long_median={k: [float(np.median(s["rolls"]["duration"])) for (kk, c), s in sweep.items() if kk == k] for k in FRICTION},
        final={k: [s["summary"]["final_amplitude_deg"] for (kk, c), s in sweep.items() if kk == k] for k in FRICTION},
        slopes=slopes, estimate_medians=estimate_medians,
        single={k: np.concatenate([s["rolls"]["duration"] / s["estimate"] for (kk, c), s in sweep.items() if kk == k]) for k in FRICTION},
        early={f"{k} {c}": s["rolls"]["early"] for (k, c), s in sweep.items()},
        back={f"{k} {c}": s["rolls"]["q1_back"] for (k, c), s in sweep.items()},
        net={f"{k} {c}": s["rolls"]["q1_net"] for (k, c), s in sweep.items()},
        ratio_start={f"{k} {c}": s["rolls"]["ratio_start"] for (k, c), s in sweep.items()},
        turn_error={f"{k} {c}": v for (k, c), v in turn_error.items()},
        refined_error={f"{k} {c}": v for (k, c), v in refined_error.items()},
        away={f"{k} {c}": v for (k, c), v in away.items()},
        formula_deviation=formula_deviation, periods=periods, period_slopes=period_slopes, roll_slopes=roll_slopes,
        f_bottom_paper=sweep["paper", CLEARANCES[0]]["f_bottom"], load_paper=sweep["paper", CLEARANCES[0]]["load"] / paper.weight,
        mean_paper=mean_paper, mean_wide=mean_wide, back_formula=back_formula[before], back_measured=rolls["q1_back"][before],
        phi_k=phi_k, report_check={str(k): v for k, v in report_check.items()}, report_same=same, report_with_release=with_release,
        phase_stats={f"{k} {c}": {n: x for n, x in p.items()} for (k, c), p in phase_stats.items()},
        rolls_mean={k: [1e3 * float(np.mean(s["rolls"]["per_end"])) for (kk, c), s in sweep.items() if kk == k] for k in FRICTION},
        ends_counted={k: [[s["summary"]["swing_ends"], int(s["rolls"]["t"].size)] for (kk, c), s in sweep.items() if kk == k] for k in FRICTION})""",
    "03": """dict(
        names=NAMES, against={l: a for l, (t, a) in runs.items()}, failed=failed,
        amp_passed={l: table[l]["swing_amplitude_error"].passed for l in table},
        ring=ring_facts, finer={str(k): v for k, v in finer.items()},
        per_half=per_half, decay={l: [list(x) for x in d] for l, d in decay.items()}, loss_per_half=loss_per_half,
        half=HALF, win=WIN, window=WINDOW, ref_windows=chatter_rms(ref["one mu"], WIN, sliding_mask(ref["one mu"])),
        study={f"{n} {f}": v for (n, f), v in study.items()}, trend=trend,
        stiffness={str(f): {k: v for k, v in x.items() if k != "tr"} for f, x in stiffness.items()},
        bounce={p: {k: v for k, v in x.items() if k != "tr"} for p, x in bounce.items()},
        bounce_ref_max=globals().get("bounce_ref_max"),
        hold={l: {k: v for k, v in x.items() if k != "tr"} for l, x in hold.items()}, slide=slide, kinetic_angle=kinetic_angle,
        hold_ref_end={a: float(r.q1[-1] * DEG) for a, r in hold_ref.items()},
        hold_ref_slip=float(np.max(np.abs(hold_ref["paper"].slip))),
        hold_ref_facts=hold_ref_facts, q2_slide=q2_slide, lever=lever, eps_hold=hold_case.eps_roll,
        mean_loss=globals().get("mean_loss"), spread=globals().get("spread"), bouncing=BOUNCING,
        ring_hold_end=globals().get("end_ring"),
        rolling=rolling, gain_ref=gain_ref, recovered=recovered, amp_change=amp_change, two=TWO,
        period=period, dt0s=dt0s, n_peak=globals().get("n_peak"), mg=one_mu.weight,
        ref_slow_peak=float(np.max(metrics.slow_part(ref["one mu"].normal_force, 1e-4, f1)[(ref["one mu"].t > 0.1) & (ref["one mu"].t < HALF[1] - 0.1)])))""",
}


@pytest.fixture(scope="session")
def executed(kernel_dir: Path, warm_numba: None):
    """run(path) -> (executed notebook, wall time): each notebook once per session, with its probe cell."""
    cache: dict[Path, tuple] = {}

    def run(path: Path):
        if path not in cache:
            cache[path] = execute(path, kernel_dir, probe=PROBES.get(path.name[:2]))
        return cache[path]

    return run


def notebook(prefix: str) -> Path:
    return next(p for p in NOTEBOOKS if p.name.startswith(prefix))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path: Path, executed, record_property) -> None:
    nb, elapsed = executed(path)
    record_property("runtime_s", round(elapsed, 1))
    print(f"{path.name}: {elapsed:.1f} s")
    assert images(nb) >= 3, "figures missing: %matplotlib inline must come after importing comparisons.plotting"
    assert elapsed < BUDGET, f"{path.name} took {elapsed:.0f} s; keep each notebook under a minute"


def test_engine_notebook_without_engines(kernel_dir: Path, warm_numba: None, hidden_engines: Path) -> None:
    """Notebook 3 with every engine package hidden: each engine says it is skipped, each engine figure says
    it is not drawn (no blank figures), and only the reference's slider figure is drawn."""
    import engines

    path = next(p for p in NOTEBOOKS if p.name.startswith("03_"))
    nb, _ = execute(path, kernel_dir, extra_path=(hidden_engines,))
    out = texts(nb)
    for engine in engines.names():
        assert f"{engine}: not available" in out, out[:2000]
    assert "No engine is installed here" in out
    notes = re.findall(r"\[(.+?) not drawn: ", out)
    for figure in ("q2 - q2_ref", "first swing end against", "pymunk-ring's q1 and N", "chatter per window",
                   "Exudyn's stiffness study", "the work-precision plot", "MuJoCo's bounce and creep"):
        assert any(n.startswith(figure) for n in notes), (figure, notes)
    assert images(nb) == 1, "only the slider's default figure (the reference alone) is drawn without engines"


def test_kernel_is_this_interpreter(kernel_dir: Path) -> None:
    import json

    spec = json.loads((kernel_dir / KERNEL / "kernel.json").read_text())
    assert spec["argv"][0] == sys.executable


# --------------------------------------------------------------------------- what the text says
TEACHING = ("01", "02", "03", "04")


@pytest.mark.parametrize("prefix", TEACHING)
def test_notebook_teaches(prefix: str) -> None:
    """Learning goals, links (the report, the other notebooks), folded answers, and every slider in a cell of
    its own with the static-rendering note under it (checked on the source: no kernel needed)."""
    nb = jupytext.read(notebook(prefix))
    first = " ".join(c.source.replace("#", " ") for c in nb.cells[:1]).split()
    first = " ".join(first)
    assert "Learning goals" in first
    assert "reports/paper/report.md" in first and "Journal of Guidance, Control, and Dynamics" in first
    others = [p.name for p in NOTEBOOKS if not p.name.startswith(prefix)]
    text = markdown(nb)
    assert all(name in text for name in others), [name for name in others if name not in text]
    assert text.count("<details><summary>Answer</summary>") >= 2
    sliders = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and "interact(" in c.source]
    assert sliders, "no slider"
    for i in sliders:
        assert "fig = " not in nb.cells[i].source, "the default figure belongs in the cell above the slider"
        assert nb.cells[i + 1].cell_type == "markdown" and "static rendering" in nb.cells[i + 1].source
        assert nb.cells[i - 1].cell_type == "code" and "fig = " in nb.cells[i - 1].source or \
            nb.cells[i - 2].cell_type == "code" and "fig = " in nb.cells[i - 2].source


def test_journal_bearing_text(executed) -> None:
    """Notebook 1: every statement of its text against its own outputs."""
    nb, _ = executed(notebook("01"))
    v, text, source = probed(nb), markdown(nb), notebook("01").read_text()
    # the equations are written out, the misprints noted, one unit system
    for eq in ("\\tag{2}", "\\tag{3}", "\\tag{4}", "\\tag{6}", "\\tag{8}", "\\tag{9}", "\\tag{10}"):
        assert eq in text, eq
    assert text.count("*The paper prints*") >= 3 and "analytic/EQUATIONS.md" in text
    assert "uJ" not in source and "µJ" in source
    assert re.search(r"weight mg\s+44\.48 N", texts(nb))
    # the events: entries = starts + failed entries; transitions = break-aways + failed entries + the release
    c = v["counts"]
    assert c["rolling_entry"] == c["rolling_start"] + v["failed"] and v["failed"] >= 1
    assert c["transition_start"] == c["rolling_end"] + v["failed"] + 1 and v["first_kind"] == "transition_start"
    # the release: N far below mg, q1 overshoots the angle it settles at, N spikes, mostly centripetal
    assert v["n_release"] < 0.3
    assert 50 < v["q1_overshoot"] < 60 and v["t_overshoot"] < 0.005 and 40 < v["q1_settled"] < v["q1_overshoot"]
    assert 2.2 < v["n_peak"] < 2.8 and v["centripetal"] > 0.5 * v["n_peak"]
    # sliding sits a friction angle to one side; the chatter runs faster than f1; the load reaches about 1.5 mg
    assert v["offset_plus"] < 0 < v["offset_minus"]
    assert abs(abs(v["offset_plus"]) - v["phi"]) < 0.25 * v["phi"] and abs(abs(v["offset_minus"]) - v["phi"]) < 0.25 * v["phi"]
    assert v["f_measured"] > v["f1"]
    assert 1.4 < v["n_slow_max"] < 1.6 and abs(v["n_slow_max"] - v["n_bottom"]) < 0.05
    # every swing end rolls, for a few chatter periods
    per_end = v["per_end"][1:]
    assert min(per_end) > 0 and 2 < min(v["chatter_periods"]) and max(v["chatter_periods"]) < 5
    # the alternation: longer/shorter than both neighbours every other swing end for stretches, on one side then the other
    for ks in (v["longer"], v["shorter"]):
        steps = [b - a for a, b in itertools.pairwise(ks)]
        assert steps.count(2) >= 3, ks
    sides = [v["side"][k] for k in v["longer"]]
    assert len(set(sides)) == 2, "the longer rolls switch sides"
    assert set(v["longer"]).isdisjoint(v["shorter"])
    ends_moves = sum(abs(b - a) for a, b in zip(v["long_end"][1:], v["long_end"][2:]))
    start_moves = sum(abs(b - a) for a, b in zip(v["long_start"][1:], v["long_start"][2:]))
    assert ends_moves < 0.5 * start_moves, "the long roll's end hardly moves, its start does"
    # exercise 2: the longer rolls start earlier; the break-away launches a chatter as large as the chatter
    assert max(v["long_start"][k] for k in v["longer"]) < min(v["long_start"][k] for k in v["shorter"])
    assert 0.5 < v["launch"] / (v["rms"] * math.sqrt(2)) < 2 and 100 < v["periods_per_half_swing"] < 300
    # energy: closes to a fraction of a microjoule, and the remainder is the projection loss
    assert abs(v["lost"] - v["work"]) < 1e-6 and v["residual"] < 1e-6 and abs(v["residual"] - v["projection"]) < 0.05e-6
    # about a degree per half swing, almost linearly
    loss = [a - b for a, b in zip(v["amplitudes"], v["amplitudes"][1:])]
    assert 0.8 < v["mean_loss"] < 1.1 and max(loss) < 1.3 * min(loss)
    # exercises 1 and 3
    assert abs(v["eig_fast"] / v["f1"] - 1) < 0.005 and abs(v["eig_slow"] / (v["w0"] / (2 * math.pi)) - 1) < 0.005
    assert v["predicted_loss"] < v["mean_loss"] and v["above_mg_share"] > 0.5
    # exercise 3's large-amplitude factor: a few to ten per cent; with it and the effective torque the loss is met
    assert 1.02 < min(v["amplitude_factor"]) and max(v["amplitude_factor"]) < 1.12
    assert v["predicted_loss"] < v["predicted_factor"] < v["mean_loss"]
    assert abs(v["predicted_effective"] / v["mean_loss"] - 1) < 0.03
    # the release figure: one roll, swing end 0's rolling in the table; a failed entry before it
    assert len(v["release_rolls"]) == 1 and abs(1e3 * (v["release_rolls"][0][1] - v["release_rolls"][0][0]) - 1e3 * v["per_end"][0]) < 0.1
    assert len(v["release_failed"]) >= 1 and max(v["release_failed"]) < v["release_rolls"][0][0]
    # J is the pendulum's centroidal inertia; time axes of the zooms in ms
    assert "centroidal inertia" in text and "journal's own inertia" not in text and source.count("as_ms(fig)") >= 2


def claim_verdicts() -> dict[str, str]:
    """claim -> verdict from the committed report's claims table (reports/paper/report.md)."""
    out = {}
    for line in (ROOT / "reports" / "paper" / "report.md").read_text().splitlines():
        cells = [c.strip() for c in line.replace("\\|", "/").strip().strip("|").split("|")]  # \| is a pipe inside a cell
        if len(cells) == 5 and cells[3] in ("holds", "does not hold"):
            out[cells[0]] = cells[3]
    return out


def test_four_friction_models_text(executed) -> None:
    """Notebook 2: every statement of its text against its own outputs."""
    nb, _ = executed(notebook("02"))
    v, text = probed(nb), markdown(nb)
    # the power law as EQUATIONS.md corrects it, the misprint noted
    assert "\\eta\\, w\\, d\\,\\lvert\\dot q\\rvert" in text and "*The paper prints* $\\nu$" in text
    # friction circle: r sin(arctan mu_k) below the paper's mu_k r by less than one per cent
    assert 0 < v["rho_paper"] / v["rho_exact"] - 1 < 0.01
    # costs: Coulomb takes many times the steps
    others = [n for k, n in v["steps"].items() if k != "coulomb"]
    assert v["steps"]["coulomb"] > 30 * max(others)
    # agreement: friction circle to about a tenth of a degree; Dahl and viscous several degrees higher; power law highest
    diff = {k: v["final"][k] - v["final"]["coulomb"] for k in v["final"]}
    assert v["largest"]["friction-circle"] < 0.15
    assert diff["dahl"] > 3 and diff["viscous"] > 3 and max(diff, key=diff.get) == "viscous-power"
    # "essentially the same" by the report's criterion (2 % of Fig. 3's 90 deg): the friction circle only, and the
    # committed report's claims table says what the notebook says it says
    assert v["q2_difference"]["friction-circle"] < 1.8 < min(v["q2_difference"][k] for k in ("dahl", "viscous", "viscous-power"))
    verdicts = claim_verdicts()
    assert verdicts["dahl-same"] == verdicts["viscous-reproduces"] == verdicts["gross-motion-equal"] == "does not hold"
    assert verdicts["friction-circle-damped"] == "holds"
    # shapes: Coulomb's loss per half swing nearly constant, viscous's shrinks much more
    ratio = {k: v["loss_first"][k] / v["loss_last"][k] for k in v["loss_first"]}
    assert ratio["viscous"] > ratio["coulomb"] * 1.1 and ratio["coulomb"] < 1.3
    # the power law brakes less than the linear law except very near the swing ends
    assert v["X_max"] > 10 and v["ratio_min"] < 1 and v["ratio_median"] < 1 and v["slow_limit"] < 0.05 * v["q_max"]
    # Coulomb's dip: a reaction within mu_s N, negative just after q2' = 0, mu_s N at the break-away; mu_k N sliding
    assert abs(v["sliding_ratio"] - v["mu_k"]) < 1e-6
    assert v["rolling_min"] < 0 and abs(v["fn_max"]) <= v["mu_s"] + 1e-9 and abs(v["fn_min"]) <= v["mu_s"] + 1e-9
    assert abs(max(abs(v["fn_min"]), abs(v["fn_max"])) - v["mu_s"]) < 1e-3
    assert v["dahl_min"] < 0 and v["dahl_negative_ms"] < 5
    assert abs(v["dahl_min"] + v["tau_paper"]) < 0.02 * v["tau_paper"], "Dahl's dip is full depth, to -tau_s"
    # tau_C: too high near the swing ends, too low through the bottom and on average
    assert v["torque_ends"] < v["quasi_static"] < v["torque_bottom"] and v["quasi_static"] < v["effective"]
    # the large-amplitude factor A / sin A: above 1, larger for larger swings; with it the effective torque gives the
    # measured loss, without it too little; it accounts for part of Coulomb's drop in loss, not all
    af = v["amplitude_factor"]
    assert min(af) > 1 and af[0] > af[-1]
    assert abs(v["loss_effective"] / v["loss_measured"] - 1) < 0.03 and v["loss_small_swing"] < 0.97 * v["loss_measured"]
    coulomb_drop = (sum(loss[:3]) / 3) / (sum(loss[-3:]) / 3) if (loss := v["loss_ref"]) else 0
    assert 1 < v["factor_drop"] < coulomb_drop
    # one symbol per quantity (the load is P, R the bearing radius), labels in plain units
    source = notebook("02").read_text()
    assert "load P on the journal" in source and "unit.split" not in source and "plus the power law" in source
    # the torques: tau_s below the quasi-static torque, which is below the effective one
    assert v["tau_paper"] < v["quasi_static"] < v["effective"]
    # the fits: tau_s on the effective torque, both paper values well below the fits
    assert abs(v["tau_fit"] / v["effective"] - 1) < 0.05 and abs(v["c_fit"] / v["c_energy"] - 1) < 0.1
    assert v["tau_fit"] > 1.2 * v["tau_paper"] and v["c_fit"] > 1.2 * v["c_paper"]
    res = {k: max(abs(x) for x in r) for k, r in v["residual"].items()}
    assert res["dahl fitted"] < 0.5 and v["fc_largest"] < res["dahl fitted"] < res["viscous fitted"]
    viscous = v["residual"]["viscous fitted"]
    assert viscous[len(viscous) // 2] < 0 < viscous[-1], "the viscous residual bows"
    loss = v["loss_ref"]
    assert sum(loss[:3]) / 3 > sum(loss[-3:]) / 3
    # exercises
    assert v["fc_loss"] > sum(loss) / len(loss) and v["fc_loss"] / (sum(loss) / len(loss)) - 1 < 0.02
    assert min(v["fit_ratios"]) - 0.003 < v["factor"] < max(v["fit_ratios"]) + 0.003


def test_clearance_text(executed) -> None:
    """Notebook 4: every statement of its text against its own outputs (issue 16's three contradicted
    statements among them: the period's exponent, why the estimate is off, the per-swing-end definition)."""
    nb, _ = executed(notebook("04"))
    v = probed(nb)
    keys = list(v["mu"])
    for k in keys:
        # rolling grows with the clearance, as a power close to 1/2; tenfold from 1.002 to 1.2
        med = v["per_end_median"][k]
        assert all(b > a for a, b in itertools.pairwise(med)), med
        assert 0.4 < v["slopes"][k] < 0.6 and 7 < med[-1] / med[0] < 13
        # the estimate: right on average (within about ten per cent), single swing ends off by tens of per cent
        assert all(0.88 < m < 1.15 for m in v["estimate_medians"][k]), v["estimate_medians"][k]
        assert min(v["single"][k]) < 0.8 and max(v["single"][k]) > 1.25
        # the chatter period grows as (R - r)^+1/2, like the rolling time: their ratio does not depend on R - r
        assert 0.4 < v["period_slopes"][k] < 0.6 and all(0.4 < x < 0.6 for x in v["roll_slopes"][k])
        assert max(v["periods"][k]) / min(v["periods"][k]) < 1.4
    assert 2.5 < min(v["periods"]["paper"]) and max(v["periods"]["paper"]) < 4.5
    assert max(v["periods"]["paper"]) / min(v["periods"]["paper"]) < 1.2
    assert min(v["periods"]["more"]) > max(v["periods"]["paper"]), "more friction, more periods"
    # the premises: rolling starts before q2' = 0 (tens of ms at the larger clearances) or after it; q1 runs
    # back first; its net turn is below 2 phi_s; it starts inside the friction cone; D R / r from F/N
    rolls = list(v["early"])
    assert all(min(v["early"][r]) < 0 < max(v["early"][r]) for r in rolls)
    assert max(v["early"][f"paper {v['clearances'][-1]}"]) > 0.02
    for r in rolls:
        k = r.split()[0]
        before = [b for e, b in zip(v["early"][r], v["back"][r]) if e > 0]
        assert sum(b > 0 for b in before) >= len(before) - 1, r  # one exception: a late roll of a nearly stopped swing
        assert max(v["net"][r]) < v["phi_k"][k] + v["phi_s"][k] < 2 * v["phi_s"][k], r
        assert sum(x < 0 for x in v["ratio_start"][r]) >= len(v["ratio_start"][r]) - 1, r  # starts on the far side
        inside = [x for x in v["ratio_start"][r] if abs(x) < v["mu"][k][0]]
        assert len(inside) >= len(v["ratio_start"][r]) - 1, r
        assert max(abs(x) for x in v["turn_error"][r]) < math.radians(2), r
    errors = [abs(x) for r in rolls for x in v["refined_error"][r]]
    assert sum(e < 0.05 for e in errors) >= len(errors) - 1
    # rolling away from the swing ends: never with the paper's friction, hundreds with more
    assert all(n == 0 for r, n in v["away"].items() if r.startswith("paper"))
    assert all(n > 100 for r, n in v["away"].items() if r.startswith("more"))
    assert max(v["final"]["more"]) < min(v["final"]["paper"])
    # f1 with the measured load: within a few per cent, more so with more friction
    dev = v["formula_deviation"]
    assert max(abs(x) for x in dev["paper"]) < 0.03 and max(abs(x) for x in dev["more"]) < 0.06
    assert min(abs(x) for x in dev["more"]) > max(abs(x) for x in dev["paper"])
    assert 1.3 < v["load_paper"] < 1.6
    # exercise 1: the square-root prediction is a few per cent long; exercise 3: the backward turn
    assert 0 < v["mean_paper"] * math.sqrt(0.1 / 0.002) / v["mean_wide"] - 1 < 0.1
    assert max(v["back_measured"]) / max(v["back_formula"]) - 1 < 0.15
    # the table's mean is the report's quantity (metrics.motion_summary, i.e. metrics.rolling_per_swing_end, over 15 s),
    # and so is every per-swing-end number of the notebook; the report's table counts the release as a swing end
    text = markdown(nb)
    assert "motion_summary" in text and "rolling_per_swing_end" in text
    for k in keys:
        assert all(abs(a - b) < 1e-9 for a, b in zip(v["rolls_mean"][k], v["per_end_mean"][k])), k
        assert all(n_summary == n_here + 1 for n_summary, n_here in v["ends_counted"][k]), k
    # against the committed report: the same numbers, or (a report older than rolling_per_swing_end) the release's
    # roll counted in, which makes every one of the report's numbers the larger
    if v["report_check"]:
        assert v["report_same"] or v["report_with_release"]
        if not v["report_same"]:
            assert all(report > here for report, here, _ in v["report_check"].values())
    # with more friction at the paper's clearance: rolling per swing end exceeds the long roll from the first swing
    # ends on, before any roll away from a swing end; several phases per swing end, the excess almost all near it
    p = v["phase_stats"][f"more {v['clearances'][0]}"]
    assert p["n"] >= 5 and min(p["excess"]) > 0 and sorted(p["phases"])[len(p["phases"]) // 2] >= 3
    assert min(p["extra_near"]) > 0 and sum(p["extra_far"]) < 0.2 * sum(p["extra_near"])
    # the number of chatter periods per rolling time: within about a tenth (paper friction), a third (more)
    assert max(v["periods"]["paper"]) / min(v["periods"]["paper"]) < 1.12
    assert max(v["periods"]["more"]) / min(v["periods"]["more"]) < 1.4
    # the slider's figure marks q2' = 0 and says mu_k = mu_s - 0.02
    source = notebook("04").read_text()
    assert "axvline(te" in source and "mu_s - 0.02" in text


#: Every number notebook 3's Markdown may contain: the case (mu_k, mu_s, the hold's 0.14), the run (2.5 s, the
#: report's 15 s, 40 ms windows), the definitions (the 0.1 deg requirement, 1/40 of a period, k0 = 1000 N_peak/(R - r),
#: 4 f1, f1/5, 360 deg, 2, 4, 8 times, 100 %) and the paper's reference.  A measured number belongs in the outputs
#: (the engines' defaults change): one written into the text fails here.
ENGINE_TEXT_NUMBERS = {"0", "1", "2", "3", "4", "5", "8", "10", "15", "17", "40", "100", "360", "1000", "1994",
                       "0.1", "0.13", "0.14", "0.15", "2.5"}


def test_engines_text(executed) -> None:
    """Notebook 3: no measured number in its Markdown (every one is printed from the outputs), and every
    statement of the Markdown against the outputs."""
    import engines

    nb, _ = executed(notebook("03"))
    v, text = probed(nb), markdown(nb)
    numbers = set(re.findall(r"(?<![\w.])\d+(?:\.\d+)?", re.sub(r"\[[^\]]*\]\([^)]*\)", "", text)))
    assert numbers <= ENGINE_TEXT_NUMBERS, numbers - ENGINE_TEXT_NUMBERS
    # every registered engine runs (all are installed where this runs), each against the reference it can represent
    assert set(v["names"]) == set(engines.names()) and set(v["names"]) <= set(v["against"])
    for label, against in v["against"].items():
        assert against == ("paper" if "stiction" in label or "switch" in label else "one mu"), label
    assert all(v["amp_passed"].values()), "every engine passes the swing amplitudes"
    # pymunk-ring: passes the swing amplitudes, fails the chatter and N; the chatter is gone, N spikes at the corners,
    # its slow N above the reference's; a finer polygon shrinks the spikes and does not bring the chatter back
    ring = v["ring"]
    assert {"q1_sliding_frequency_error", "normal_force_range_error"} <= set(v["failed"]["pymunk-ring"]) <= {
        "q1_sliding_frequency_error", "q1_fast_amplitude_error", "normal_force_range_error", "normal_force_hf_rms_error"}
    assert ring["freq_error"] < -30 and ring["amplitude"] < 20
    assert ring["slow_max_ring"] > ring["slow_max_ref"]
    # no spike of the corners' own: the release's is the largest (left out), after it the largest sit within 5 ms of a
    # phase change of the reference, and away from those a corner crossing is no worse than a flat side; q1 dwells at
    # the corners (more than the even 50 % of the time within a quarter side of one)
    assert ring["spike_release"] > ring["spike_change"] >= max(ring["spike_corner"], ring["spike_elsewhere"])
    assert ring["max_from_change"] < 5 and ring["spike_corner"] < 1.25 * ring["spike_elsewhere"]
    assert ring["dwell"] > 55
    finer = [v["finer"][k] for k in sorted(v["finer"], key=int)]
    assert all(b["hf"] < a["hf"] for a, b in itertools.pairwise(finer))
    assert all(f["freq"] < -30 and f["size"] < 20 for f in finer)
    # the reference's chatter: largest near the swing ends, smallest at the bottom of the swing (the middle third)
    half, centre, rms = v["half"], [w + v["window"] / 2 for w in v["win"][:-1]], v["ref_windows"]
    for a, b in zip(half[:-1], half[1:]):
        inside = [(c, x) for c, x in zip(centre, rms) if a < c < b and math.isfinite(x)]
        c_min, x_min = min(inside, key=lambda cx: cx[1])
        assert a + (b - a) / 3 < c_min < b - (b - a) / 3, (a, b, c_min)
        assert inside[0][1] > 1.05 * x_min and inside[-1][1] > 1.05 * x_min
    # the step study: swing ends far below 0.1 deg at every step; the chatter converges as the step shrinks;
    # a coarse step can lose contact; the amplitude is the quantity far from converged at 4 dt0 (exercise 2)
    for name, t in v["trend"].items():
        assert t["amp_max"] < 0.1 and abs(t["freq_fine"]) < abs(t["freq_coarse"]), name
        assert abs(t["size_fine"] - 100) < abs(t["size_coarse"] - 100), name
        assert abs(t["size_coarse"] - 100) > abs(t["freq_coarse"]), name
        assert ("bouncing" not in t["way"]) or t["lost_coarse"] > v["bouncing"], name
    assert any(t["lost_coarse"] > 0 for t in v["trend"].values())
    # the chatter reference is undamped while sliding: within a half swing it falls and rises again (tested above);
    # goal 2: half swing by half swing the engines that keep a chatter differ little, the step study separates a rigid
    # contact (it bounces at 4 dt0) from the penalty one (it does not)
    assert v["spread"] < 15 and all(x < 20 for x in v["mean_loss"].values())
    assert v["trend"]["pymunk-tangent"]["lost_coarse"] > v["bouncing"] >= v["trend"]["exudyn"]["lost_coarse"]
    assert 4 in v["trend"]["pymunk-tangent"]["bouncing"] and not v["trend"]["exudyn"]["bouncing"]
    # stiffness: the stiffer contact is closer to the reference; k0 sinks a thousandth of the clearance under the
    # bottom's load, a little less under mg (exercise 3), N_peak the load at the bottom of the first swing
    soft, stiff = v["stiffness"]["0.2"], v["stiffness"]["10.0"]
    assert abs(stiff["freq"]) < abs(soft["freq"]) and abs(stiff["size"] - 100) < abs(soft["size"] - 100)
    assert v["n_peak"] > v["mg"] and v["stiffness"]["1.0"]["sink"] < 0.1
    assert abs(v["n_peak"] / v["ref_slow_peak"] - 1) < 0.05
    # exercise 2: the default step is 1/40 of the chatter's period
    assert all(35 < v["period"] / dt0 < 45 for dt0 in v["dt0s"].values())
    # MuJoCo: the defaults keep contact, the stock and stiff presets bounce for short losses, N above the reference's
    b = v["bounce"]
    assert b["expert"]["share"] == 0 and b["stock"]["share"] > 0 and b["stiff"]["share"] > 0
    assert b["stock"]["longest"] <= 1.0
    assert b["stock"]["n_max"] > v["bounce_ref_max"] and b["stiff"]["n_max"] > v["bounce_ref_max"]
    # static-hold: one coefficient slides to the kinetic friction angle like the aligned reference; the stiction
    # variant holds it and creeps; the reference's held contact does not slip at all
    # held is judged by the pendulum (q2), not by q1: native MuJoCo moves as far as the aligned reference; the aligned
    # reference's q1 dips well below the kinetic angle while rolling (its slip below eps1), so its endpoint is no test
    h, r1 = v["hold"], v["hold_ref_facts"]["one mu"]
    assert not h["mujoco"]["held"] and abs(h["mujoco"]["q2_moves"] / v["q2_slide"] - 1) < 0.2
    assert r1["q1_min"] < v["kinetic_angle"] - 0.5 and r1["slip_at_min"] < v["eps_hold"] and abs(v["lever"] - 500) < 1
    assert v["hold_ref_facts"]["paper"]["q2_moves"] == 0
    # mujoco-stiction holds (its pendulum moves less than a tenth as far) and creeps; its q1 rocks by rolling (q1 moves
    # r/(R - r) times as far as q2); the reference's held contact does not slip at all
    assert h["mujoco-stiction"]["held"] and h["mujoco-stiction"]["slip"] > 0 and v["hold_ref_slip"] == 0
    assert h["mujoco-stiction"]["q2_moves"] < 0.1 * v["q2_slide"] and abs(h["mujoco-stiction"]["lever"] / v["lever"] - 1) < 0.1
    for label, x in h.items():  # "held" means the pendulum stays put; the engine's own rolling share does not decide it
        assert x["held"] == (x["q2_moves"] < 0.1 * v["q2_slide"]), label
    # the what-would-you-check prompt: the ring's journal ends below the kinetic angle on static-hold
    assert v["ring_hold_end"] is None or v["ring_hold_end"] < v["kinetic_angle"]
    # stiction: mu_s lengthens every rolling phase of the reference, and hardly changes the swing
    paper, one = v["rolling"]["coulomb, mu_s = 0.15 (paper)"], v["rolling"]["coulomb, mu_s = mu_k"]
    assert all(a > b for a, b in zip(paper, one)) and v["gain_ref"] > 0 and v["amp_change"] < 0.01
    assert set(v["recovered"]) == set(v["two"]), "each stiction variant is measured against its one-coefficient engine"
