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
# # 3. What an engine does with it
#
# A general-purpose multibody engine knows nothing of the paper's three regimes.  It has a
# **contact** and a **friction law**, and it steps forward in time.  The project builds the
# journal-in-bearing contact in two engines, through their public APIs only:
#
# | name | engine | contact | friction |
# |---|---|---|---|
# | `exudyn` | Exudyn, `ObjectContactSphereSphere` (hollow sphere) | penalty: stiffness k and damping on the penetration | one coefficient (mu_k), regularized below the slip speed eps1 |
# | `exudyn-stiction` | the same | the same | mu_s while the contact sticks, mu_k while it slides (switched after every step) |
# | `pymunk-ring` | pymunk (Chipmunk2D), bore as a ring of static segments (71 by default: the fewest whose sagitta is half the clearance) | rigid, velocity-level impulses | one coefficient |
# | `pymunk-tangent` | pymunk, one segment turned to the bore's tangent every step | rigid | one coefficient (option: switch mu_s / mu_k) |
#
# This notebook runs them against the exact reference, changes the step size and the contact
# stiffness, draws a work-precision plot and looks at what a **single friction coefficient**
# changes.  Engine runs are kept short (2.5 s of simulated time, three swing ends) so that the
# notebook stays quick; if an engine's package is missing, its cells say so and carry on.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np

from comparisons import load_case, simulate
from comparisons import plotting

try:  # the project's discrepancy metrics, when installed
    from comparisons import metrics
except ImportError:
    metrics = None

# %matplotlib inline

DEG = 180.0 / math.pi
T_END = 2.5  # s of simulated time per engine run
ENGINES = ("exudyn", "exudyn-stiction", "pymunk-ring", "pymunk-tangent")

case = load_case("paper")
one_mu = load_case("paper", mu_static=case.mu_kinetic)  # what a single friction coefficient can represent


def run(name, case, t_end=T_END, **settings):
    """simulate(), or None with a note if the engine's package is not installed here."""
    try:
        return simulate(name, case, t_end=t_end, **settings)
    except ImportError as exc:  # the registry raises EngineUnavailable, an ImportError, naming the package
        print(f"{name}: not available ({exc}); skipped")
        return None


# %% [markdown]
# ## The reference each engine is held to
#
# An engine with one friction coefficient cannot represent mu_s = 0.15 > mu_k = 0.13, so it is
# compared with the reference run on the case **aligned** to what it can represent,
# mu_s = mu_k = 0.13 (the project's harness does the same through each adapter's
# `aligned_case`).  `exudyn-stiction` and `pymunk-tangent` with its switch have both
# coefficients and are held to the paper's case.

# %%
ref = {"paper": simulate("coulomb", case, t_end=T_END), "one mu": simulate("coulomb", one_mu, t_end=T_END)}
pairs = [  # (label, engine, settings, reference)
    ("exudyn", "exudyn", {}, "one mu"),
    ("exudyn-stiction", "exudyn-stiction", {}, "paper"),
    ("pymunk-ring", "pymunk-ring", {}, "one mu"),
    ("pymunk-tangent", "pymunk-tangent", {}, "one mu"),
    ("pymunk-tangent, switch", "pymunk-tangent", {"static_kinetic_switch": True}, "paper"),
]
engine_runs = {}
for label, name, settings, against in pairs:
    tr = run(name, case if against == "paper" else one_mu, **settings)
    if tr is not None:
        engine_runs[label] = (tr, against)
        print(f"{label:24s} dt = {tr.meta['settings']['dt']:.0e} s, {tr.meta['wall_time']:.2f} s wall time for {T_END} s")
if not engine_runs:
    print("No engine is installed here (pip install exudyn pymunk): the rest of the notebook shows the reference only.")

# %% [markdown]
# ## Against the reference
#
# The pendulum angle first.  The engines' q2 is indistinguishable from the reference's on a plot
# of q2 itself, so here is the **difference**, on the engine's sampling grid:

# %%
fig, ax = plt.subplots(figsize=(9, 3.5))
for label, (tr, against) in engine_runs.items():
    r = ref[against].resample(tr.t)
    ax.plot(tr.t, (tr.q2 - r.q2) * DEG, lw=1, label=f"{label} (vs {against})")
