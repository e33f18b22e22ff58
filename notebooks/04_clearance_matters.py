# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 4. Clearance matters
#
# The paper's discussion of its Fig. 2 ends with a claim it does not show: *"Additional
# simulations revealed that, as the ratio of the bearing radius to the journal radius, R/r,
# increases, rolling of longer duration becomes possible in the presence of sufficient friction."*
# (A. K. Banerjee and T. R. Kane, *Modeling and Simulation of Rotor Bearing Friction*, Journal of
# Guidance, Control, and Dynamics 17(5), 1994.)
#
# This notebook makes those additional simulations with the exact Coulomb reference: R/r from the
# paper's 1.002 to 1.2, at the paper's friction and at about twice it.
#
# **Learning goals.**  After this notebook you can
#
# 1. say why the clearance R - r sets two time scales of the contact: the period of the
#    contact-angle chatter and the duration of a rolling phase, both growing as $\sqrt{R-r}$;
# 2. estimate a rolling time from the kinematics of rolling, and say which of the estimate's two
#    premises the exact model contradicts, and why it is still right on average;
# 3. check a scaling law against a sweep (a fitted slope on a log-log plot), not by eye.
#
# The series: [1. the model](01_journal_bearing_pendulum.py), [2. four friction
# models](02_four_friction_models.py), [3. engines](03_engines.py), this notebook.  It builds on
# notebook 1 (rolling, the chatter, the contact sitting a friction angle off the load line).  The project's committed report,
# [`reports/paper/report.md`](../reports/paper/report.md), has the same sweep in its section
# *Clearance sweep* and the verdict on the claim (*rolling-grows-with-clearance*) in its claims
# table; the numbers below are computed here, with the report's definitions
# (`comparisons.metrics`), and set beside its table where the R/r values coincide (a cell under
# the sweep's table prints both and says how they compare).

# %%
import itertools
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from comparisons import load_case, metrics, simulate
from comparisons import plotting

# %matplotlib inline

DEG = 180.0 / math.pi
T_END = 15.0  # s per run: 19 swing ends after the release, as in the report's clearance sweep
CLEARANCES = (0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2)  # (R - r) / r; 1.002, 1.01, 1.05 and 1.2 are the report's
FRICTION = {"paper": (0.13, 0.15), "more": (0.30, 0.35)}  # (mu_k, mu_s)
LABELS = {key: f"{key} friction (mu_k {k:.2f}, mu_s {s:.2f})" for key, (k, s) in FRICTION.items()}
COLOURS = {"paper": "C0", "more": "C3"}
paper = load_case("paper")


def plain_log_ticks(ax, axes="xy"):
    """Log axes labelled 1, 2, 5, 10, 20, ... (not 3 x 10^2)."""
    for name in axes:
        axis = getattr(ax, f"{name}axis")
        axis.set_major_locator(LogLocator(base=10, subs=(1, 2, 5)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())

# %% [markdown]
# ## The sweep
#
# `load_case("paper", bearing_radius=...)` changes R only (r = 1 in = 25.4 mm), and friction through
# `mu_kinetic` and `mu_static`.  Fourteen runs of 15 s; the larger the clearance, the slower the
# chatter.
#
# What is measured, with the report's definitions (`comparisons.metrics`):
#
# * **swing ends**: the zero crossings of q2' (`metrics.pendulum_swing_ends`, as in
#   `metrics.motion_summary`), the release not counted;
# * **rolling per swing end**: all rolling within the window between the midpoints to the
#   neighbouring swing ends (`metrics.rolling_time_near`).  The report's sweep table gives its
#   **mean**; a single swing end can be far off it (notebook 1: a short roll, a transition and a
#   longer roll, or only one), so the plots use the **median** over the swing ends;
# * the **long roll** of a swing end: its longest rolling phase, with its start relative to
#   q2' = 0 and how far q1 turns in it;
# * the **chatter frequency**: q1's mean frequency while sliding (`metrics.motion_summary`, the
#   report's column), and the peak frequency at the bottom of the first swing, where the load is
#   steady (a helper here).

# %%
def swing_end_rolls(case, tr):
    """Per swing end after the release (the report's swing ends and windows): time and amplitude, the rolling
    time in its window (`metrics.rolling_time_near`) and its long roll (the longest rolling phase starting in
    the window): start and duration, q1's net turn and its largest turn the other way first, the friction
    ratio F/N at its start (signed: positive on the side of the contact normal where the roll ends), and the
    number of rolling phases in the window (all, and those within an eighth of the small-swing period of the
    swing end).  The windows are `metrics.rolling_per_swing_end`'s: between the midpoints to the neighbouring
    swing ends, the release's own window (swing end 0) left out."""
    ends = metrics.pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot, window_share=0.5)  # as motion_summary
    t_end, amplitude = ends.t[1:], np.abs(ends.q2[1:])
    runs = metrics.phase_runs(tr.t, tr.phase, "rolling")
    edges = np.concatenate([[-np.inf], 0.5 * (ends.t[1:] + ends.t[:-1]), [np.inf]])[1:]  # swing end 0's window left out
    eighth = 0.25 * math.pi / metrics.pendulum_frequency(case)
    long_rolls, phases, near = [], [], []
    for (lo, hi), te in zip(itertools.pairwise(edges), t_end):
        inside = [(a, b) for a, b in runs if lo <= a < hi]
        phases.append(len(inside))
        near.append(sum(min(b, hi) - a for a, b in inside if abs(a - te) <= eighth))  # rolling near the swing end
        a, b = max(inside, key=lambda ab: ab[1] - ab[0])
        w = tr.window(a, b)
        turn = w.q1 - w.q1[0]
        net = turn[-1]
        rolling = w.phase == "rolling"
        ratio = w.friction_torque[rolling] / (case.journal_radius * w.normal_force[rolling])
        long_rolls.append((a, b, abs(net), max(0.0, float(np.max(-np.sign(net) * turn))), ratio[0] * np.sign(ratio[-1])))
    a, b, net, back, ratio_start = np.array(long_rolls).T
    per_end = metrics.rolling_per_swing_end(ends.t, runs, float(tr.t[0]))  # the report's rolling per swing end
    return dict(t=t_end, t_release=ends.t[0], amplitude=amplitude, per_end=per_end, phases=np.array(phases),
                near=np.array(near), all_rolling=float(np.sum(runs[:, 1] - runs[:, 0])),
                start=a, duration=b - a, early=t_end - a, q1_net=net, q1_back=back, ratio_start=ratio_start)


