"""The paper's qualitative claims, each checked with numbers (including where it does not hold).

Each claim quotes the paper (Banerjee & Kane, text below Eq. 10 and the sections on the
Dahl, friction-circle and viscous models), says how it is checked, gives the numbers and
a verdict: ``holds``, ``does not hold`` or ``not checked`` (a model it needs did not run).
The criteria that turn words into numbers are stated in each claim's ``criterion``:

* "essentially the same" / "reproduced equally well": curves that differ by at most 2 %
  of the vertical range of the paper's Fig. 3 (2 x 45 deg, so 1.8 deg), which is about
  what can be told apart at the figure's size;
* "briefly": a swing end's rolling lasts under 5 % of the half period;
* "high frequency": at least 10 times the pendulum's frequency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np

from analytic.case import Case
from analytic.trajectory import Trajectory, json_ready

from .. import metrics
from ..metrics import DEG

VISIBLE_SHARE = 0.02  # of Fig. 3's vertical range
BRIEF_SHARE = 0.05  # of a half period
HIGH_FREQUENCY_RATIO = 10.0


@dataclass
class Claim:
    """One claim of the paper and what the numbers say."""

    id: str
    quote: str
    where: str
    criterion: str
    verdict: str = "not checked"  # holds / does not hold / not checked
    finding: str = ""
    numbers: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "quote": self.quote, "where": self.where, "criterion": self.criterion,
                "verdict": self.verdict, "finding": self.finding, "numbers": json_ready(self.numbers, digits=9)}


@dataclass
class _Stats:
    tr: Trajectory
    sig: metrics.Signals

    @property
    def amplitudes(self) -> np.ndarray:
        return np.abs(self.sig.ends.q2) * DEG


def on_own_grid(result: Any, case: Case, tr: Trajectory, event_tol: float = 0.0) -> tuple[Trajectory, metrics.Signals]:
    """`tr` on its own uniform grid (``metrics.on_grid([tr], metrics.common_grid([tr]))``) and its signals on
    `case` with `event_tol`.  Where a pair's metrics already put `tr` on that very grid (`PairResult.on_grid`),
    those samples are taken instead of resampling again (the same function on the same grid: the same bits),
    and a reference's signals from the pairs' cache (`ComparisonResult.signal_cache`; only the merged rolling
    phases depend on the event tolerance)."""
    grid = metrics.common_grid([tr])
    g = _on_pair_grid(result, tr, grid)
    if g is None:
        (g,) = metrics.on_grid([tr], grid)
    cached = _cached_signals(result, case, g)
    if cached is None:
        return g, metrics.signals(case, g, event_tol)
    return g, replace(cached, rolling_merged=metrics.phase_runs(g.t, g.phase, "rolling", merge_gap=event_tol,
                                                                min_samples=metrics.MIN_PHASE_SAMPLES))


def _stats(case: Case, tr: Trajectory, event_tol: float, result: Any = None) -> _Stats:
    return _Stats(*on_own_grid(result, case, tr, event_tol))


def _on_pair_grid(result: Any, tr: Trajectory, grid: np.ndarray) -> Trajectory | None:
    """`tr` as a pair's metrics resampled it, if they did so on `grid`."""
    for pair in getattr(result, "pairs", []):
        if pair.on_grid is None:
            continue
        for src, on in zip((pair.reference, pair.trajectory), pair.on_grid):
            if src is tr and on.t.size == grid.size and np.array_equal(on.t, grid):
                return on
    return None


def _cached_signals(result: Any, case: Case, g: Trajectory) -> metrics.Signals | None:
    """The signals `compare_pair` computed for exactly these samples on `case` (its cache), if any."""
    physical = tuple(sorted(case.physical().items()))
    for key, (R, sr) in getattr(result, "signal_cache", {}).items():
        if R is g and key[-1] == physical:
            return sr
    return None


def _event_tol(case: Case) -> float:
    return 2.0 / metrics.contact_mode_frequency(case)


def _q2_diff(a: _Stats, b: _Stats) -> float:
    grid = metrics.common_grid([a.tr, b.tr])
    x, y = metrics.on_grid([a.tr, b.tr], grid)
    return float(np.max(np.abs(x.q2 - y.q2)) * DEG)