ax.set_xlabel("t (s)")
ax.set_ylabel("q2 - q2_ref (deg)")
ax.set_title("Pendulum angle: engine minus reference")
ax.grid(alpha=0.3)
if engine_runs:
    ax.legend(fontsize=8)
fig.tight_layout()

# %% [markdown]
# The contact is where they differ.  The first swing end, with the reference's rolling (green)
# and transition (orange) phases shaded:

# %%
first_end = (0.70, 0.86)
shown = [ref["one mu"]] + [tr for tr, _ in engine_runs.values()]
labels = ["coulomb (mu_s = mu_k)"] + list(engine_runs)
fig = plotting.compare(shown, channels=("q1", "slip", "normal_force"), labels=labels, window=first_end, shade=ref["one mu"])

# %% [markdown]
# What to see:
#
# * all of them stick near the swing end, at about the same time as the reference;
# * the **penalty** contact (Exudyn) follows the reference closely: the journal sinks 1 % of the
#   clearance into the bearing under its weight (the default stiffness), the friction is
#   regularized below eps1, which is the reference's rolling threshold too;
# * the **rigid** contact (pymunk) has no normal compliance and no eps: it sticks when the slip
#   reaches zero.  Its chatter has died out before the swing end (q1 is smooth there), and on the
#   ring the journal hops from facet to facet of the polygon, with spikes in the normal force;
# * a reference rolling phase has no engine counterpart that is exactly as long (below).
#
# The project's metrics, when `comparisons.metrics` is installed, give each engine its verdict
# against the tolerances derived from the 0.1 deg swing-end requirement:

# %%
SHOWN = ("swing_amplitude_error", "q2_max_error", "q1_sliding_frequency_error", "rolling_time_total_error",
         "rolling_phase_count_difference", "normal_force_range_error", "energy_dissipated_error")
if metrics is None:
    print("comparisons.metrics is not installed: no verdict table")
elif engine_runs:
    print(f"{'metric':34s}" + "".join(f"{label[:16]:>18s}" for label in engine_runs))
    table = {}
    for label, (tr, against) in engine_runs.items():
        found, _ = metrics.compare_pair(case if against == "paper" else one_mu, ref[against], tr)
        table[label] = {m.name: m for m in found}
    for name in SHOWN:
        cells = []
        for label in engine_runs:
            m = table[label].get(name)
            if m is None or m.value is None:
                cells.append(f"{'n/a':>18s}")
            else:
                mark = {True: "ok", False: "FAIL", None: ""}[m.passed]
                cells.append(f"{m.value:>12.3g} {mark:>5s}")
        unit = metrics.CATALOGUE[name].unit if name in metrics.CATALOGUE else "?"
        print(f"{name + ' (' + unit + ')':34s}" + "".join(cells))

# %% [markdown]
# ## Step size
#
# Each engine at its default step dt0 (set by the adapter from the case: 1/40 of the period of the
# contact-angle oscillation, rounded to divide the 0.1 ms sampling), at 2 and 4 times it, and at
# half of it.  Three measures against the reference:
#
# * the **swing-end amplitude error**, worst over the swing ends (the project's requirement is 0.1 deg);
# * the **chatter frequency**: the frequency of q1's fast oscillation at the bottom of the first swing,
#   where the load is steady (the frequency follows the load, notebook 1);
# * the **chatter amplitude** there (RMS of q1's fast part), relative to the reference's.
#
# Small helpers compute them here (the project's `metrics.compare_pair`, above, has its own
# definitions; the notebook also runs without it):

# %%
def swing_end_amplitudes(tr, min_separation=0.3):
    """|q2| (rad) at the sign changes of q2' after the release, q2 interpolated linearly."""
    v = tr.q2dot
    keep = []
    for k in np.flatnonzero(np.signbit(v[1:]) != np.signbit(v[:-1])):
        if tr.t[k] > min_separation and (not keep or tr.t[k] - tr.t[keep[-1]] > min_separation):
            keep.append(k)
    k = np.array(keep, dtype=int)
    u = v[k] / (v[k] - v[k + 1])
    return np.abs(tr.q2[k] + u * (tr.q2[k + 1] - tr.q2[k]))


