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
# The paper's Fig. 2 discussion ends with a claim it does not show: *"Additional simulations
# revealed that, as the ratio of the bearing radius to the journal radius, R/r, increases, rolling
# of longer duration becomes possible in the presence of sufficient friction."*
#
# This notebook makes those additional simulations: a small sweep of R/r from the paper's 1.002 to
# 1.2, at the paper's friction and at about twice it, with the exact Coulomb reference.  It
# measures two things that the clearance sets:
#
# * how long the contact **rolls** at the swing ends, and
# * how fast the contact angle q1 **chatters** while the contact slides,
#
# and explains both with one picture: with a clearance R - r, the journal centre O' is a pendulum
# of length R - r, and while the journal rolls, q1 turns r / (R - r) times faster than q2.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np

from comparisons import load_case, simulate
from comparisons import plotting

# %matplotlib inline

DEG = 180.0 / math.pi
T_END = 4.0  # s per run: five swing ends
CLEARANCES = np.geomspace(0.002, 0.2, 7)  # (R - r) / r, from the paper's 0.002 to 0.2
FRICTION = {"paper friction (mu_k 0.13, mu_s 0.15)": (0.13, 0.15), "more friction (mu_k 0.30, mu_s 0.35)": (0.30, 0.35)}
paper = load_case("paper")

# %% [markdown]
# ## The sweep
#
# `load_case("paper", bearing_radius=...)` changes R only (r = 1 in), and friction through
# `mu_kinetic` and `mu_static`.  Fourteen runs of 4 s each; the larger the clearance, the slower the
# chatter and the cheaper the run.

# %%
def swing_end_times(tr, min_separation=0.3):
    """Times of the sign changes of q2' (the release included), chatter within min_separation s merged."""
    v = tr.q2dot
    i = np.flatnonzero(np.signbit(v[1:]) != np.signbit(v[:-1]))
    keep = [tr.t[0]]
    for t in tr.t[i]:
        if t - keep[-1] > min_separation:
            keep.append(t)
    return np.array(keep)


def chatter_frequency(tr, half_width=0.08):
    """Peak frequency (Hz) of q1's fast part around the bottom of the first swing (q2 = 0), and the
    mean normal force there (N).  Fast part: q1 minus a quartic fit; spectrum Hann-windowed, zero-padded."""
    t_bottom = tr.t[np.argmax(tr.q2 < 0)]
    w = tr.window(t_bottom - half_width, t_bottom + half_width)
    t = w.t - w.t[0]
    fast = w.q1 - np.polyval(np.polyfit(t, w.q1, 4), t)
    n = 1 << int(math.ceil(math.log2(64 * fast.size)))
    power = np.abs(np.fft.rfft(fast * np.hanning(fast.size), n)) ** 2
    f = np.fft.rfftfreq(n, float(np.median(np.diff(w.t))))
    band = f > 5.0
    return float(f[band][np.argmax(power[band])]), float(np.mean(w.normal_force))


sweep = {}
for label, (mu_k, mu_s) in FRICTION.items():
    for c in CLEARANCES:
        case = load_case("paper", bearing_radius=f"{1 + c} in", mu_kinetic=mu_k, mu_static=mu_s)
        tr = simulate("coulomb", case, t_end=T_END)
        if tr.meta["status"] != 0:
            print(f"R/r = {1 + c:.4f}, {label}: {tr.meta['message']}; left out")
            continue
        rolling = np.array([b - a for phase, a, b in tr.phase_intervals() if phase == "rolling"])
        ends = swing_end_times(tr)
        f, load = chatter_frequency(tr)
        sweep[label, c] = dict(case=case, tr=tr, n_rolling=rolling.size, longest=rolling.max(initial=0.0),
                               per_end=rolling.sum() / ends.size, share=rolling.sum() / T_END, f=f, load=load,
                               wall=tr.meta["wall_time"])

print(f"{'':38s} {'R/r':>7s} {'phases':>7s} {'longest':>9s} {'per swing end':>14s} {'of the time':>12s} {'chatter':>9s}")
for (label, c), s in sweep.items():
    print(f"{label:38s} {1 + c:7.4f} {s['n_rolling']:7d} {1e3 * s['longest']:7.1f}ms {1e3 * s['per_end']:12.1f}ms"
          f" {100 * s['share']:11.1f}% {s['f']:7.1f}Hz")