def chatter_at_bottom(tr, half_width=0.08):
    """Peak frequency (Hz) of q1's fast part around the bottom of the first swing (q2 = 0), and the mean
    normal force there (N).  Fast part: q1 minus a quartic fit; spectrum Hann-windowed, zero-padded."""
    t_bottom = tr.t[np.argmax(tr.q2 < 0)]
    w = tr.window(t_bottom - half_width, t_bottom + half_width)
    t = w.t - w.t[0]
    fast = w.q1 - np.polyval(np.polyfit(t, w.q1, 4), t)
    n = 1 << math.ceil(math.log2(64 * fast.size))
    power = np.abs(np.fft.rfft(fast * np.hanning(fast.size), n)) ** 2
    f = np.fft.rfftfreq(n, float(np.median(np.diff(w.t))))
    band = f > 5.0
    return float(f[band][np.argmax(power[band])]), float(np.mean(w.normal_force))


def rolling_estimate(case, amplitude):
    """2 sqrt(phi_s (R - r) / (r |q2''|)), |q2''| = m g L sin(A) / (m L^2 + J) at a swing end of amplitude A (s)."""
    return 2.0 * np.sqrt(math.atan(case.mu_static) * case.clearance / (case.journal_radius * swing_end_acceleration(case, amplitude)))


def swing_end_acceleration(case, amplitude):
    """|q2''| at a swing end of amplitude A, m g L sin(A) / (m L^2 + J) (rad/s^2)."""
    return case.mass * case.gravity * case.arm_length * np.sin(amplitude) / case.pivot_inertia


sweep = {}
for key, (mu_k, mu_s) in FRICTION.items():
    for c in CLEARANCES:
        case = load_case("paper", bearing_radius=f"{1 + c} in", mu_kinetic=mu_k, mu_static=mu_s)
        tr = simulate("coulomb", case, t_end=T_END)
        if tr.meta["status"] != 0:
            print(f"R/r = {1 + c:.4f}, {LABELS[key]}: {tr.meta['message']}; left out")
            continue
        rolls = swing_end_rolls(case, tr)
        f_bottom, load = chatter_at_bottom(tr)
        sweep[key, c] = dict(case=case, summary=metrics.motion_summary(case, tr), rolls=rolls, f_bottom=f_bottom,
                             load=load, estimate=rolling_estimate(case, rolls["amplitude"]), wall=tr.meta["wall_time"],
                             tr=tr if c in (CLEARANCES[0], CLEARANCES[-1]) else None)

print(f"{'':8s} {'R/r':>6s} {'swing':>6s} {'rolling':>8s} {'rolling per swing end (ms)':>27s} {'long roll':>10s} "
      f"{'chatter (Hz)':>13s} {'final':>6s} {'wall':>5s}")
print(f"{'':8s} {'':6s} {'ends':>6s} {'phases':>8s} {'mean':>8s} {'median':>8s} {'estimate':>9s} {'median':>10s} "
      f"{'sliding':>8s} {'bottom':>6s} {'(deg)':>6s} {'(s)':>5s}")
for (key, c), s in sweep.items():
    m, rolls = s["summary"], s["rolls"]
    print(f"{key:8s} {1 + c:6.3f} {m['swing_ends'] - 1:6d} {m['rolling_phases']:8d} {m['mean_rolling_per_swing_end_ms']:8.1f} "
          f"{1e3 * np.median(rolls['per_end']):8.1f} {1e3 * np.median(s['estimate']):9.1f} {1e3 * np.median(rolls['duration']):10.1f} "
          f"{m['q1_frequency_hz']:8.1f} {s['f_bottom']:6.1f} {m['final_amplitude_deg']:6.1f} {s['wall']:5.2f}")