def chatter(tr, t0=0.33, t1=0.45):
    """(frequency in Hz, RMS in deg) of q1's fast part from t0 to t1: q1 minus a quartic fit,
    the frequency at the peak of its Hann-windowed, zero-padded spectrum."""
    w = tr.window(t0, t1)
    t = w.t - w.t[0]
    fast = w.q1 - np.polyval(np.polyfit(t, w.q1, 4), t)
    n = 1 << int(math.ceil(math.log2(64 * fast.size)))
    power = np.abs(np.fft.rfft(fast * np.hanning(fast.size), n)) ** 2
    f = np.fft.rfftfreq(n, float(np.median(np.diff(w.t))))
    band = f > 50.0  # above what is left of the swing
    return float(f[band][np.argmax(power[band])]), float(np.sqrt(np.mean(fast**2)) * DEG)


def errors(tr, against):
    """Swing-end amplitude error (deg, worst), chatter frequency error (%) and chatter amplitude (% of the reference's)."""
    a, b = swing_end_amplitudes(tr), swing_end_amplitudes(ref[against])
    n = min(a.size, b.size)
    (f, rms), (f_r, rms_r) = chatter(tr), chatter(ref[against])
    return float(np.max(np.abs(a[:n] - b[:n])) * DEG), 100.0 * (f / f_r - 1.0), 100.0 * rms / rms_r


f_ref, rms_ref = chatter(ref["one mu"])
print(f"reference, bottom of the first swing: chatter at {f_ref:.1f} Hz, RMS {rms_ref:.2f} deg")

# %%
study = {}  # (engine, factor) -> (wall time, amplitude error, frequency error, chatter amplitude) or a message
for name in ("exudyn", "pymunk-tangent"):
    if name not in engine_runs:  # the run at default settings is labelled by the engine's name
        continue
    default = engine_runs[name][0]
    dt0 = default.meta["settings"]["dt"]
    for f in (4, 2, 1, 0.5):
        dt = dt0 * f
        if f == 1:
            tr = default
        else:
            try:  # the sampling step must be a whole multiple of dt
                tr = simulate(name, one_mu, t_end=T_END, sample_dt=max(dt, 1e-4), dt=dt)
            except (RuntimeError, ValueError) as exc:  # a run that fails, or a setting the adapter refuses
                study[name, f] = str(exc).splitlines()[0]
                print(f"{name:15s} dt = {dt:.1e} s: {study[name, f]}")
                continue
        study[name, f] = (tr.meta["wall_time"], *errors(tr, "one mu"))
        wall, amp, freq, size = study[name, f]
        print(f"{name:15s} dt = {dt:.1e} s: {wall:5.2f} s wall, swing-end error {amp:.4f} deg,"
              f" chatter {freq:+5.1f} % in frequency, {size:5.1f} % of the reference's amplitude")

# %% [markdown]
# Look at the three columns separately:
#
# * the **swing-end errors** are far below the 0.1 deg requirement at every step: the gross motion
#   is easy;
# * the **chatter frequency** converges as the step shrinks (a coarse step makes the oscillation
#   slow, with only 10 steps per period at 4 dt0);
# * the **chatter amplitude** is where the engines part: the reference's contact-angle oscillation,
#   which the paper connects to bearing pitting, is damped by nothing but friction.  Exudyn keeps
#   most of it, more with a finer step (generalized-alpha's numerical damping, spectral radius 0.9,
#   takes the rest); pymunk's velocity-level contact is inelastic and removes almost all of it, at
#   every step.
#
# If a setting is refused (a step that does not divide the sampling, say), the adapter says why in
# one line.
#
# ## Contact stiffness
#
# A penalty contact trades stiffness for step size.  The adapter's default,
# k0 = 1000 N_peak / (R - r) (N_peak the load at the bottom of the first swing), lets the journal
# sink a thousandth of the clearance under that load; 5 times softer and 10 times stiffer (the
# damping stays critical, `damping_ratio = 1`, whatever the stiffness):