print(f"wall time of the sweep: {sum(s['wall'] for s in sweep.values()):.2f} s")

# %% [markdown]
# ## Rolling lasts longer as R/r grows
#
# Why: while the journal rolls, $(R-r)\dot q_1 + r\dot q_2 = 0$, so the contact point moves
# $r/(R-r)$ times faster than the pendulum turns (500 times in the paper's bearing).  A rolling phase
# ends when the contact point has rolled from one side of the load line to the other, through about
# twice the friction angle $\varphi_s = \arctan\mu_s$ (notebook 1's zoom).  It starts near the swing
# end, where $\dot q_2 \approx 0$ and the pendulum accelerates back at
# $|\ddot q_2| \approx \frac{mgL}{mL^2+J}\sin A$, so in a rolling time $\Delta t$ the pendulum turns
# $\frac12|\ddot q_2|\Delta t^2$ and q1 turns $r/(R-r)$ times that.  Setting that to $2\varphi_s$:
#
# $$\Delta t \approx 2\sqrt{\frac{\varphi_s\,(R-r)}{r\,|\ddot q_2|}} \;\propto\; \sqrt{R-r}\,\sqrt{\varphi_s}.$$
#
# The rolling time grows as the square root of the clearance, and with the friction: the paper's
# "in the presence of sufficient friction".

# %%
def rolling_estimate(case, amplitude=math.radians(43.0)):
    """2 sqrt(phi_s (R - r) / (r |q2''|)), |q2''| = m g L sin(A) / (m L^2 + J) at a swing end of amplitude A (s)."""
    q2dd = case.mass * case.gravity * case.arm_length * math.sin(amplitude) / case.pivot_inertia
    return 2.0 * math.sqrt(math.atan(case.mu_static) * case.clearance / (case.journal_radius * q2dd))


fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
for i, label in enumerate(FRICTION):
    rows = [(c, s) for (lab, c), s in sweep.items() if lab == label]
    c = np.array([r[0] for r in rows])
    ax[0].loglog(c, [1e3 * s["longest"] for _, s in rows], "o-", color=f"C{i}", label=f"longest phase, {label}")
    ax[0].loglog(c, [1e3 * rolling_estimate(s["case"]) for _, s in rows], "--", color=f"C{i}", lw=1,
                 label="estimate 2 sqrt(phi_s (R-r) / (r |q2''|))")
    ax[1].semilogx(c, [100 * s["share"] for _, s in rows], "o-", color=f"C{i}", label=label)
ax[0].set_ylabel("rolling phase (ms)")
ax[1].set_ylabel(f"share of the {T_END:g} s spent rolling (%)")
for a in ax:
    a.set_xlabel("(R - r) / r")
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=7)
fig.tight_layout()

# %% [markdown]
# The estimate has the slope (1/2 on the log-log plot) and the friction dependence, and falls
# short by 10 to 30 %: the contact point rolls somewhat further than twice the friction angle.
# From the paper's bearing to R/r = 1.2 the longest rolling phase grows from about 14 ms to over
# 100 ms, and with more friction the contact spends a large share of the motion rolling.  At the
# largest clearance with more friction, rolling no longer happens only at the swing ends: the
# chatter brings the slip to zero once per period all through the swing, for a few ms each time
# (hence the 50 phases in the table).
#
# ## The chatter slows as R/r grows
#
# While the contact slides, O' swings on a circle of radius R - r about O like a pendulum in the
# "gravity" of the bearing load N / m, with the journal free to turn:
#
# $$f_1 = \frac{1}{2\pi}\sqrt{\frac{N}{m}\,\frac{mL^2+J}{(R-r)\,J}} \;\propto\; (R-r)^{-1/2}.$$
#
# The frequency measured at the bottom of the first swing (where the load N is steady, and largest),
# against this formula with the measured mean load there:

# %%
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
for i, label in enumerate(FRICTION):
    rows = [(c, s) for (lab, c), s in sweep.items() if lab == label]
    c = np.array([r[0] for r in rows])
    f = np.array([s["f"] for _, s in rows])
    pred = np.array([math.sqrt(s["load"] / s["case"].mass * s["case"].pivot_inertia
                               / (s["case"].clearance * s["case"].centroidal_inertia)) / (2 * math.pi) for _, s in rows])
    ax[0].loglog(c, f, "o", color=f"C{i}", label=f"measured, {label}")
    ax[0].loglog(c, pred, "-", color=f"C{i}", lw=1, label="f1 with the measured load")
    ax[1].semilogx(c, 100 * (f / pred - 1), "o-", color=f"C{i}", label=label)