print(f"wall time of the {len(sweep)} runs: {sum(s['wall'] for s in sweep.values()):.2f} s")


def committed_report_table(path="../reports/paper/report.md"):
    """R/r -> mean rolling per swing end (ms) from the committed report's *Clearance sweep* table ({} if absent)."""
    try:
        lines = open(path).read().split("## Clearance sweep", 1)[1].splitlines()
    except (OSError, IndexError):
        return {}
    rows = [[x.strip() for x in line.strip().strip("|").split("|")] for line in lines if line.startswith("| 1.")]
    return {float(r[0]): float(r[2]) for r in rows}


report_means = committed_report_table()
report_check = {}  # R/r -> (report's, this notebook's, all rolling / swing ends)
for (key, c), s in sweep.items():
    if key == "paper" and round(1 + c, 4) in report_means:
        n_ends = s["rolls"]["t"].size
        report_check[round(1 + c, 4)] = (report_means[round(1 + c, 4)], s["summary"]["mean_rolling_per_swing_end_ms"],
                                         1e3 * s["rolls"]["all_rolling"] / n_ends)
if report_check:
    digits = lambda x, y: abs(x - y) <= 0.5 * 10 ** (math.floor(math.log10(abs(x))) - 2)  # x to the report's 3 digits
    same = all(digits(y, x) for x, y, _ in report_check.values())
    with_release = all(digits(z, x) for x, _, z in report_check.values())
    print("the committed report's table against this sweep (mean rolling per swing end, ms; paper friction):")
    for ratio, (x, y, z) in report_check.items():
        print(f"  R/r = {ratio:g}: report {x:g}; here {y:.3g} (metrics.rolling_per_swing_end, the release's roll left out); "
              f"all rolling of the run / swing ends {z:.3g} (the release's roll counted in)")
    print("  the report's numbers are this notebook's, to their 3 digits" if same else
          "  the report's numbers match the mean with the release's roll counted in: the committed report predates "
          "metrics.rolling_per_swing_end leaving it out" if with_release else
          "  the report's numbers match neither: regenerate it (python -m comparisons report) and compare again")
else:
    same = with_release = None
    print("no committed report table here to compare with")

# %% [markdown]
# The *mean* column is computed as the report's sweep table computes *mean rolling per swing end*
# (`metrics.motion_summary`, which calls `metrics.rolling_per_swing_end`, over 15 s): the rolling of
# each swing end after the release, the release's own roll left out (it belongs to the release, not
# to a swing).  The cell prints the committed report's numbers next to this notebook's at R/r = 1.002,
# 1.01, 1.05 and 1.2 and says whether they agree, or which definition the report's numbers follow (a
# report generated before that function left the release's roll out counts it in: all rolling of the
# run over the swing ends).  The notebook counts the swing ends after the release; the report's table
# counts the release as one.  The last column is each run's wall time (the first run's includes the
# first call's overhead).
#
# ## Rolling lasts longer as R/r grows
#
# While the journal rolls, $(R-r)\dot q_1 + r\dot q_2 = 0$, so the contact angle turns $r/(R-r)$
# times faster than the pendulum (r/(R-r) = 500 in the paper's bearing, R/r = 1.002).  A first estimate of a rolling
# time rests on two premises:
#
# 1. rolling **starts at the swing end**, where $\dot q_2 = 0$ and the pendulum accelerates back at
#    $|\ddot q_2| \approx \frac{mgL}{mL^2+J}\sin A$ (A the swing-end amplitude), so that in a time
#    $\Delta t$ the pendulum turns $\frac12|\ddot q_2|\Delta t^2$ and q1 turns $r/(R-r)$ times that;
# 2. it ends when the contact has rolled from one side of the load line to the other.  While
#    sliding the contact sits the kinetic friction angle $\varphi_k = \arctan\mu_k$ to one side
#    (notebook 1), and rolling may hold it up to $\varphi_s = \arctan\mu_s$ on the other: a turn of
#    at most $\varphi_k + \varphi_s$, which the estimate rounds up to **twice the friction angle**,
#    $2\varphi_s$ (an upper bound; $\mu_s$ alone then sets it).
#
# Setting $\frac{r}{R-r}\cdot\frac12|\ddot q_2|\Delta t^2 = 2\varphi_s$:
#
# $$\Delta t \approx 2\sqrt{\frac{\varphi_s\,(R-r)}{r\,|\ddot q_2|}} \;\propto\; \sqrt{R-r}\,\sqrt{\varphi_s}.$$
#
# The rolling time should grow as the square root of the clearance, and with the friction: the
# paper's "in the presence of sufficient friction".  The estimate is evaluated at each swing end's
# own amplitude (the swings decay, and a smaller swing accelerates back more slowly).