def _last_common(a: _Stats, b: _Stats) -> tuple[float, float, float]:
    """(time, amplitude a, amplitude b) at the last swing end both have (deg)."""
    n = min(len(a.sig.ends), len(b.sig.ends))
    return float(a.sig.ends.t[n - 1]), float(a.amplitudes[n - 1]), float(b.amplitudes[n - 1])


def _damped(s: _Stats) -> tuple[bool, dict[str, Any]]:
    amps = s.amplitudes
    monotone = bool(np.all(np.diff(amps) < 0)) if amps.size > 1 else False
    d = s.sig.dissipated
    rise = float(np.max(np.maximum.accumulate(d) - d)) if d.size else 0.0
    loss = -np.diff(amps)
    return monotone and rise <= 1e-3 * max(float(d[-1]), 1e-12), {
        "swing_ends": int(amps.size), "amplitudes_deg": amps.tolist(), "amplitudes_decrease": monotone,
        "largest_energy_rise_J": rise, "energy_dissipated_J": float(d[-1]),
        "loss_per_half_swing_first_deg": float(loss[0]) if loss.size else None,
        "loss_per_half_swing_last_deg": float(loss[-1]) if loss.size else None}


@dataclass
class _Context:
    """What every claim reads: the case, the paper's models' statistics and the criteria's scales."""

    result: Any
    case: Case
    event_tol: float
    stats: dict[str, _Stats]
    plot_range: float  # deg, Fig. 3's vertical range
    visible: float  # deg, what can be told apart at the figure's size
    w0: float
    half_period: float

    @property
    def coulomb(self) -> _Stats | None:
        return self.stats.get("coulomb")

    def same(self, a: str, b: str) -> dict[str, Any] | None:
        """How far model `a`'s motion is from model `b`'s (None if either did not run)."""
        st = self.stats
        if a not in st or b not in st:
            return None
        t, aa, ab = _last_common(st[a], st[b])
        n = min(len(st[a].sig.ends), len(st[b].sig.ends))
        amp = float(np.max(np.abs(st[a].amplitudes[:n] - st[b].amplitudes[:n])))
        return {"max_q2_difference_deg": _q2_diff(st[a], st[b]), "worst_amplitude_difference_deg": amp,
                "last_common_swing_end_t": t, f"final_amplitude_{a}_deg": aa, f"final_amplitude_{b}_deg": ab,
                "final_amplitude_difference_deg": aa - ab}

    @property
    def crit_same(self) -> str:
        return (f"max |q2 - q2_coulomb| over the run at most {100 * VISIBLE_SHARE:g} % of Fig. 3's range "
                f"({self.plot_range:.3g} deg), i.e. {self.visible:.2g} deg")


def check_claims(result: Any) -> list[Claim]:
    """Every claim, from a `ComparisonResult` (the paper's models on the case, the clearance study)."""
    case: Case = result.case
    if not metrics.has_swing(case):  # a balanced rotor (L = 0): no swing, no pendulum frequency
        return [Claim("balanced-rotor", "(the paper's claims are about a swinging pendulum)", "-",
                      "none: with L = 0 the rotor spins down and does not swing; see the spin-down metrics",
                      finding="not applicable to a balanced rotor (arm_length = 0)")]
    ev = _event_tol(case)
    runs: Mapping[str, Trajectory] = result.paper_models
    plot_range = 2 * abs(case.q2_initial) * DEG
    w0 = metrics.pendulum_frequency(case)
    ctx = _Context(result, case, ev, {name: _stats(case, tr, ev, result) for name, tr in runs.items()}, plot_range,
                   VISIBLE_SHARE * plot_range, w0, math.pi / w0)
    return [_q1_high_frequency(ctx), *_sticking_and_brief(ctx), _q2_dissipative(ctx), _dahl_same(ctx),
            _friction_circle_damped(ctx), _viscous_reproduces(ctx), _gross_motion_equal(ctx), _rolling_grows(ctx)]