# %%
stiffness = {}
if "exudyn" in engine_runs:
    default = engine_runs["exudyn"][0]
    k0 = default.meta["settings"]["contact_stiffness"]
    for f in (0.2, 1.0, 10.0):
        tr = default if f == 1.0 else simulate("exudyn", one_mu, t_end=T_END, contact_stiffness=k0 * f)
        stiffness[f] = tr
        amp, freq, size = errors(tr, "one mu")
        sink = one_mu.weight / (k0 * f) / one_mu.clearance
        print(f"k = {f:4.1f} k0: sinks {100 * sink:6.3f} % of the clearance; chatter {freq:+5.1f} % in frequency,"
              f" {size:5.1f} % in amplitude; swing-end error {amp:.4f} deg; {tr.meta['wall_time']:.2f} s wall")
    fig = plotting.compare([ref["one mu"]] + list(stiffness.values()), channels=("q1", "normal_force"),
                           labels=["coulomb (mu_s = mu_k)"] + [f"exudyn, k = {f:g} k0" for f in stiffness],
                           window=(0.36, 0.42))
else:
    print("exudyn is not available: no stiffness study")

# %% [markdown]
# The softer contact lets the journal centre sit further out, as if the clearance were larger, so
# the chatter slows (its frequency goes as (R - r)^-1/2: notebook 4), and the radial bounce of the
# compliant contact adds to it (the normal force swings wider).  The stiffer contact is closer to
# the rigid reference; Exudyn's implicit integrator takes it at the same step and about the same cost.
#
# ## Work-precision
#
# Error against wall time for every point of the step study; the dotted line is what the
# reference itself costs for the same 2.5 s, sampled every 0.1 ms.

# %%
fig, ax = plt.subplots(1, 3, figsize=(13, 4))
for i, name in enumerate(("exudyn", "pymunk-tangent")):
    pts = sorted((v[0], v[1], v[2], v[3], f) for (n, f), v in study.items() if n == name and not isinstance(v, str))
    if not pts:
        continue
    wall, amp, freq, size, fac = (np.array(x) for x in zip(*pts))
    for a, y in zip(ax, (np.maximum(amp, 1e-6), np.maximum(np.abs(freq), 1e-2), size)):
        a.plot(wall, y, "o-", color=f"C{i}", label=name)
        for w, v, fc in zip(wall, y, fac):
            a.annotate(f"{fc:g} dt0", (w, v), textcoords="offset points", xytext=(4, 4), fontsize=8)
ax[0].axhline(0.1, color="C3", ls="--", lw=1, label="requirement, 0.1 deg")
ax[0].set_yscale("log")
ax[1].set_yscale("log")
ax[0].set_ylabel("worst swing-end amplitude error (deg)")
ax[1].set_ylabel("|chatter frequency error| (%)")
ax[2].set_ylabel("chatter amplitude (% of the reference's)")
ax[2].axhline(100, color="k", lw=1)
for a in ax:
    a.axvline(ref["one mu"].meta["wall_time"], color="k", ls=":", lw=1, label="reference (coulomb)")
    a.set_xscale("log")
    a.set_xlabel("wall time for 2.5 s (s)")
    a.grid(alpha=0.3, which="both")
ax[0].legend(fontsize=8)
fig.tight_layout()

# %% [markdown]
# A work-precision plot on the swing amplitudes alone says every engine is fine at any of these
# steps, and the cheapest step wins.  On the contact's own dynamics the picture changes: Exudyn's
# chatter needs the small step to get its frequency and amplitude right, and pymunk's is almost
# gone at every step.  Which plot matters depends on the question: the pendulum's motion, or the
# bearing's.
#
# ## What a single friction coefficient changes
#
# Stiction (mu_s > mu_k) matters only while the contact sticks.  Compare the rolling phases near
# each swing end: the reference with the paper's mu_s = 0.15 and with mu_s = mu_k, and the engines
# with and without their static/kinetic switch.

# %%
def rolling_near_swing_ends(tr, ends=(0.78, 1.55, 2.33), half_window=0.1):
    """Total rolling time (ms) within +-half_window of each (approximate) swing end."""
    out = []
    for te in ends:
        w = tr.window(te - half_window, te + half_window)
        dt = np.diff(w.t, append=w.t[-1])
        out.append(1e3 * float(np.sum(dt[w.phase == "rolling"])))
    return out