# %%
def fitted_slope(x, y):
    """Slope of log y against log x (least squares): the exponent of a power law y ~ x^p."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
slopes, estimate_medians = {}, {}
for key in FRICTION:
    rows = [(c, s) for (k, c), s in sweep.items() if k == key]
    c = np.array([r[0] for r in rows])
    per_end = np.array([np.median(s["rolls"]["per_end"]) for _, s in rows])
    long_roll = np.array([np.median(s["rolls"]["duration"]) for _, s in rows])
    estimate = np.array([np.median(s["estimate"]) for _, s in rows])
    slopes[key] = fitted_slope(c, per_end)
    ax[0].loglog(c, 1e3 * long_roll, "o-", color=COLOURS[key], label=f"long roll (median), {LABELS[key]}")
    ax[0].loglog(c, 1e3 * estimate, "--", color=COLOURS[key], lw=1, label=f"estimate 2 sqrt(phi_s (R-r) / (r |q2''|)), {key} friction")
    ax[1].loglog(c, 1e3 * per_end, "s-", color=COLOURS[key], label=f"per swing end (median), {LABELS[key]}")
    single = np.concatenate([s["rolls"]["duration"] / s["estimate"] for _, s in rows])
    estimate_medians[key] = np.array([np.median(s["rolls"]["duration"] / s["estimate"]) for _, s in rows])
    print(f"{LABELS[key]}: rolling per swing end ~ (R - r)^{slopes[key]:.2f}, {per_end[-1] / per_end[0]:.1f} times longer at "
          f"R/r = {1 + c[-1]:g} than at {1 + c[0]:g}")
    print(f"    long roll / estimate: median {estimate_medians[key].min():.2f} to {estimate_medians[key].max():.2f} "
          f"over the clearances; single swing ends {single.min():.2f} to {single.max():.2f}")
ax[0].set_ylabel("long roll of a swing end (ms)")
ax[1].set_ylabel("rolling per swing end (ms)")
for a in ax:
    a.set_xlabel("(R - r) / r")
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=7)
    plain_log_ticks(a)
fig.tight_layout()

# %% [markdown]
# The estimate has the slope (1/2 on the log-log plot; the fitted exponents are printed above)
# and the friction dependence, and the median long roll is close to it at every clearance, with
# either friction (the printed medians: within about ten per cent).  From the paper's bearing to
# R/r = 1.2 the rolling per swing end grows about tenfold: the paper's claim.
#
# But single swing ends scatter by tens of per cent around the estimate (the printed range), and
# neither premise survives a look at the rolls themselves:

# %%
phi_s = {key: math.atan(mu_s) for key, (_, mu_s) in FRICTION.items()}
Q2DOT_ZERO = "q2' = 0; - = before)"
print(f"{'':8s} {'R/r':>6s} {'roll starts (ms from':>20s} {'q1 back':>8s} {'F/N at start':>13s} {'q1 net turn D (deg)':>29s} "
      f"{'kinematics, error':>22s}")
print(f"{'':8s} {'':6s} {Q2DOT_ZERO:>20s} {'(deg)':>8s} {'(+ = end side)':>13s} {'measured':>14s} {'from F/N':>14s}")
refined_error, turn_error = {}, {}
for (key, c), s in sweep.items():
    rolls, case = s["rolls"], s["case"]
    # the kinematics of rolling with the measured start and net turn: q2 a parabola about the swing end,
    # q1 - q1(start) = -(r / (R - r)) (q2 - q2(start)): back while q2' keeps its old sign, then forwards
    K = 2 * rolls["q1_net"] * case.clearance / (case.journal_radius * swing_end_acceleration(case, rolls["amplitude"]))
    refined_error[key, c] = (rolls["early"] + np.sqrt(rolls["early"] ** 2 + K)) / rolls["duration"] - 1
    # the net turn from the friction ratio: the contact moves against the load line by D R / r (q2 turns back
    # by D (R - r) / r), from atan(F/N) at the start to the friction angle arctan(mu_s) on the other side
    from_ratio = case.journal_radius / case.bearing_radius * (np.arctan(-rolls["ratio_start"]) + phi_s[key])
    turn_error[key, c] = from_ratio - rolls["q1_net"]
    e = refined_error[key, c]
    print(f"{key:8s} {1 + c:6.3f} {-1e3 * rolls['early'].max():+9.1f} to {-1e3 * rolls['early'].min():+5.1f} "
          f"{DEG * rolls['q1_back'].max():8.2f} {rolls['ratio_start'].min():+6.2f}..{rolls['ratio_start'].max():+.2f} "
          f"{DEG * rolls['q1_net'].min():6.1f} to {DEG * rolls['q1_net'].max():4.1f} {DEG * from_ratio.min():6.1f} to {DEG * from_ratio.max():4.1f}"
          f" {100 * np.median(np.abs(e)):5.1f} % median,{100 * np.max(np.abs(e)):4.0f} % worst")
phi_k = {key: math.atan(mu_k) for key, (mu_k, _) in FRICTION.items()}
print(f"2 phi_s = 2 arctan(mu_s): {', '.join(f'{2 * DEG * v:.1f} deg ({key} friction)' for key, v in phi_s.items())}; "
      f"phi_k + phi_s: {', '.join(f'{DEG * (phi_k[key] + v):.1f} deg ({key} friction)' for key, v in phi_s.items())}; "
      f"D from F/N - D measured: {DEG * min(e.min() for e in turn_error.values()):+.1f} to {DEG * max(e.max() for e in turn_error.values()):+.1f} deg")
all_errors = np.concatenate(list(refined_error.values()))
worst = max(refined_error, key=lambda kc: np.max(np.abs(refined_error[kc])))
k_worst = int(np.argmax(np.abs(refined_error[worst])))
w_rolls = sweep[worst]["rolls"]
print(f"the kinematic formula is within 5 % for {np.sum(np.abs(all_errors) < 0.05)} of the {all_errors.size} long rolls; the worst "
      f"({100 * refined_error[worst][k_worst]:+.0f} %) is swing end {k_worst + 1} of {worst[0]} friction at R/r = {1 + worst[1]:g}, "
      f"amplitude {DEG * w_rolls['amplitude'][k_worst]:.1f} deg, where q1 turns by {DEG * w_rolls['q1_net'][k_worst]:.1f} deg only")

# %% [markdown]
# * **Rolling does not start at the swing end.**  It starts where a trough of the chatter first
#   holds the slip at zero (notebook 1's zoom), anywhere from several milliseconds after q2' = 0 to
#   tens of milliseconds before it at the larger clearances (times from q2' = 0, negative before, as
#   in notebook 1's table and the figure below).  Started before the
#   swing end, the pendulum is still moving the old way, so **q1 first runs backwards** (by up to the
#   printed "q1 back"), turns with q2' and only then rolls across.
# * **q1 does not roll through twice the friction angle.**  Its net turn D is well below
#   $2\varphi_s$, and below $\varphi_k + \varphi_s$ as well, at every clearance and with either
#   friction: the estimate overestimates the turn twice over, by rounding $\varphi_k$ up to
#   $\varphi_s$, and by starting inside the cone.  The roll starts with the contact *inside* the friction cone: the
#   friction it needs there is less than $\mu_k N$ (the printed F/N at the start, on the side away
#   from where the roll ends: negative; the sliding contact had $\mu_k$), and it ends at the edge on the other side,
#   $\lvert F\rvert = \mu_s N$.  Measured from the load line, which turns with the pendulum (back by
#   $D(R-r)/r$ while q1 turns D), that is $D\,R/r = \arctan\lvert F/N\rvert_\mathrm{start} + \arctan\mu_s$:
#   the column "from F/N", close to the measured D.
# * The two errors act in opposite directions (an early start lengthens the roll, a shorter turn
#   shortens it), which is why the estimate is right *on average*.  With both measured, the
#   kinematics is the whole story: q2 a parabola about the swing end, and q1 tied to it by rolling,
#   $q_1 - q_{1,\mathrm{start}} = -\frac{r}{R-r}(q_2 - q_{2,\mathrm{start}})$, give (exercise 3)
#
#   $$\Delta t = t_0 + \sqrt{t_0^2 + \frac{2\,D\,(R-r)}{r\,|\ddot q_2|}}$$
#
#   ($t_0$ the start before q2' = 0, D the net turn of q1), which reproduces the long rolls to the
#   printed errors.  The one exception is printed too: a late, small swing with more friction,
#   whose roll hardly turns q1 and is not a swing-end roll in this sense.
#
# The figure: every long roll of the paper's bearing and of R/r = 1.2 (paper friction), q1's turn
# against time from the swing end.

# %%
fig, ax = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
for a, c in zip(ax, (CLEARANCES[0], CLEARANCES[-1])):
    s = sweep["paper", c]
    tr, rolls = s["tr"], s["rolls"]
    for k in range(rolls["t"].size):
        w = tr.window(rolls["start"][k], rolls["start"][k] + rolls["duration"][k])
        turn = (w.q1 - w.q1[0]) * DEG
        a.plot(1e3 * (w.t - rolls["t"][k]), np.sign(turn[-1]) * turn, color=COLOURS["paper"], lw=0.8, alpha=0.6)
    a.axvline(0.0, color="k", lw=1)
    a.axhline(2 * DEG * phi_s["paper"], color="C3", ls="--", lw=1, label="2 arctan(mu_s)")
    a.set_title(f"R/r = {1 + c:.3f}: {rolls['t'].size} long rolls")
    a.set_xlabel("t - t(swing end) (ms)")
    a.grid(alpha=0.3)
ax[0].set_ylabel("q1 - q1(start of the roll) (deg)")
ax[0].legend(loc="lower right")
fig.tight_layout()

# %% [markdown]
# With more friction the swings decay faster (the table's final amplitude), and rolling no longer
# happens only at the swing ends: the chatter's troughs also bring the slip to zero away from them,
# briefly each time, hence the hundreds of rolling phases in the table.  Counted away from the swing
# ends (more than an eighth of the small-swing period from the nearest, the release included), at
# the smallest and the largest clearance:

# %%
away, phase_stats = {}, {}
for (key, c), s in sweep.items():
    if c not in (CLEARANCES[0], CLEARANCES[-1]):
        continue
    case, tr, rolls = s["case"], s["tr"], s["rolls"]
    runs = metrics.phase_runs(tr.t, tr.phase, "rolling")
    ends = np.concatenate([[rolls["t_release"]], rolls["t"]])
    eighth = 0.25 * math.pi / metrics.pendulum_frequency(case)
    far = np.min(np.abs(runs[:, :1] - ends[None, :]), axis=1) > eighth
    away[key, c] = int(far.sum())
    text = f"{far.sum()} of {len(runs)} rolling phases away from the swing ends"
    if far.any():
        text += f" (median {1e3 * np.median(runs[far, 1] - runs[far, 0]):.1f} ms long)"
    if far.any():
        first = runs[far, 0].min()
        before = rolls["t"] < first
        text += (f", the first at t = {first:.2f} s, after swing end {before.sum()} of amplitude "
                 f"{DEG * rolls['amplitude'][before][-1]:.1f} deg" if before.any() else f", the first at t = {first:.2f} s")
    print(f"{LABELS[key]}, R/r = {1 + c:.3f}: {text}; amplitude at the end {s['summary']['final_amplitude_deg']:.1f} deg")
    # where the rolling per swing end beyond the long roll comes from, swing end by swing end (before the first roll away)
    first_away = runs[far, 0].min() if far.any() else math.inf
    early_ends = rolls["t"] < first_away
    extra_near = (rolls["near"] - rolls["duration"])[early_ends]  # short rolls near the swing end besides the long roll
    extra_far = (rolls["per_end"] - rolls["near"])[early_ends]  # rolling in the window farther from the swing end
    phase_stats[key, c] = dict(n=int(early_ends.sum()), phases=rolls["phases"][early_ends], extra_near=extra_near,
                               extra_far=extra_far, excess=(rolls["per_end"] - rolls["duration"])[early_ends])
    p = phase_stats[key, c]
    print(f"    the {p['n']} swing ends before it: {p['phases'].min()} to {p['phases'].max()} rolling phases each (median "
          f"{np.median(p['phases']):.0f}); rolling per swing end minus the long roll {1e3 * p['excess'].min():.1f} to "
          f"{1e3 * p['excess'].max():.1f} ms, of which within an eighth of a period of the swing end "
          f"{1e3 * p['extra_near'].min():.1f} to {1e3 * p['extra_near'].max():.1f} ms, farther {1e3 * p['extra_far'].max():.1f} ms at most")

# %% [markdown]
# With the paper's friction it never happens.  With more friction it starts at the paper's
# clearance only once the swings have decayed, at the largest clearance from the early swings
# on (the printed swing end and amplitude).
#
# Those late rolls are not why, with more friction, the rolling per swing end is longer than the
# long roll (the table): at the paper's clearance, R/r = 1.002, that is so from the first swing ends
# on, before any roll away from a swing end.  With more friction **several chatter troughs hold before the long
# roll**: each of those swing ends has several rolling phases (the printed median), and the rolling
# beyond the long roll lies almost all within an eighth of a period of the swing end (the printed
# milliseconds).  Late in
# the run rolls appear away from the swing ends as well, and add to the mean.


# %% [markdown]
# ## The chatter slows as R/r grows
#
# While the contact slides, O' swings on a circle of radius R - r about O like a pendulum in the
# "gravity" of the bearing load N / m, with the journal free to turn (notebook 1, exercise 1):
#
# $$f_1 = \frac{1}{2\pi}\sqrt{\frac{N}{m}\,\frac{mL^2+J}{(R-r)\,J}} \;\propto\; (R-r)^{-1/2},
# \qquad \text{period } 1/f_1 \;\propto\; (R-r)^{+1/2}.$$
#
# The frequency measured at the bottom of the first swing (where the load N is steady, and
# largest), against this formula with the measured mean load there:

# %%
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
formula_deviation = {}
for key in FRICTION:
    rows = [(c, s) for (k, c), s in sweep.items() if k == key]
    c = np.array([r[0] for r in rows])
    f = np.array([s["f_bottom"] for _, s in rows])
    pred = np.array([math.sqrt(s["load"] / s["case"].mass * s["case"].pivot_inertia
                               / (s["case"].clearance * s["case"].centroidal_inertia)) / (2 * math.pi) for _, s in rows])
    filled = key == "paper"  # the paper's friction filled and on top, more friction open and larger: both show
    ax[0].loglog(c, f, "o" if filled else "s", color=COLOURS[key], mfc=COLOURS[key] if filled else "none",
                 ms=5 if filled else 9, zorder=3 if filled else 2, label=f"measured, {LABELS[key]}")
    ax[0].loglog(c, pred, "-" if filled else "--", color=COLOURS[key], lw=1, label=f"f1 with the measured load, {key} friction")
    ax[1].semilogx(c, 100 * (f / pred - 1), "o-", color=COLOURS[key], label=LABELS[key])
    formula_deviation[key] = f / pred - 1
    print(f"{LABELS[key]}: measured / formula - 1 = {100 * (f / pred - 1).min():+.1f} to {100 * (f / pred - 1).max():+.1f} %")
ax[0].set_ylabel("chatter frequency of q1 (Hz)")
ax[1].set_ylabel("measured / formula - 1 (%)")
ax[1].axhline(0, color="k", lw=1)
for a in ax:
    a.set_xlabel("(R - r) / r")
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=7)
plain_log_ticks(ax[0])
plain_log_ticks(ax[1], "x")
fig.tight_layout()
s0 = sweep["paper", CLEARANCES[0]]
print(f"paper bearing: {s0['f_bottom']:.0f} Hz at the bottom of the first swing, where N = {s0['load'] / paper.weight:.2f} mg "
      f"(with N = mg the formula gives {metrics.contact_mode_frequency(paper):.0f} Hz)")

# %% [markdown]
# The formula holds within a few per cent over a hundredfold change of clearance; the remainder
# grows with friction, which the formula leaves out (the friction force tilts the contact force
# away from the normal by the friction angle).  So the paper's high-frequency contact motion is a
# property of the clearance.
#
# **Two time scales, one law.**  The chatter's *frequency* falls as $(R-r)^{-1/2}$, so its
# *period* grows as $(R-r)^{+1/2}$: the same law as the rolling time.  Their ratio, the number of
# chatter periods in a rolling phase, should then not depend on the clearance.  With the report's
# definitions (rolling per swing end; q1's mean frequency while sliding):

# %%
periods, period_slopes, roll_slopes = {}, {}, {}
for key in FRICTION:
    rows = [(c, s) for (k, c), s in sweep.items() if k == key]
    c = np.array([r[0] for r in rows])
    f = np.array([s["summary"]["q1_frequency_hz"] for _, s in rows])
    mean_roll = np.array([s["summary"]["mean_rolling_per_swing_end_ms"] / 1e3 for _, s in rows])
    median_roll = np.array([np.median(s["rolls"]["per_end"]) for _, s in rows])
    periods[key] = median_roll * f
    period_slopes[key], roll_slopes[key] = fitted_slope(c, 1 / f), (fitted_slope(c, median_roll), fitted_slope(c, mean_roll))
    print(f"{LABELS[key]}:")
    print(f"  chatter period ~ (R - r)^{period_slopes[key]:+.2f}, rolling per swing end ~ (R - r)^{roll_slopes[key][0]:+.2f} (median), "
          f"(R - r)^{roll_slopes[key][1]:+.2f} (mean)")
    print("  chatter periods per rolling time (median per swing end x frequency): "
          + ", ".join(f"{n:.1f}" for n in periods[key]) + f"  (R/r = {1 + c[0]:g} ... {1 + c[-1]:g})")

# %% [markdown]
# Both exponents are close to +1/2 (the printed fits: between 0.4 and 0.6), and a swing end's
# rolling lasts roughly the same number of chatter periods at every clearance: within about a tenth
# with the paper's friction, within about a third with more friction (the printed row), and more of
# them with more friction, which widens the angle the contact may roll through.  Whatever the clearance, then, a simulation must resolve the chatter to get
# the rolling right: that is what the engines of [notebook 3](03_engines.py) are up against.
#
# ## See it: one swing end, any clearance
#
# The first swing end after the release, phases shaded (rolling green, transition orange; the
# dashed line is q2' = 0), at R/r = 1.05 with the paper's friction; the title lists the rolling
# phases near it.  The slider sets mu_s and keeps mu_k = mu_s - 0.02, the paper's gap: so mu_s = 0.35
# is not the sweep's "more friction" (mu_k 0.30, mu_s 0.35).

# %%
def swing_end_view(clearance=0.05, mu_static=0.15):
    """q1, q2 and the slip speed around the first swing end, for (R - r) / r and mu_s (mu_k = mu_s - 0.02)."""
    case = load_case("paper", bearing_radius=f"{1 + clearance} in", mu_static=mu_static,
                     mu_kinetic=max(mu_static - 0.02, 0.0))
    tr = simulate("coulomb", case, t_end=1.2, sample_dt=2e-4)
    te = metrics.pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot, window_share=0.5).t[1]
    fig = plotting.compare([tr], channels=("q1", "q2", "slip"), window=(te - 0.15, te + 0.2), shade=tr)
    for a in fig.axes:
        a.axvline(te, color="k", lw=0.8, ls="--")  # the swing end, q2' = 0
    rolling = [1e3 * (b - a) for a, b in metrics.phase_runs(tr.t, tr.phase, "rolling") if abs(a - te) < 0.2]
    fig.axes[0].set_title(f"R/r = {1 + clearance:.4f}, mu_s = {mu_static:.2f}, mu_k = {case.mu_kinetic:.2f}: rolling "
                          + ", ".join(f"{d:.1f}" for d in rolling) + " ms")
    return fig


fig = swing_end_view()

# %% [markdown]
# With a live kernel, the sliders below re-run the reference for another clearance or friction (a
# fraction of a second each) and draw the figure under them.

# %%
try:
    from ipywidgets import FloatLogSlider, FloatSlider, interact
except ImportError:
    interact = None
    print("ipywidgets is not installed: no sliders (pip install ipywidgets)")

if interact is not None:
    def _view(clearance, mu_static):
        swing_end_view(clearance, mu_static)
        plt.show()

    interact(_view,
             clearance=FloatLogSlider(value=0.05, base=10, min=-2.7, max=-0.7, step=0.05, description="(R-r)/r",
                                      readout_format=".4f", continuous_update=False),
             mu_static=FloatSlider(value=0.15, min=0.05, max=0.5, step=0.01, description="mu_s", continuous_update=False))

# %% [markdown]
# *In a static rendering of this notebook (the docs site, a rendered `.ipynb`) the sliders do
# nothing: there is no kernel behind them.  The figure above is the default, R/r = 1.05.*
#
# ## What it means
#
# * The paper's claim holds, and has a simple reason: the clearance is the lever between the
#   pendulum's motion and the contact point's (r / (R - r)), so a larger clearance lets the contact
#   roll across the friction angle more slowly; more friction widens the angle it may roll through.
# * The clearance also sets the contact's own frequency, $f_1 \propto (R-r)^{-1/2}$, up to a few
#   hundred Hz for a tight bearing; its period and the rolling time grow together, as
#   $\sqrt{R-r}$.  The swing of the pendulum changes far less (the table's final amplitudes), and
#   a one-angle model ([notebook 2](02_four_friction_models.py)) is blind to both.
#
# ## Exercises
#
# **1.**  From the paper bearing's rolling per swing end (the table, R/r = 1.002) and the square-root
# law, predict the rolling per swing end at R/r = 1.1.  Check it against the table, and with the
# slider (set (R-r)/r to 0.1: the title lists the first swing end's rolls).
#
# <details><summary>Answer</summary>
#
# The law says $\Delta t \propto \sqrt{R-r}$, so $\Delta t(1.1) = \Delta t(1.002)\sqrt{0.1/0.002}
# = 7.07\,\Delta t(1.002)$.  The cell below prints the prediction from the paper bearing's mean
# and the measured mean at R/r = 1.1: the prediction is a few per cent long, since the fitted
# exponent is a little below 1/2.  The slider shows a single swing end, the first, whose rolls
# can differ from the mean by a chatter period or so.
#
# </details>
#
# **2.**  Double the clearance.  What happens to the number of chatter periods in a rolling phase?
#
# <details><summary>Answer</summary>
#
# Nothing, to first order: the chatter period and the rolling time both grow as $\sqrt{R-r}$,
# so their ratio does not depend on the clearance (the printed "chatter periods per rolling time"
# row).  It depends on the friction, through the angle the contact may roll across.
#
# </details>
#
# **3.**  The estimate assumes the roll starts at q2' = 0.  Take a roll that starts a time $t_0$
# *before* q2' = 0 and in which q1 turns by a net D.  Show that it lasts
# $t_0 + \sqrt{t_0^2 + 2D(R-r)/(r|\ddot q_2|)}$, and how far q1 first runs backwards.
#
# <details><summary>Answer</summary>
#
# Near the swing end $q_2(t) \approx q_{2e} - \tfrac12|\ddot q_2|\,t^2\,\mathrm{sign}\,q_{2e}$ (t from
# q2' = 0).  Rolling ties $q_1 - q_1(-t_0) = -\frac{r}{R-r}\,[q_2(t) - q_2(-t_0)]$, whose size is
# $\frac{r}{R-r}\cdot\frac12|\ddot q_2|\,(t^2 - t_0^2)$ with the sign of the net turn: negative
# (backwards) for $t < t_0$, deepest at $t = 0$, $\frac{r}{R-r}\cdot\frac12|\ddot q_2|\,t_0^2$, back at the
# start at $t = t_0$, and D at $t_1 = \sqrt{t_0^2 + 2D(R-r)/(r|\ddot q_2|)}$.  The roll lasts
# $t_0 + t_1$.  With $t_0 = 0$ and $D = 2\varphi_s$ it is the estimate.  The cell below checks the
# backward turn on the paper bearing's rolls.
#
# </details>

# %%
# checks for the exercises
mean_paper = sweep["paper", 0.002]["summary"]["mean_rolling_per_swing_end_ms"]
mean_wide = sweep["paper", 0.1]["summary"]["mean_rolling_per_swing_end_ms"]
print(f"1. predicted at R/r = 1.1: {mean_paper:.1f} ms x sqrt(0.1 / 0.002) = {mean_paper * math.sqrt(0.1 / 0.002):.1f} ms; "
      f"measured {mean_wide:.1f} ms (mean per swing end)")
rolls, case = sweep["paper", 0.002]["rolls"], sweep["paper", 0.002]["case"]
before = rolls["early"] > 0
back_formula = case.journal_radius / case.clearance * 0.5 * swing_end_acceleration(case, rolls["amplitude"]) * rolls["early"] ** 2
print(f"3. R/r = 1.002, the {before.sum()} long rolls that start before q2' = 0: q1 runs back up to "
      f"{DEG * rolls['q1_back'][before].max():.2f} deg; (r / (R - r)) |q2''| t0^2 / 2 gives up to {DEG * back_formula[before].max():.2f} deg")