def _q1_high_frequency(ctx: _Context) -> Claim:
    """Claim 1: q1 oscillates at many times the pendulum's frequency."""
    case, coul, w0 = ctx.case, ctx.coulomb, ctx.w0
    c = Claim("q1-high-frequency", "the contact angle q1 changes at a high frequency", "text below Eq. 10, Fig. 2",
              f"q1's dominant frequency while sliding is at least {HIGH_FREQUENCY_RATIO:g} x the pendulum's")
    if coul is not None and coul.sig.q1_frequency:
        f0 = w0 / (2 * math.pi)
        ratio = coul.sig.q1_frequency / f0
        rms = float(np.sqrt(np.mean(coul.sig.q1_fast**2)) * DEG)
        c.numbers = {"q1_frequency_hz": coul.sig.q1_frequency, "pendulum_frequency_hz": f0, "ratio": ratio,
                     "contact_mode_formula_hz": metrics.contact_mode_frequency(case), "q1_fast_rms_deg": rms}
        c.verdict = "holds" if ratio >= HIGH_FREQUENCY_RATIO else "does not hold"
        c.finding = (f"q1 oscillates at {coul.sig.q1_frequency:.4g} Hz while sliding, {ratio:.0f} x the pendulum's "
                     f"{f0:.3g} Hz (RMS {rms:.2g} deg about its slow part); the formula sqrt(g (mL^2+J)/((R-r) J))/2pi "
                     f"gives {metrics.contact_mode_frequency(case):.4g} Hz")
    return c


def _sticking_and_brief(ctx: _Context) -> tuple[Claim, Claim]:
    """Claims 2 and 3: sticking at every swing end, and briefly."""
    coul, half_period, ev = ctx.coulomb, ctx.half_period, ctx.event_tol
    c2 = Claim("sticking-each-swing-end", "there is sticking at the interface between the bearing and the journal at the "
               "end of each swing of the pendulum", "text below Eq. 10, Fig. 2",
               "the reference has a rolling (sticking) phase near every swing end after the release")
    c3 = Claim("rolling-brief", "rolling occurs briefly at the end of each swing of the pendulum", "text below Eq. 10, Fig. 2",
               f"every swing end's rolling lasts less than {100 * BRIEF_SHARE:g} % of the half period")
    if coul is not None:
        per = metrics.rolling_per_swing_end(coul.sig.ends.t, coul.sig.rolling, float(coul.sig.tr.t[0]))
        n = int(per.size)
        with_roll = int(np.sum(per > 0))
        c2.numbers = {"swing_ends": n, "with_rolling": with_roll, "rolling_phases": int(len(coul.sig.rolling)),
                      "rolling_phases_merged": int(len(coul.sig.rolling_merged))}
        c2.verdict = "holds" if n and with_roll == n else "does not hold"
        c2.finding = (f"{with_roll} of {n} swing ends have rolling ({len(coul.sig.rolling)} rolling phases in all, "
                      f"{len(coul.sig.rolling_merged)} after merging those under {1e3 * ev:.2g} ms apart: often a short "
                      f"roll, a transition and a longer roll)")
        total = float(np.sum(np.diff(coul.sig.rolling, axis=1))) if len(coul.sig.rolling) else 0.0
        share = float(per.max() / half_period) if n else 0.0
        c3.numbers = {"rolling_per_swing_end_ms": (1e3 * per).tolist(), "longest_ms": 1e3 * float(per.max()) if n else 0.0,
                      "shortest_ms": 1e3 * float(per.min()) if n else 0.0, "half_period_s": half_period,
                      "longest_share_of_half_period": share, "rolling_share_of_run": total / float(coul.tr.t[-1])}
        c3.verdict = "holds" if n and with_roll == n and share < BRIEF_SHARE else "does not hold"
        c3.finding = (f"rolling lasts {1e3 * per.min():.3g} to {1e3 * per.max():.3g} ms per swing end, at most "
                      f"{100 * share:.2g} % of the {half_period:.3g} s half period; {100 * total / float(coul.tr.t[-1]):.2g} % "
                      f"of the run in all" if n else "no swing ends")
    return c2, c3