ax[0].set_ylabel("chatter frequency of q1 (Hz)")
ax[1].set_ylabel("measured / formula - 1 (%)")
ax[1].axhline(0, color="k", lw=1)
for a in ax:
    a.set_xlabel("(R - r) / r")
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=7)
fig.tight_layout()
paper_f, paper_load = chatter_frequency(sweep[next(iter(FRICTION)), CLEARANCES[0]]["tr"])
print(f"paper bearing: {paper_f:.0f} Hz at the bottom of the swing, where N = {paper_load / paper.weight:.2f} mg "
      f"(with N = mg the formula gives {math.sqrt(paper.gravity * paper.pivot_inertia / (paper.clearance * paper.centroidal_inertia)) / (2 * math.pi):.0f} Hz)")

# %% [markdown]
# The formula holds within a few per cent over a hundredfold change of clearance; the remainder
# grows with friction, which the formula leaves out (it tilts the contact force away from the
# normal by the friction angle).  So the
# paper's high-frequency contact motion is a property of the clearance: 290 Hz at 0.002 in, under
# 30 Hz at 0.2 in.  And the chatter period and the rolling time scale inversely, as
# $(R-r)^{-1/2}$ and $(R-r)^{1/2}$: whatever the clearance, a rolling phase lasts a few chatter
# periods, so a simulation must resolve the chatter to get the rolling right (notebook 3).
#
# ## See it: one swing end, any clearance
#
# The first swing end, phases shaded, at R/r = 1.05.  With a live kernel the sliders re-run the
# reference for another clearance or friction (a fraction of a second each); the figure below is
# drawn once so that the notebook reads the same when it runs headless.

# %%
def swing_end_view(clearance=0.05, mu_static=0.15):
    """q1, q2 and the slip speed around the first swing end, for (R - r) / r and mu_s (mu_k = mu_s - 0.02)."""
    case = load_case("paper", bearing_radius=f"{1 + clearance} in", mu_static=mu_static,
                     mu_kinetic=max(mu_static - 0.02, 0.0))
    tr = simulate("coulomb", case, t_end=1.2, sample_dt=2e-4)
    te = swing_end_times(tr)[1]
    fig = plotting.compare([tr], channels=("q1", "q2", "slip"), window=(te - 0.15, te + 0.2), shade=tr)
    rolling = [1e3 * (b - a) for phase, a, b in tr.phase_intervals() if phase == "rolling" and abs(a - te) < 0.2]
    fig.axes[0].set_title(f"R/r = {1 + clearance:.4f}, mu_s = {mu_static:.2f}: rolling "
                          + ", ".join(f"{d:.1f}" for d in rolling) + " ms")
    return fig


fig = swing_end_view()

try:
    import ipywidgets as widgets
    from IPython.display import display
except ImportError:
    widgets = None
    print("ipywidgets is not installed: no sliders (pip install ipywidgets)")

if widgets is not None:
    clearance = widgets.FloatLogSlider(value=0.05, base=10, min=-2.7, max=-0.7, step=0.1, description="(R-r)/r",
                                       readout_format=".4f", continuous_update=False)
    mu = widgets.FloatSlider(value=0.15, min=0.05, max=0.5, step=0.01, description="mu_s", continuous_update=False)
    out = widgets.Output()

    def redraw(change=None):
        with out:
            out.clear_output(wait=True)
            swing_end_view(clearance.value, mu.value)
            plt.show()

    clearance.observe(redraw, names="value")
    mu.observe(redraw, names="value")
    display(widgets.VBox([widgets.HBox([clearance, mu]), out]))

# %% [markdown]
# ## What it means
#
# * The paper's claim holds, and has a simple reason: the clearance is the lever between the
#   pendulum's motion and the contact point's (r / (R - r)), so a larger clearance lets the contact
#   roll through the friction angle more slowly; more friction widens the angle it may roll through.
# * The clearance also sets the contact's own frequency, f1 ~ (R - r)^-1/2, up to a few hundred Hz
#   for a tight bearing.  The swing of the pendulum hardly notices (notebook 2): a one-angle model
#   is blind to both.