rows = [("coulomb, mu_s = 0.15 (paper)", ref["paper"]), ("coulomb, mu_s = mu_k", ref["one mu"])]
rows += [(label, tr) for label, (tr, _) in engine_runs.items()]
rolling = {label: rolling_near_swing_ends(tr) for label, tr in rows}
print(f"{'':30s} rolling time near swing end 1, 2, 3 (ms)   |q2| at swing end 3 (deg)")
for label, tr in rows:
    amps = swing_end_amplitudes(tr)
    print(f"{label:30s} " + "  ".join(f"{x:6.2f}" for x in rolling[label])
          + f"{'':18s}{amps[2] * DEG if amps.size > 2 else math.nan:8.3f}")
print()
gain = np.mean(rolling["coulomb, mu_s = 0.15 (paper)"]) - np.mean(rolling["coulomb, mu_s = mu_k"])
print(f"stiction lengthens the reference's rolling by {gain:.1f} ms per swing end on average")
for with_switch, without in (("exudyn-stiction", "exudyn"), ("pymunk-tangent, switch", "pymunk-tangent")):
    if with_switch in rolling and without in rolling:
        print(f"{with_switch:24s} lengthens it by {np.mean(rolling[with_switch]) - np.mean(rolling[without]):.1f} ms"
              f" against {without}")

# %% [markdown]
# * In the reference, lowering mu_s to mu_k **shortens every rolling phase**: the journal breaks
#   away as soon as the friction it needs reaches mu_k N instead of mu_s N.  The swing amplitude
#   hardly changes: stiction acts only during the few milliseconds of rolling.
# * An engine with one coefficient therefore reproduces the *aligned* reference, not the paper's
#   contact, and no step size or stiffness can fix that; only a change of the friction law can.
#   `exudyn-stiction` switches the coefficient after every step and `pymunk-tangent` has the same
#   switch as an option; the last lines above say how much of the reference's lengthening each
#   recovers.  Mind that an engine's "rolling" is defined differently: |slip| below a threshold
#   (eps1 for Exudyn, about 1e-6 m/s for pymunk), where the reference holds the slip at exactly zero.
#
# With a live kernel, the slider sets the single coefficient mu (mu_s = mu_k = mu) for Exudyn and
# for the reference, and re-runs both over the first swing end (about half a second each).

# %%
def single_mu(mu=0.13):
    """Exudyn and the reference with mu_s = mu_k = mu, slip speed and q1 around the first swing end."""
    c = load_case("paper", mu_kinetic=mu, mu_static=mu)
    r = simulate("coulomb", c, t_end=1.0)
    shown, labels = [r], [f"coulomb, mu = {mu:.2f}"]
    e = run("exudyn", c, t_end=1.0)
    if e is not None:
        shown.append(e)
        labels.append(f"exudyn, mu = {mu:.2f}")
    return plotting.compare(shown, channels=("q1", "slip"), labels=labels, window=(0.72, 0.84), shade=r)


fig = single_mu(one_mu.mu_kinetic)

try:
    import ipywidgets as widgets
    from IPython.display import display
except ImportError:
    widgets = None
    print("ipywidgets is not installed: no slider (pip install ipywidgets)")

if widgets is not None:
    mu_slider = widgets.FloatSlider(value=0.13, min=0.05, max=0.4, step=0.01, description="mu", continuous_update=False)
    out = widgets.Output()

    def redraw(change):
        with out:
            out.clear_output(wait=True)
            single_mu(change["new"])
            plt.show()

    mu_slider.observe(redraw, names="value")
    display(widgets.VBox([mu_slider, out]))

# %% [markdown]
# ## Summary

# %%
print(f"reference: chatter at {f_ref:.1f} Hz, RMS {rms_ref:.2f} deg at the bottom of the first swing")
for label, (tr, against) in engine_runs.items():
    amp, freq, size = errors(tr, against)
    print(f"{label:24s} default settings: swing-end error {amp:.4f} deg, chatter {freq:+5.1f} % in frequency,"
          f" {size:5.1f} % in amplitude, {tr.meta['wall_time']:.2f} s wall for {T_END} s")