def _q2_dissipative(ctx: _Context) -> Claim:
    """Claim 4: the swing decays as under dissipative forces (and how)."""
    coul = ctx.coulomb
    c = Claim("q2-dissipative", "the behavior of q2 is characteristic of the response of a pendulum subject to dissipative "
              "forces", "text below Eq. 10, Fig. 2",
              "swing-end amplitudes decrease monotonically and the mechanical energy never rises (by more than 0.1 % of "
              "the energy dissipated)")
    if coul is not None:
        ok, nums = _damped(coul)
        loss = -np.diff(coul.amplitudes)
        nums["loss_per_half_swing_mean_deg"] = float(loss.mean()) if loss.size else None
        nums["loss_per_half_swing_sd_deg"] = float(loss.std()) if loss.size else None
        c.numbers, c.verdict = nums, "holds" if ok else "does not hold"
        c.finding = (f"amplitude {coul.amplitudes[0]:.4g} -> {coul.amplitudes[-1]:.4g} deg over {len(coul.amplitudes) - 1} "
                     f"half swings, {loss.mean():.3g} +- {loss.std():.2g} deg lost per half swing: a nearly linear decay, "
                     f"the signature of Coulomb (not viscous) damping; {nums['energy_dissipated_J']:.4g} J dissipated"
                     if loss.size else "no swings")
    return c


def _dahl_same(ctx: _Context) -> Claim:
    """Claim 5: Dahl's q(t) essentially the same as Coulomb's."""
    case, visible = ctx.case, ctx.visible
    c = Claim("dahl-same", "the q-vs-t curve describing pendulum motion for the Dahl friction model is essentially the same "
              "as that for the Coulomb model", "Dahl section, Fig. 3", ctx.crit_same)
    d = ctx.same("dahl", "coulomb")
    if d:
        c.numbers = d
        c.verdict = "holds" if d["max_q2_difference_deg"] <= visible else "does not hold"
        c.finding = (f"Dahl (gamma = {case.dahl_stiffness:.4g} N m/rad, tau_s = {case.dahl_saturation_torque:.3g} N m) "
                     f"ends at {d['final_amplitude_dahl_deg']:.4g} deg vs Coulomb's {d['final_amplitude_coulomb_deg']:.4g} deg "
                     f"(t = {d['last_common_swing_end_t']:.3g} s); q2 differs by up to {d['max_q2_difference_deg']:.3g} deg")
    return c


def _friction_circle_damped(ctx: _Context) -> Claim:
    """Claim 6: the friction circle gives the usual damped motion."""
    st = ctx.stats
    c = Claim("friction-circle-damped", "once again, we have the usual damped motion time history", "friction-circle section, Fig. 3",
              "damped as in claim q2-dissipative; the difference to Coulomb is reported")
    if "friction-circle" in st:
        ok, nums = _damped(st["friction-circle"])
        d = ctx.same("friction-circle", "coulomb") or {}
        c.numbers = {**nums, **d}
        c.verdict = "holds" if ok else "does not hold"
        c.finding = (f"amplitudes decrease monotonically ({nums['amplitudes_deg'][0]:.4g} -> {nums['amplitudes_deg'][-1]:.4g} deg), "
                     f"energy never rises" if ok else "amplitudes or energy do not decrease monotonically")
        if d:
            c.finding += f"; q2 within {d['max_q2_difference_deg']:.3g} deg of Coulomb's"
    return c


def _viscous_reproduces(ctx: _Context) -> Claim:
    """Claim 7: viscous friction reproduces the three complex models."""
    st, visible = ctx.stats, ctx.visible
    c = Claim("viscous-reproduces", "the motion of the pendulum as described by any one of the three complex friction models "
              "previously considered is essentially reproduced by the simple model of viscous friction",
              "viscous section, Eq. 17 with c = 0.5 lb in s, Fig. 3",
              ctx.crit_same.replace("q2_coulomb", "q2_other") + ", against each of Coulomb, Dahl and friction circle")
    if "viscous" in st:
        nums: dict[str, Any] = {}
        worst = 0.0
        parts = []
        for other in ("coulomb", "dahl", "friction-circle"):
            d = ctx.same("viscous", other)
            if d:
                nums[other] = d
                worst = max(worst, d["max_q2_difference_deg"])
                parts.append(f"{other} {d['max_q2_difference_deg']:.3g} deg (final {d['final_amplitude_viscous_deg']:.4g} vs "
                             f"{d[f'final_amplitude_{other}_deg']:.4g})")
        lv = -np.diff(st["viscous"].amplitudes)
        nums["viscous_loss_first_last_deg"] = [float(lv[0]), float(lv[-1])] if lv.size else None
        if nums:
            c.numbers = nums
            c.verdict = "holds" if worst <= visible else "does not hold"
            c.finding = ("max q2 difference of viscous to " + "; ".join(parts)
                         + (f"; its loss per half swing shrinks with the amplitude ({lv[0]:.3g} -> {lv[-1]:.3g} deg: "
                            "exponential decay, where Coulomb's is linear)" if lv.size else ""))
    return c


def _gross_motion_equal(ctx: _Context) -> Claim:
    """Claim 8 (conclusion): the four models' gross motion alike."""
    st, visible = ctx.stats, ctx.visible
    c = Claim("gross-motion-equal", "the gross motion of the rotor is reproduced equally well by all four models",
              "Conclusion", f"the four models' final swing-end amplitudes lie within {visible:.2g} deg "
              f"({100 * VISIBLE_SHARE:g} % of Fig. 3's range) of each other")
    names = [n for n in ("coulomb", "dahl", "friction-circle", "viscous") if n in st]
    if len(names) == 4:
        n = min(len(st[k].sig.ends) for k in names)
        finals = {k: float(st[k].amplitudes[n - 1]) for k in names}
        spread = max(finals.values()) - min(finals.values())
        diss = {k: float(st[k].sig.dissipated[-1]) for k in names}
        c.numbers = {"last_common_swing_end_t": float(st["coulomb"].sig.ends.t[n - 1]), "final_amplitudes_deg": finals,
                     "spread_deg": spread, "energy_dissipated_J": diss}
        c.verdict = "holds" if spread <= visible else "does not hold"
        c.finding = ("final amplitudes " + ", ".join(f"{k} {v:.4g}" for k, v in finals.items())
                     + f" deg: a spread of {spread:.3g} deg; energy dissipated "
                     + ", ".join(f"{k} {v:.3g}" for k, v in diss.items()) + " J")
    return c


def _rolling_grows(ctx: _Context) -> Claim:
    """Claim 9: rolling lasts longer as R/r grows."""
    case = ctx.case
    c = Claim("rolling-grows-with-clearance", "as the ratio of the bearing radius to the journal radius, R/r, increases, "
              "rolling of longer duration becomes possible in the presence of sufficient friction", "text below Eq. 10",
              "the reference's mean rolling time per swing end grows with R/r (mu_s as in the case)")
    rows = []
    for item in getattr(ctx.result, "clearance", []):
        tr = item.get("trajectory")
        if tr is None:
            rows.append({"ratio": item["ratio"], "status": item["status"], "message": item["message"]})
            continue
        cc = case.with_values(bearing_radius=item["ratio"] * case.journal_radius)
        # the same summary as `bearing-crosscheck sweep` (comparisons.metrics.motion_summary)
        m = metrics.motion_summary(cc, tr)
        rows.append({"ratio": item["ratio"], "status": "ok", "t_end": float(tr.t[-1]), "swing_ends": m["swing_ends"],
                     "mean_rolling_per_swing_end_ms": m["mean_rolling_per_swing_end_ms"] or 0.0,
                     "total_rolling_s": m["total_rolling_s"], "q1_frequency_hz": m["q1_frequency_hz"],
                     "rolling_share_of_run": m["total_rolling_s"] / float(tr.t[-1])})
    if rows:
        c.numbers = {"runs": rows}
        ok_rows = [r for r in rows if r["status"] == "ok"]
        means = [r["mean_rolling_per_swing_end_ms"] for r in ok_rows]
        if len(ok_rows) >= 2:
            c.verdict = "holds" if all(b > a for a, b in zip(means, means[1:])) else "does not hold"
            c.finding = ("mean rolling per swing end " + ", ".join(f"R/r = {r['ratio']:g}: {r['mean_rolling_per_swing_end_ms']:.3g} ms"
                                                                   for r in ok_rows)
                         + f" (first {ok_rows[0]['t_end']:g} s of each run)")
    return c
