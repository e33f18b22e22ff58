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
# A general-purpose multibody engine knows nothing of the three regimes of Banerjee and Kane's
# journal-bearing model (A. K. Banerjee and T. R. Kane, *Modeling and Simulation of Rotor Bearing
# Friction*, Journal of Guidance, Control, and Dynamics 17(5), 1994).  It has a **contact** and a
# **friction law**, and it steps forward in time.  The project builds the journal-in-bearing
# contact in three engines (Exudyn, pymunk and MuJoCo), through their public APIs only, and holds
# each to the exact reference of [notebook 1](01_journal_bearing_pendulum.py).
#
# **Learning goals.**  After this notebook you can
#
# 1. say why a one-coefficient engine is compared with an *aligned* reference (mu_s = mu_k), and
#    what a static/kinetic switch gives back;
# 2. tell a penalty contact (Exudyn, MuJoCo's soft constraint) from a rigid, velocity-level one
#    (pymunk) by what they do to the contact-angle chatter: half swing by half swing (a small
#    difference), and as the step coarsens (where the rigid contact starts to bounce);
# 3. read a work-precision plot, and say why the swing amplitudes alone make every engine look fine;
# 4. recognise two ways a contact model fails that the pendulum's motion hides: a polygonal bore
#    (pymunk-ring) and a bouncing soft contact (MuJoCo with its stock settings).
#
# The series: [1. the model](01_journal_bearing_pendulum.py), [2. four friction
# models](02_four_friction_models.py), this notebook, [4. clearance matters](04_clearance_matters.py).
# The project's committed report, [`reports/paper/report.md`](../reports/paper/report.md), runs the
# same engines over 15 s with the same metrics (`comparisons.metrics`) and gives each a verdict under
# its discrepancy table.  Here the runs are 2.5 s (three swing ends), so that the notebook stays
# quick; the numbers are computed below and the text that quotes them is printed by the code, so it
# follows the engines' current defaults.  An engine whose package is not installed is skipped, and
# each figure says so instead of coming out blank.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from comparisons import load_case, metrics, simulate
from comparisons import plotting
from comparisons.run import registry

# %matplotlib inline

try:
    from IPython import get_ipython
    from IPython.display import Markdown, display
except ImportError:  # run as a plain script
    get_ipython = None


def say(text):
    """Text computed from the outputs: Markdown in a notebook, plain text in a script."""
    if get_ipython is not None and get_ipython() is not None:
        display(Markdown(text))
    else:
        print(text)


def not_drawn(what, why):
    print(f"[{what} not drawn: {why}]")


DEG = 180.0 / math.pi
T_END = 2.5  # s of simulated time per engine run
case = load_case("paper")
one_mu = case.with_values(mu_static=case.mu_kinetic)  # what a single friction coefficient can represent
f1 = metrics.contact_mode_frequency(case)
NAMES = registry.engine_names()  # every registered engine, whichever package registered it
print("registered engines:", ", ".join(NAMES))


def run(name, c, t_end=T_END, **settings):
    """simulate(), or None with a note if the engine's package is not installed here."""
    try:
        return simulate(name, c, t_end=t_end, **settings)
    except ImportError as exc:  # the registry raises EngineUnavailable, an ImportError, naming the package
        print(f"{name}: not available ({str(exc).split('; ')[0]}); skipped")
        return None


# %% [markdown]
# ## The engines
#
# The table is drawn from the registry (each adapter's description and what it can represent), so
# an engine added to the project appears here by itself:

# %%
VARIANTS = [(name, name, {}) for name in NAMES]  # (label, engine, settings)
if "pymunk-tangent" in NAMES and "pymunk-stiction" not in NAMES:  # the same switch, as a setting
    VARIANTS.append(("pymunk-tangent, switch", "pymunk-tangent", {"static_kinetic_switch": True}))
SIBLING = {"exudyn-stiction": "exudyn", "mujoco-stiction": "mujoco", "pymunk-stiction": "pymunk-tangent",
           "pymunk-tangent, switch": "pymunk-tangent"}  # a stiction variant and its one-coefficient engine

rows = ["| engine | what it is | contact | friction coefficients |", "|---|---|---|---|"]
for name in NAMES:
    cls = registry.adapter_class(name)
    caps = cls.capabilities
    rows.append(f"| `{name}` | {cls.description} | {caps.contact} | "
                f"{'mu_s and mu_k' if caps.static_and_kinetic_friction else 'one (mu_k)'} |")
if any(label == "pymunk-tangent, switch" for label, _, _ in VARIANTS):
    rows.append("| `pymunk-tangent`, `static_kinetic_switch = True` | the same, its coefficient set to mu_s after a "
                "stuck step | rigid | mu_s and mu_k |")
say("\n".join(rows))

# %% [markdown]
# *Penalty* (Exudyn) and MuJoCo's *soft constraint* let the journal sink a little into the bore and
# push it back, so the normal force is a spring's (the registry's column says *penalty* for both;
# this notebook calls MuJoCo's a soft constraint, a spring-damper its constraint solver enforces); a *rigid* contact (pymunk, Chipmunk2D) removes
# the approach velocity with an impulse every step.  MuJoCo, like pymunk, only collides convex
# shapes, so its adapter turns a plane to the bore's tangent before every step (`pymunk-tangent`
# does the same with a segment); `pymunk-ring` builds the bore as a polygon of straight sides.
#
# ## The reference each engine is held to
#
# An engine with one friction coefficient cannot represent mu_s = 0.15 > mu_k = 0.13, so it is
# compared with the reference run on the case **aligned** to what it can represent,
# mu_s = mu_k = 0.13: each adapter's `aligned_case` says which, as the project's harness does.  A
# stiction variant has both coefficients and is held to the paper's case.

# %%
ref = {"paper": simulate("coulomb", case, t_end=T_END), "one mu": simulate("coulomb", one_mu, t_end=T_END)}
REF_LABEL = {"paper": "coulomb, mu_s = 0.15 (paper)", "one mu": "coulomb, mu_s = mu_k"}
runs = {}  # label -> (trajectory, which reference)
for label, name, settings in VARIANTS:
    try:
        sim = registry.get(name)
    except ImportError as exc:  # the registry raises EngineUnavailable, an ImportError, naming the package
        print(f"{name}: not available ({str(exc).split('; ')[0]}); skipped")
        continue
    aligned = sim.aligned_case(case, **settings)  # the paper's case, or mu_s = mu_k for one coefficient
    against = "paper" if aligned.mu_static == case.mu_static else "one mu"
    tr = simulate(name, aligned, t_end=T_END, **settings)
    runs[label] = (tr, against)
    print(f"{label:24s} held to {REF_LABEL[against]:30s} dt = {tr.meta['settings']['dt']:.0e} s, "
          f"{tr.meta['wall_time']:.2f} s wall time for {T_END} s")
ONE = [label for label, (_, a) in runs.items() if a == "one mu"]
TWO = [label for label, (_, a) in runs.items() if a == "paper"]
if not runs:
    print("No engine is installed here (pip install -e '.[engines]'): the rest of the notebook shows the reference only.")

# %% [markdown]
# ## Against the reference
#
# The pendulum angle first.  The engines' q2 is indistinguishable from the reference's on a plot of
# q2 itself, so here is the **difference**, on the engine's sampling grid:

# %%
# one colour per engine, none of the phase shading's (rolling green, transition orange); a stiction variant has its
# one-coefficient engine's colour, dashed
FAMILY = {"exudyn": "C0", "mujoco": "C3", "pymunk-tangent": "C4", "pymunk-ring": "C5"}
SPARE = ["C9", "C6", "C8", "C7", "k"]
COLOUR, STYLE = {}, {}
for label in runs:
    base = SIBLING.get(label, label)
    if base not in FAMILY:
        FAMILY[base] = SPARE.pop(0) if SPARE else "0.4"
    COLOUR[label], STYLE[label] = FAMILY[base], "--" if label in SIBLING else "-"


def legend_outside(fig, ax=None, **kw):
    """The legend to the right of the figure, off the traces."""
    ax = ax or fig.axes[0]
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.97), fontsize=8, **kw)


if runs:
    fig, ax = plt.subplots(figsize=(9, 3.5))
    for label, (tr, against) in runs.items():
        r = ref[against].resample(tr.t)
        ax.plot(tr.t, (tr.q2 - r.q2) * DEG, STYLE[label], lw=1, color=COLOUR[label], label=f"{label} (vs {REF_LABEL[against]})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("q2 - q2_ref (deg)")
    ax.set_title("Pendulum angle: engine minus reference")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    legend_outside(fig)
else:
    not_drawn("q2 - q2_ref", "no engine is installed")

# %% [markdown]
# The contact is where they differ.  The first swing end, with the reference's rolling (green) and
# transition (orange) phases shaded; the one-coefficient engines with the aligned reference, the
# stiction variants with the paper's:

# %%
first_end = (0.70, 0.86)
for group, against in ((ONE, "one mu"), (TWO, "paper")):
    if not group:
        not_drawn(f"first swing end against {REF_LABEL[against]}", "no such engine is installed")
        continue
    fig = plotting.compare([ref[against]] + [runs[label][0] for label in group], channels=("q1", "slip", "normal_force"),
                           labels=[REF_LABEL[against]] + group, window=first_end, shade=ref[against])
    for ax in fig.axes:
        for line, label in zip(ax.get_lines(), [None] + group):
            line.set_color("k" if label is None else COLOUR[label])
            line.set_linestyle("-" if label is None else STYLE[label])
    fig.axes[0].legend()
    legend_outside(fig)
    fig.axes[0].set_title(f"First swing end: {', '.join(group)} against {REF_LABEL[against]}", fontsize=9)

# %% [markdown]
# The project's metrics (`metrics.compare_pair`, the report's definitions and tolerances, derived
# from the 0.1 deg swing-end requirement) give each engine its verdict; a selection, and every
# failure:

# %%
SHOWN = ("swing_amplitude_error", "q2_max_error", "q1_sliding_frequency_error", "q1_fast_amplitude_error",
         "rolling_time_total_error", "rolling_phase_count_difference", "contact_lost_share", "creep_median",
         "normal_force_range_error", "normal_force_hf_rms_error", "energy_dissipated_error")
table = {}  # label -> metric name -> Metric
cache = {}
for label, (tr, against) in runs.items():
    found, _ = metrics.compare_pair(case if against == "paper" else one_mu, ref[against], tr, cache=cache)
    table[label] = {m.name: m for m in found}


def cell(m, own_tolerance=False):
    """The value and its verdict; with `own_tolerance`, the engine's own tolerance too (value / tolerance)."""
    if m is None or m.value is None:
        return "n/a"
    mark = {True: "ok", False: "**FAIL**", None: ""}[m.passed]
    tol = f" / {m.tolerance:.3g}" if own_tolerance and m.tolerance is not None else ""
    return f"{m.value:.3g}{tol} {mark}"


if table:
    lines = ["| metric (unit) | tolerance | " + " | ".join(f"`{label}`" for label in table) + " |",
             "|---|---|" + "---|" * len(table)]
    for name in SHOWN:
        tols = {None if table[label].get(name) is None else table[label][name].tolerance for label in table}
        varies = len(tols) > 1
        tol = tols.pop() if not varies else "each engine's own: value / tolerance"
        tol = f"{tol:.3g}" if isinstance(tol, float) else ("none" if tol is None else tol)
        lines.append(f"| {name} ({metrics.CATALOGUE[name].unit}) | {tol} | "
                     + " | ".join(cell(table[label].get(name), varies) for label in table) + " |")
    say("\n".join(lines))
    failed = {label: [n for n, m in t.items() if m.passed is False] for label, t in table.items()}
    say("\n".join(f"* `{label}`: " + ("passes every metric of the catalogue" if not f else "fails " + ", ".join(f"`{n}`" for n in f))
                  for label, f in failed.items()))
else:
    failed = {}
    print("no engine is installed: no verdict table")

# %% [markdown]
# ## pymunk-ring's two failures
#
# The ring passes the swing amplitudes and fails the contact: the **chatter** (its frequency and its
# amplitude) and the **normal force** (its range, and its part above 4 f1).  Both failures come
# from its bore being a polygon.
#
# * The chatter is the journal centre swinging on a circle of radius R - r, a pendulum of that
#   length: $f_1 \propto (R-r)^{-1/2}$ ([notebook 4](04_clearance_matters.py)).  On a straight side
#   the centre moves on a straight line, a pendulum of infinite length: nothing pulls it back, and at
#   the corners the inelastic contact (elasticity 0) removes the velocity into the next side.  The
#   chatter is gone: the journal **dwells at the corners** (the plateaus of the ring's q1 in the
#   figure; a corner is a hollow the journal settles into, held by two sides) and crosses the flat
#   sides between them; its fast part is a few per cent of the reference's, and the frequency the
#   metric finds in that remainder is not the contact's mode.  Without the chatter, N is smooth where
#   the reference's oscillates, and its slow part sits above the reference's at the bottom of the
#   swing: the range error.
# * One might expect a spike in N at every corner crossing, where the contact normal turns by a whole
#   side's angle, 360 deg / N, within a step.  The outputs show none of its own.  Leaving out the
#   release (the first samples, as the metrics do: there the reference's own N spikes), the largest
#   differences in N's fast part sit within a few milliseconds of the reference's phase changes, the
#   swing-end rolls and break-aways (where the rolling also sweeps the journal across corners), and
#   away from those a corner crossing is no worse than a flat side (the printed maxima; in the figure,
#   the grey corner-crossing lines carry no spike).

# %%
ring_facts = {}
if "pymunk-ring" in runs:
    ring, against = runs["pymunk-ring"]
    n_sides = ring.meta["settings"]["segments"]
    side = 2 * math.pi / n_sides
    index = np.floor((ring.q1 - one_mu.q1_initial) / side + 0.5)  # sides centred on q1(0)
    corners = np.flatnonzero(np.diff(index) != 0) + 1
    dt = metrics.sampling_step(ring)
    high = np.abs(metrics.high_part(ring.normal_force, dt, f1) - metrics.high_part(ref[against].resample(ring.t).normal_force, dt, f1))
    near = np.zeros(ring.t.size, dtype=bool)
    for k in corners:
        near[max(k - 2, 0):k + 3] = True
    inner = metrics.inner_samples(ring.t, f1)  # the release left out, as the metrics do
    r_ph = ref[against].phase
    changes = ref[against].t[1:][r_ph[1:] != r_ph[:-1]]  # the reference's rolls and break-aways
    at_change = np.min(np.abs(ring.t[:, None] - changes[None, :]), axis=1) < 0.005
    i_max = int(np.argmax(np.where(inner, high, 0.0)))
    position = (ring.q1 - one_mu.q1_initial) / side + 0.5  # sides from the corner below, in sides
    from_corner = np.minimum(position % 1.0, 1.0 - position % 1.0)
    m_f, m_n = table["pymunk-ring"]["q1_sliding_frequency_error"], table["pymunk-ring"]["normal_force_hf_rms_error"]
    slow_max = [float(np.max(metrics.slow_part(x.normal_force, dt, f1)[metrics.inner_samples(x.t, f1)]))
                for x in (ref[against].resample(ring.t), ring)]
    ring_facts = dict(slow_max_ref=slow_max[0], slow_max_ring=slow_max[1], sides=n_sides, side_deg=side * DEG, corners=int(corners.size), freq_error=m_f.value,
                      freq_tol=m_f.tolerance, spike_change=float(high[inner & at_change].max()),
                      spike_corner=float(high[inner & ~at_change & near].max()),
                      spike_elsewhere=float(high[inner & ~at_change & ~near].max()),
                      spike_release=float(high[~inner].max()), t_max=float(ring.t[i_max]),
                      max_from_change=float(1e3 * np.min(np.abs(changes - ring.t[i_max]))),
                      dwell=float(100 * np.mean(from_corner[inner] < 0.25)),
                      q1_span=float(np.ptp(ring.q1[ring.t > 0.05]) * DEG),
                      range_error=table["pymunk-ring"]["normal_force_range_error"].value,
                      range_tol=table["pymunk-ring"]["normal_force_range_error"].tolerance,
                      hf_rms=m_n.value, hf_rms_tol=m_n.tolerance, amplitude=100 + table["pymunk-ring"]["q1_fast_amplitude_error"].value)
    v = ring_facts
    say(f"The ring has {v['sides']} sides of {v['side_deg']:.2f} deg; q1 spans {v['q1_span']:.1f} deg, so the journal "
        f"crosses {v['corners']} corners in {T_END} s; it spends {v['dwell']:.0f} % of the time within a quarter side of a "
        f"corner (50 % if it moved evenly): it dwells at the corners.  Its chatter frequency is {v['freq_error']:+.0f} % off the "
        f"reference's (tolerance {v['freq_tol']:.3g} %) and its chatter amplitude {v['amplitude']:.0f} % of the "
        f"reference's.  N above 4 f1, minus the reference's (absolute): {v['spike_release']:.1f} N in the release (left out "
        f"below); after it, at most {v['spike_change']:.1f} N within 5 ms of a phase change of the reference (the largest at "
        f"t = {v['t_max']:.3f} s, {v['max_from_change']:.1f} ms from one), and away from the phase changes "
        f"{v['spike_corner']:.1f} N within two samples of a corner crossing against {v['spike_elsewhere']:.1f} N on the flat "
        f"sides.  The metrics: N's slow range is {v['range_error']:+.3g} N off "
        f"(tolerance {v['range_tol']:.3g} N; the slow N's largest value {v['slow_max_ring']:.2f} N against the reference's "
        f"{v['slow_max_ref']:.2f} N), the RMS of its part above 4 f1 {v['hf_rms']:+.3g} N above the reference's (tolerance {v['hf_rms_tol']:.3g} N).")
    w0, w1 = 0.33, 0.45
    fig, ax = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for tr, label, colour in ((ref[against], REF_LABEL[against], "k"), (ring, "pymunk-ring", COLOUR["pymunk-ring"])):
        w = tr.window(w0, w1)
        ax[0].plot(w.t, w.q1 * DEG, lw=0.9, color=colour, label=label)
        ax[1].plot(w.t, w.normal_force, lw=0.9, color=colour, label=label)
    shown_index = index[(ring.t > w0) & (ring.t < w1)]
    for k in range(int(shown_index.min()) - 1, int(shown_index.max()) + 1):
        ax[0].axhline((one_mu.q1_initial + (k + 0.5) * side) * DEG, color="0.6", lw=0.6, ls=":")
    for k in corners[(ring.t[corners] > w0) & (ring.t[corners] < w1)]:
        ax[1].axvline(ring.t[k], color="0.75", lw=0.6)
    ax[0].set_ylabel("q1 (deg); dotted: corners")
    ax[1].set_ylabel("N (N); grey: corner\ncrossings (no spike on them)")
    ax[1].set_xlabel("t (s)")
    ax[0].set_title("pymunk-ring at the bottom of the first swing")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    ax[0].legend()
    legend_outside(fig)
else:
    not_drawn("pymunk-ring's q1 and N", "pymunk is not installed")

# %% [markdown]
# Does a finer polygon cure it?  The ring with 2, 4 and 8 times the default number of sides, over the
# first second (every side is a collision candidate, so a step costs in proportion to the sides):

# %%
finer = {}
if "pymunk-ring" in runs:
    ref_1s = simulate("coulomb", one_mu, t_end=1.0)
    for k in (1, 2, 4, 8):
        n = k * ring_facts["sides"]
        tr = simulate("pymunk-ring", one_mu, t_end=1.0, segments=n)
        m = {x.name: x for x in metrics.compare_pair(one_mu, ref_1s, tr).metrics}
        finer[n] = dict(freq=m["q1_sliding_frequency_error"].value, size=100 + m["q1_fast_amplitude_error"].value,
                        hf=m["normal_force_hf_rms_error"].value, range=m["normal_force_range_error"].value, wall=tr.meta["wall_time"])
        f = finer[n]
        print(f"{n:4d} sides: chatter {f['freq']:+6.1f} % in frequency, {f['size']:4.1f} % of the reference's amplitude; "
              f"N above 4 f1 {f['hf']:+.3f} N RMS, N's slow range {f['range']:+.3f} N off; {f['wall']:.2f} s wall for 1 s")
    say(f"From {min(finer)} to {max(finer)} sides N's part above 4 f1 shrinks (from {finer[min(finer)]['hf']:+.3f} to "
        f"{finer[max(finer)]['hf']:+.3f} N RMS) but the chatter does not come back: its frequency stays "
        f"{min(f['freq'] for f in finer.values()):+.0f} to {max(f['freq'] for f in finer.values()):+.0f} % off, its amplitude "
        f"below {max(f['size'] for f in finer.values()):.0f} % of the reference's.")
else:
    not_drawn("the finer rings", "pymunk is not installed")

# %% [markdown]
# More sides bring the corners closer together and the turn at each corner smaller, so N's fast
# part shrinks; but every side is still flat, and the journal centre still runs on straight lines between
# corners, where nothing restores the chatter.  `pymunk-tangent` keeps pymunk's solver and replaces
# the polygon by one segment turned to the bore's tangent every step, a curved bore to the journal:
# its row in the table above is the comparison.
#
# ## The chatter, half swing by half swing
#
# The reference's contact-angle oscillation, which the paper connects to bearing pitting, is
# essentially undamped while the contact slides one way: Coulomb friction is then $-\mu_k N\,\mathrm{sign}\,\sigma$
# with the slip $\sigma$ of one sign, a constant force that shifts the oscillation's centre and takes
# no energy out of it, and its amplitude follows the slowly changing load (below).  Each roll at a
# swing end ends it, and each break-away starts it anew.
# What an engine does to it shows in the **RMS of q1's fast part** (q1 minus its part below f1/5),
# over each half swing's sliding, and in 40 ms windows as a share of the reference's in the same
# window (its **decay after each break-away**).

# %%
HALF = metrics.pendulum_swing_ends(one_mu, ref["one mu"].t, ref["one mu"].q2, ref["one mu"].q2dot).t
WINDOW = 0.04  # s


def sliding_mask(tr, trim=10 / f1):
    """Sliding samples, `trim` away from any phase change and from the run's ends (the filter's edges)."""
    mask = (tr.phase == "sliding") & metrics.inner_samples(tr.t, f1)
    change = tr.t[1:][tr.phase[1:] != tr.phase[:-1]]
    for tc in change:
        mask &= np.abs(tr.t - tc) > trim
    return mask


def chatter_rms(tr, edges, mask):
    """RMS (deg) of q1's fast part over the masked samples between consecutive `edges`."""
    fast = metrics.fast_part(tr.q1, metrics.sampling_step(tr), f1)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = mask & (tr.t >= a) & (tr.t < b)
        out.append(float(np.sqrt(np.mean(fast[m] ** 2)) * DEG) if m.sum() > 50 else math.nan)
    return np.array(out)


per_half, windows, decay = {}, {}, {}
for against in ("one mu", "paper"):
    r = ref[against]
    per_half[REF_LABEL[against]] = chatter_rms(r, HALF, sliding_mask(r))
WIN = np.arange(0.05, T_END - 0.05, WINDOW)
for label, (tr, against) in runs.items():
    r = ref[against].resample(tr.t)
    mask = sliding_mask(tr) & sliding_mask(r)
    per_half[label] = chatter_rms(tr, HALF, mask) / chatter_rms(r, HALF, mask) * 100
    windows[label] = chatter_rms(tr, WIN, mask) / chatter_rms(r, WIN, mask) * 100
    decay[label] = []
    for a, b in zip(HALF[:-1], HALF[1:]):  # ln(share) against t over each half swing: its slope is -1/tau
        centre = WIN[:-1] + WINDOW / 2
        k = (centre > a) & (centre < b) & np.isfinite(windows[label]) & (windows[label] > 0)
        slope = np.polyfit(centre[k], np.log(windows[label][k]), 1)[0] if k.sum() > 3 else math.nan
        first = windows[label][k][0] if k.any() else math.nan
        decay[label].append((float(first), float(-1 / slope) if slope < 0 else math.inf))

say("The reference's chatter RMS per half swing (mu_s = mu_k): "
    + ", ".join(f"{x:.2f}" for x in per_half[REF_LABEL['one mu']]) + " deg; with the paper's mu_s: "
    + ", ".join(f"{x:.2f}" for x in per_half[REF_LABEL['paper']]) + " deg.  The engines', as a share of their reference's:")
lines = ["| engine | per half swing (% of the reference's) | first window after each break-away (%) | decay time over the half swing (s) |",
         "|---|---|---|---|"]
for label in runs:
    lines.append(f"| `{label}` | " + ", ".join(f"{x:.0f}" for x in per_half[label]) + " | "
                 + ", ".join(f"{a:.0f}" for a, _ in decay[label]) + " | "
                 + ", ".join("no decay" if not math.isfinite(tau) else f"{tau:.2g}" for _, tau in decay[label]) + " |")
if runs:
    say("\n".join(lines))

if runs:
    fig, ax = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={"height_ratios": (1, 1.6)})
    centre = WIN[:-1] + WINDOW / 2
    for against, colour in (("one mu", "k"), ("paper", "0.55")):
        r = ref[against]
        ax[0].plot(centre, chatter_rms(r, WIN, sliding_mask(r)), ".-", lw=0.9, color=colour, label=REF_LABEL[against])
    for label in runs:
        ax[1].plot(centre, windows[label], ".", ls=STYLE[label], lw=0.9, color=COLOUR[label], label=label)
    for a in ax:
        for te in HALF[1:]:
            a.axvline(te, color="0.7", lw=0.8, ls="--")
        a.grid(alpha=0.3)
    ax[1].axhline(100, color="k", lw=0.8)
    ax[0].set_ylabel("reference's chatter\nRMS (deg)")
    ax[1].set_ylabel("engine's chatter\n(% of its reference's)")
    ax[1].set_xlabel("t (s); dashed: swing ends")
    ax[0].set_title(f"Chatter in {1e3 * WINDOW:.0f} ms windows of sliding")
    fig.tight_layout()
    ax[0].legend()
    ax[1].legend()
    h0, l0 = ax[0].get_legend_handles_labels()
    h1, l1 = ax[1].get_legend_handles_labels()
    ax[0].get_legend().remove()
    ax[1].get_legend().remove()
    fig.legend(h0 + h1, l0 + l1, loc="upper left", bbox_to_anchor=(1.0, 0.97), fontsize=8)
else:
    not_drawn("chatter per window", "no engine is installed")

T_HALF = float(np.mean(np.diff(HALF)))
loss_per_half = {label: [100 * (1 - math.exp(-T_HALF / tau)) for _, tau in decay[label]] for label in runs}
if runs:
    say("\n".join(f"* `{label}` keeps {min(per_half[label]):.0f} to {max(per_half[label]):.0f} % of the reference's chatter "
                  f"per half swing; after each break-away it starts at {min(a for a, _ in decay[label]):.0f} to "
                  f"{max(a for a, _ in decay[label]):.0f} % and loses " + ", ".join(f"{x:.0f}" for x in loss_per_half[label])
                  + f" % of that share over the half swing ({T_HALF:.2f} s)." for label in runs))
    # ranked among the engines that keep a chatter (more than half the reference's in every half swing)
    mean_loss = {label: float(np.nanmean(x)) for label, x in loss_per_half.items() if np.nanmin(per_half[label]) > 50}
    ranked = sorted(mean_loss, key=mean_loss.get)
    spread = max(mean_loss.values()) - min(mean_loss.values())
    no_chatter = [label for label in runs if label not in mean_loss]
    say(("Leaving out " + ", ".join(f"`{x}`" for x in no_chatter) + " (no chatter to lose), ranked" if no_chatter else "Ranked")
        + " by the mean loss per half swing: " + ", ".join(f"`{label}` {mean_loss[label]:.0f} %" for label in ranked)
        + f".  The spread is {spread:.0f} points: half swing by half swing, a penalty contact and a rigid one differ "
        "little; the step study below separates them.")
    above = [(label, k + 1, x) for label in runs for k, x in enumerate(per_half[label]) if math.isfinite(x) and x > 105]
    if above:
        say("Above the reference's chatter (more than 105 %): " + ", ".join(f"`{label}` in half swing {k} ({x:.0f} %)"
                                                                          for label, k, x in above) + ".")

# %% [markdown]
# How to read it: the reference's chatter (top) is largest near the swing ends and smallest at the
# bottom of the swing, where the load, and with it the chatter's frequency, is highest: an
# oscillator whose frequency rises slowly keeps its energy over its frequency, so its amplitude
# falls as the frequency rises, and comes back as it falls.  That is why an engine is measured
# against the reference *in the same window* (bottom).  An engine at 100 % keeps the chatter; a share
# that returns near 100 % after each break-away and falls through the half swing means the engine
# restarts the chatter right and damps it with damping of its own (the reference's own chatter is
# not damped while it slides, so any decay is the engine's); the decay time is the time in which
# its share falls by a factor e ("no decay" where it does not fall), and the sentences below turn it
# into a loss per half swing.
#
# *What would you check?*  Where an engine restarts the chatter **above** the reference's (the
# sentence above lists any share clearly over 100 %, often a stiction variant), its break-away differs from
# the reference's: compare the friction ratio |F|/N just before it with mu_s, and the slip just after.
#
# ## Step size
#
# Each engine at its default step dt0 (set by the adapter from the case: 1/40 of the chatter's
# period, rounded to divide the 0.1 ms sampling), at 2 and 4 times it, and at half of it.  MuJoCo's
# contact references follow the step (its adapter derives them from dt), so a step study changes
# them too.  With the project's metrics:
#
# * the **swing-end amplitude error**, worst over the swing ends (the requirement is 0.1 deg);
# * the **chatter frequency error** (q1's mean frequency while sliding, against the reference's);
# * the **chatter amplitude** (RMS of q1's fast part while sliding, % of the reference's);
# * the **share of samples without contact** (a rigid or soft contact that bounces).

# %%
STEP_ENGINES = [n for n in ("exudyn", "mujoco", "pymunk-tangent") if n in runs]
FACTORS = (4, 2, 1, 0.5)
study = {}  # (engine, factor) -> dict, or a message
for name in STEP_ENGINES:
    default = runs[name][0]
    dt0 = default.meta["settings"]["dt"]
    for f in FACTORS:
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
        m = {x.name: x for x in metrics.compare_pair(one_mu, ref["one mu"], tr, cache=cache).metrics}
        study[name, f] = dict(wall=tr.meta["wall_time"], amp=abs(m["swing_amplitude_error"].value),
                              freq=m["q1_sliding_frequency_error"].value, size=100 + m["q1_fast_amplitude_error"].value,
                              lost=m["contact_lost_share"].value)
        s = study[name, f]
        print(f"{name:15s} dt = {dt:.1e} s ({f:g} dt0): {s['wall']:5.2f} s wall, swing-end error {s['amp']:.4f} deg, "
              f"chatter {s['freq']:+6.2f} % in frequency, {s['size']:5.1f} % of the reference's amplitude, "
              f"{s['lost']:.3g} % of samples without contact")
if not STEP_ENGINES:
    print("none of exudyn, mujoco, pymunk-tangent is installed: no step study")

# %%
trend = {}
BOUNCING = 1.0  # % of samples without contact above which a run counts as bouncing


def sentence(name):
    s = {f: study[name, f] for f in FACTORS if isinstance(study.get((name, f)), dict)}
    if 4 not in s or 0.5 not in s:
        return f"`{name}`: the study is incomplete here"
    coarse, fine = s[4], s[0.5]
    bouncing = [f for f in s if s[f]["lost"] > BOUNCING]  # lost contact: the chatter there is not the contact's
    trend[name] = dict(bouncing=bouncing, freq_coarse=coarse["freq"], freq_fine=fine["freq"], size_coarse=coarse["size"],
                       size_fine=fine["size"], lost_coarse=coarse["lost"], amp_max=max(x["amp"] for x in s.values()))
    coarser = [(f, s[f]["freq"]) for f in (2, 4) if f in s and f not in bouncing]
    if not coarser:
        way = "(it bounces at every coarser step: no trend)"
    elif len(coarser) == 1:
        way = f"**{'fast' if coarser[0][1] > 0 else 'slow'}** at {coarser[0][0]:g} dt0"
    else:
        way = ("**slow**" if max(x for _, x in coarser) < 0 else "**fast**" if min(x for _, x in coarser) > 0
               else "**fast** at 2 dt0 and **slow** at 4 dt0" if s[2]["freq"] > 0 else "**slow** at 2 dt0 and **fast** at 4 dt0")
    trend[name]["way"] = way.replace("*", "")
    text = (f"`{name}`'s chatter runs {way} as the step coarsens (frequency error "
            + ", ".join(f"{s[f]['freq']:+.2f} % at {f:g} dt0" + (" (bouncing)" if f in bouncing else "") for f in FACTORS if f in s)
            + f"); its chatter amplitude goes from {coarse['size']:.0f} % of the reference's at 4 dt0 to "
            f"{fine['size']:.0f} % at dt0/2")
    if coarse["lost"] > 0:
        text += f", and at 4 dt0 it loses contact in {coarse['lost']:.2g} % of the samples"
        text += (" (it bounces: its frequency and amplitude there are not a contact chatter, and the trend leaves "
                 "that step out)" if 4 in bouncing else "")
    return text + "."


if STEP_ENGINES:
    say("\n".join("* " + sentence(name) for name in STEP_ENGINES)
        + f"\n\nThe worst swing-end error anywhere in the study is "
          f"{max(s['amp'] for s in study.values() if isinstance(s, dict)):.3g} deg, against the 0.1 deg requirement.")

# %% [markdown]
# The swing-end errors stay far below the requirement at every step: the gross motion is easy.  The
# chatter is not: its frequency and amplitude converge only as the step shrinks, and the sign of the
# frequency error at a coarse step is each integrator's own, as the sentences above say engine by
# engine.  A step that is too coarse for a contact can show as lost contact: the journal bounces, and
# its chatter is then no longer the contact's.  If a setting is refused (a step that does not divide the
# sampling, say), the adapter says why in one line.
#
# ## Contact stiffness (Exudyn)
#
# A penalty contact trades stiffness for step size.  The adapter's default stiffness k0 lets the
# journal sink a thousandth of the clearance under the load at the bottom of the first swing
# (k0 = 1000 N_peak / (R - r)); here 5 times softer and 10 times stiffer (the damping stays at the
# adapter's damping ratio, whatever the stiffness):

# %%
stiffness = {}
if "exudyn" in runs:
    default = runs["exudyn"][0]
    k0 = default.meta["settings"]["contact_stiffness"]
    for f in (0.2, 1.0, 10.0):
        tr = default if f == 1.0 else simulate("exudyn", one_mu, t_end=T_END, contact_stiffness=k0 * f)
        m = {x.name: x for x in metrics.compare_pair(one_mu, ref["one mu"], tr, cache=cache).metrics}
        stiffness[f] = dict(tr=tr, sink=one_mu.weight / (k0 * f) / one_mu.clearance * 100,
                            freq=m["q1_sliding_frequency_error"].value, size=100 + m["q1_fast_amplitude_error"].value,
                            amp=abs(m["swing_amplitude_error"].value), wall=tr.meta["wall_time"])
        s = stiffness[f]
        print(f"k = {f:4.1f} k0: sinks {s['sink']:6.3f} % of the clearance under mg; chatter {s['freq']:+6.2f} % in frequency, "
              f"{s['size']:5.1f} % of the reference's amplitude; swing-end error {s['amp']:.4f} deg; {s['wall']:.2f} s wall")
    fig = plotting.compare([ref["one mu"]] + [s["tr"] for s in stiffness.values()], channels=("q1", "normal_force"),
                           labels=[REF_LABEL["one mu"]] + [f"exudyn, k = {f:g} k0" for f in stiffness], window=(0.36, 0.42))
    for a in fig.axes:  # k0 and 10 k0 lie almost on each other: dashed and dotted, so both show
        for line, ls in zip(a.get_lines(), ("-", "-", "--", ":")):
            line.set_linestyle(ls)
            line.set_linewidth(1.6 if ls == ":" else 1.0)
    legend_outside(fig)
    soft, stiff = stiffness[0.2], stiffness[10.0]
    say(f"From 0.2 k0 to 10 k0 the chatter frequency error goes from {soft['freq']:+.2f} % to {stiff['freq']:+.2f} % and "
        f"the chatter amplitude from {soft['size']:.0f} % to {stiff['size']:.0f} % of the reference's, at "
        f"{soft['wall']:.2f} and {stiff['wall']:.2f} s wall time.")
else:
    not_drawn("Exudyn's stiffness study", "exudyn is not installed")

# %% [markdown]
# (In the figure k0 is dashed and 10 k0 dotted: the two lie almost on each other.)  A softer
# contact lets the journal centre sit further out, as if the clearance were larger, and
# adds its own radial bounce; the stiffer one is closer to the rigid reference.  An implicit
# integrator such as Exudyn's takes the stiffer contact at the same step.
#
# ## Work-precision
#
# Error against wall time for every point of the step study (colour: engine; marker: step; a hollow
# marker is a run that bounces, whose chatter numbers are not a contact chatter); the dotted line is what the reference itself costs for the same 2.5 s, sampled every 0.1 ms.

# %%
MARKER = {4: "s", 2: "^", 1: "o", 0.5: "v"}
points = {name: [(f, study[name, f]) for f in FACTORS if isinstance(study.get((name, f)), dict)] for name in STEP_ENGINES}
if any(points.values()):
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for name, pts in points.items():
        pts = sorted(pts, key=lambda p: p[1]["wall"])
        wall = [s["wall"] for _, s in pts]
        for a, key, floor in zip(ax, ("amp", "freq", "size"), (1e-6, 1e-3, None)):
            y = [max(abs(s[key]), floor) if floor else s[key] for _, s in pts]
            a.plot(wall, y, "-", color=COLOUR[name], lw=1)
            for (f, p), w, v in zip(pts, wall, y):
                a.plot(w, v, MARKER[f], color=COLOUR[name], ms=6,
                       mfc="none" if p["lost"] > BOUNCING else COLOUR[name])  # hollow: bouncing
    ax[0].axhline(0.1, color="C3", ls="--", lw=1)
    ax[0].set_ylabel("worst swing-end amplitude error (deg)")
    ax[1].set_ylabel("|chatter frequency error| (%)")
    ax[2].set_ylabel("chatter amplitude (% of the reference's)")
    ax[2].axhline(100, color="k", lw=1)
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for a in ax:
        a.axvline(ref["one mu"].meta["wall_time"], color="k", ls=":", lw=1)
        a.set_xscale("log")
        a.xaxis.set_major_locator(LogLocator(base=10, subs=(1, 2, 5)))
        a.xaxis.set_major_formatter(plain)
        a.xaxis.set_minor_formatter(NullFormatter())
        a.set_xlabel("wall time for 2.5 s (s)")
        a.grid(alpha=0.3, which="both")
    for a in ax[:2]:
        a.set_yscale("log")
        a.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.0e}" if v < 1e-2 else f"{v:g}"))
        a.yaxis.set_minor_formatter(NullFormatter())
    handles = [Line2D([], [], color=COLOUR[n], lw=1, label=n) for n in points if points[n]]
    handles += [Line2D([], [], color="0.3", marker=MARKER[f], ls="", label=f"{f:g} dt0") for f in FACTORS]
    handles += [Line2D([], [], color="0.3", marker="o", mfc="none", ls="", label=f"hollow: bouncing\n(contact lost > {BOUNCING:g} %)")]
    handles += [Line2D([], [], color="C3", ls="--", lw=1, label="requirement, 0.1 deg"),
                Line2D([], [], color="k", ls=":", lw=1, label="reference (coulomb)")]
    fig.tight_layout()
    fig.legend(handles=handles, loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
else:
    not_drawn("the work-precision plot", "no engine of the step study is installed")

# %% [markdown]
# A work-precision plot on the swing amplitudes alone says every engine is fine at any of these
# steps, and the cheapest step wins.  On the contact's own dynamics the picture changes: the chatter
# needs the finer steps to get its frequency and amplitude right.  Which plot matters depends on the
# question: the pendulum's motion, or the bearing's.
#
# ## MuJoCo: a soft contact that bounces, and a stuck contact that creeps
#
# MuJoCo's contact is a *soft constraint*: its solver finds the contact force of a spring-damper
# whose time constant and impedance (`solref`, `solimp`) the model sets, with friction inside an
# elliptic cone.  The adapter's defaults (preset `expert`) derive those from the step: a deadbeat
# normal, a small flat impedance, hard friction rows.  What a user who does not tune runs is
# MuJoCo's own defaults (preset `stock`); `stiff` is a stiff contact on MuJoCo's stock impedance.
# Left: the **normal force** and the **contact fraction** (the share of a sample's steps with
# contact) with each preset.  Right: the `static-hold` case, the pendulum released in a rolling
# equilibrium that needs |F|/N = 0.14, between mu_k and mu_s: native MuJoCo (one coefficient) cannot
# hold it and slides, as the aligned reference does; the stiction variant holds it, but its
# regularized friction lets the stuck contact **creep**.
#
# "Held" is judged by the **pendulum**, not by q1: while the contact rolls, q1 turns r/(R - r)
# times as far as q2 (the rolling constraint), so a pendulum rocking by a hair swings q1 by a lot
# without any slip, and q1 at one instant says little.  A contact holds if q2 stays put: the test
# below compares how far q2 moves in the second with how far it moves with one coefficient, and the
# slip itself (its median, and the distance slid, the integral of the slip) says how the held
# contact creeps.

# %%
bounce, hold = {}, {}
hold_case = load_case("static-hold")
T_HOLD = 1.0
hold_ref = {"paper": simulate("coulomb", hold_case, t_end=T_HOLD, eps_limit=True),  # the case file's [run.reference]
            "one mu": simulate("coulomb", hold_case.with_values(mu_static=hold_case.mu_kinetic), t_end=T_HOLD, eps_limit=True)}
if "mujoco" in runs:
    for preset in ("expert", "stock", "stiff"):
        tr = runs["mujoco"][0] if preset == "expert" else run("mujoco", one_mu, t_end=1.0, preset=preset)
        w = tr.window(0.05, 1.0)
        lost = metrics.phase_runs(w.t, np.where(w.contact_fraction < 1, "lost", "held"), "lost")
        bounce[preset] = dict(tr=tr, share=float(100 * (1 - np.mean(w.contact_fraction))), losses=len(lost) / (w.t[-1] - w.t[0]),
                              n_max=float(w.normal_force.max()), first=float(lost[0][0]) if len(lost) else math.nan,
                              longest=float(1e3 * np.max(np.diff(lost, axis=1))) if len(lost) else 0.0)
    bounce_ref_max = float(ref["one mu"].window(0.05, 1.0).normal_force.max())
    for preset, b in bounce.items():
        print(f"mujoco, preset {preset:6s}: contact lost in {b['share']:5.2f} % of the steps, {b['losses']:5.0f} times a second "
              f"(longest {b['longest']:.1f} ms); N up to {b['n_max']:6.1f} N (reference {bounce_ref_max:.1f} N)")
for label, (tr, against) in runs.items():
    name, settings = next((n, s) for lab, n, s in VARIANTS if lab == label)
    c = registry.get(name).aligned_case(hold_case, **settings)
    h = simulate(name, c, t_end=T_HOLD, **settings)
    dq1, dq2 = np.diff(h.q1), np.diff(h.q2)
    hold[label] = dict(tr=h, two=against == "paper", change=float((h.q1[-1] - h.q1[0]) * DEG),
                       q2_moves=float(np.max(np.abs(h.q2 - h.q2[0])) * DEG), slid=float(abs(np.trapezoid(h.slip, h.t))),
                       wander=float(np.max(np.abs(h.q1 - h.q1[0])) * DEG), slip=float(np.median(np.abs(h.slip))),
                       rolling=float(np.mean(h.phase == "rolling")), drift=float(np.polyfit(h.t, (h.q1 - h.q1[0]) * DEG, 1)[0]),
                       lever=float(np.std(dq1) / np.std(dq2)) if np.std(dq2) > 0 else math.inf)  # drift removed
    x = hold[label]
    print(f"static-hold, {label:24s} q2 moves {x['q2_moves']:.2g} deg, the contact slides {1e6 * x['slid']:.3g} um, median "
          f"|slip| {x['slip']:.2g} m/s, {100 * x['rolling']:.0f} % of the samples rolling by its own test; q1 "
          f"{h.q1[0] * DEG:.4f} -> {h.q1[-1] * DEG:.4f} deg (at most {x['wander']:.3g} deg away)")
if "pymunk-ring" in hold:
    end_ring = float(hold["pymunk-ring"]["tr"].q1[-1] * DEG)
    print(f"pymunk-ring on static-hold ends at q1 = {end_ring:.2f} deg, "
          f"{'below' if end_ring < math.degrees(math.atan(hold_case.mu_kinetic)) else 'not below'} the kinetic friction angle "
          f"atan(mu_k) = {math.degrees(math.atan(hold_case.mu_kinetic)):.2f} deg")
hold_ref_facts = {}
for against, r in hold_ref.items():
    runs_r = metrics.phase_runs(r.t, r.phase, "rolling")
    hold_ref_facts[against] = dict(q2_moves=float(np.max(np.abs(r.q2 - r.q2[0])) * DEG), slid=float(abs(np.trapezoid(r.slip, r.t))),
                                   q1_min=float(r.q1.min() * DEG), t_q1_min=float(r.t[np.argmin(r.q1)]),
                                   slip_at_min=float(abs(r.slip[np.argmin(r.q1)])), q1_end=float(r.q1[-1] * DEG),
                                   first_roll=tuple(map(float, runs_r[0])) if len(runs_r) else None, rolls=len(runs_r))
    x = hold_ref_facts[against]
    print(f"static-hold, {REF_LABEL[against]:30s} q2 moves {x['q2_moves']:.2g} deg, the contact slides {1e6 * x['slid']:.3g} um, "
          f"q1 {r.q1[0] * DEG:.4f} -> {r.q1[-1] * DEG:.4f} deg, median |slip| {np.median(np.abs(r.slip)):.2g} m/s, "
          f"{x['rolls']} rolling phases")
kinetic_angle = math.degrees(math.atan(hold_case.mu_kinetic))
slide = float((hold_ref["one mu"].q1[-1] - hold_ref["one mu"].q1[0]) * DEG)  # q1's endpoint change, one coefficient
q2_slide = hold_ref_facts["one mu"]["q2_moves"]  # how far the pendulum moves with one coefficient
for x in hold.values():
    x["held"] = x["q2_moves"] < 0.1 * q2_slide  # the pendulum moves less than a tenth as far as with one coefficient
lever = hold_case.journal_radius / hold_case.clearance  # r / (R - r): q1's turn per q2's while rolling

# %%
if "mujoco" in runs:
    b = bounce["stock"]
    t0 = b["first"] if math.isfinite(b["first"]) else 0.2
    win = (t0 - 0.005, t0 + 0.025)
    fig, ax = plt.subplots(3, 2, figsize=(13, 7.5), sharex="col")
    presets = {"expert": "C1", "stock": "C4", "stiff": "C5"}
    for tr, label, colour, axes in [(ref["one mu"], REF_LABEL["one mu"], "k", (0,))] + [
            (bounce[p]["tr"], f"mujoco, preset {p}", c, (0,) if p != "stiff" else (1,)) for p, c in presets.items() if p in bounce]:
        w = tr.window(*win)
        for i in axes:
            ax[i, 0].plot(w.t, w.normal_force, lw=0.9, color=colour, label=label)
        ax[2, 0].plot(w.t, w.contact_fraction, lw=0.9, color=colour, label=label)
    ax[0, 0].set_ylabel("N (N)")
    ax[1, 0].set_ylabel("N (N), stiff preset")
    ax[2, 0].set_ylabel("contact fraction")
    ax[2, 0].set_xlabel("t (s)")
    ax[0, 0].set_title("native MuJoCo on the paper case (mu_s = mu_k), three presets", fontsize=9)
    shown = [(hold_ref["paper"], REF_LABEL["paper"], "k", "-"), (hold_ref["one mu"], REF_LABEL["one mu"], "0.3", "--")]
    shown += [(hold[x]["tr"], x, COLOUR[x], STYLE[x]) for x in ("mujoco", "mujoco-stiction") if x in hold]
    for tr, label, colour, ls in shown:
        ax[0, 1].plot(tr.t, (tr.q2 - tr.q2[0]) * DEG * 1e3, ls, lw=1, color=colour, label=label, zorder=3 if ls == "--" else 2)
    ax[0, 1].set_ylabel("q2 - q2(0) (mdeg)")
    ax[0, 1].set_title("static-hold: held or not (the pendulum)", fontsize=9)
    ax[0, 1].legend(fontsize=7, loc="lower left")
    for tr, label, colour, ls in shown[2:]:
        ax[1, 1].plot(tr.t, np.maximum(np.abs(tr.slip), 1e-12), ls, lw=0.8, color=colour, label=label)
    ax[1, 1].axhline(hold_case.eps_roll, color="0.6", lw=0.8, ls=":")
    ax[1, 1].set_yscale("log")
    ax[1, 1].set_ylabel("|slip| (m/s); dotted: eps1")
    ax[1, 1].set_title("the slip (the reference's held contact: exactly 0)", fontsize=9)
    for tr, label, colour, ls in shown[1:]:
        slid = np.concatenate([[0.0], np.cumsum(0.5 * (tr.slip[1:] + tr.slip[:-1]) * np.diff(tr.t))])
        ax[2, 1].plot(tr.t, np.maximum(np.abs(slid), 1e-12), ls, lw=1, color=colour, label=label)
    ax[2, 1].set_yscale("log")
    ax[2, 1].set_ylabel("|distance slid| (m)")
    ax[2, 1].set_xlabel("t (s)")
    ax[2, 1].set_title("creep: the distance slid, the integral of the slip (the reference's held contact: 0)", fontsize=9)
    for a in ax.flat:
        a.grid(alpha=0.3)
    fig.tight_layout()
    handles = [Line2D([], [], color="k", lw=1, label=REF_LABEL["one mu"])]
    handles += [Line2D([], [], color=c, lw=1, label=f"mujoco, preset {p}") for p, c in presets.items() if p in bounce]
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.27, 1.0), ncol=2, fontsize=8)
    say(f"With the adapter's defaults native MuJoCo keeps contact in every step ({bounce['expert']['share']:.2g} % lost, "
        f"N up to {bounce['expert']['n_max']:.0f} N, the reference's {bounce_ref_max:.0f} N).  With MuJoCo's stock settings "
        f"it bounces: contact lost in {bounce['stock']['share']:.2g} % of the steps, {bounce['stock']['losses']:.0f} times a "
        f"second, N up to {bounce['stock']['n_max']:.0f} N; the stiff contact on the stock impedance loses it in "
        f"{bounce['stiff']['share']:.0f} % of the steps, with spikes up to {bounce['stiff']['n_max']:.0f} N.  On "
        f"static-hold native MuJoCo {'holds' if hold['mujoco']['held'] else 'does not hold'} it: its pendulum moves "
        f"{hold['mujoco']['q2_moves']:.2g} deg in {T_HOLD:g} s (the aligned reference's {q2_slide:.2g} deg) and the contact "
        f"slides {1e6 * hold['mujoco']['slid']:.3g} um (the aligned reference's {1e6 * hold_ref_facts['one mu']['slid']:.3g} um).  "
        f"Its q1, like the aligned reference's, first slides down towards atan(mu_k) = {kinetic_angle:.2f} deg and later dips to "
        f"{hold_ref_facts['one mu']['q1_min']:.2f} deg (t = {hold_ref_facts['one mu']['t_q1_min']:.2f} s, the reference's "
        f"|slip| there {hold_ref_facts['one mu']['slip_at_min']:.1g} m/s: rolling, q1 turning r/(R - r) = {lever:.0f} times "
        f"as far as the pendulum); where q1 stands at the end of the run ({hold_ref_facts['one mu']['q1_end']:.2f} deg) is "
        "an accident of the run's length, which is why q1 is not the test.  "
        + (f"`mujoco-stiction` {'holds' if hold['mujoco-stiction']['held'] else 'does not hold'} it: its pendulum moves "
           f"{hold['mujoco-stiction']['q2_moves']:.2g} deg.  Its q1 rocks by up to {1e3 * hold['mujoco-stiction']['wander']:.2g} mdeg, "
           f"moving {hold['mujoco-stiction']['lever']:.0f} times as far as q2 step by step (the mean drift removed) (rolling: r/(R - r) = {lever:.0f}), so the "
           f"rocking is the pendulum rolling back and forth, not slip, with a drift of "
           f"{1e3 * hold['mujoco-stiction']['drift']:+.2g} mdeg/s (a line fitted to q1).  The creep is in the slip: a median "
           f"{hold['mujoco-stiction']['slip']:.2g} m/s, {1e6 * hold['mujoco-stiction']['slid']:.2g} um slid in {T_HOLD:g} s "
           "(bottom right), where the reference's slip is exactly 0."
           if "mujoco-stiction" in hold else "`mujoco-stiction` is not registered here."))
else:
    not_drawn("MuJoCo's bounce and creep", "mujoco is not installed")

# %% [markdown]
# The bounce is a property of settings, not of the engine: the stock soft contact lets the journal
# leave the bore for a few steps at a time (the longest loss is printed), and N comes back above the
# reference's largest value; the swing amplitudes never show it.  The creep is the price of MuJoCo's regularized friction: a stuck contact
# still slips at a rate set by the friction rows' softness (the adapter's `impratio` makes it
# small).
#
# *What would you check?*  The cell above prints where each engine's q1 ends on static-hold.  A
# polygonal bore can end **below** the kinetic friction angle (the cell prints whether `pymunk-ring`
# does): think of where its journal dwells (the corners, two sides holding it) and what the friction
# angle means there.
#
# ## What a single friction coefficient changes
#
# Stiction (mu_s > mu_k) matters only while the contact sticks.  The rolling per swing end (the
# report's definition: all rolling within the window between the midpoints to the neighbouring swing
# ends, `metrics.rolling_per_swing_end`), for the reference with both coefficients and with one, and
# for each engine; then what each stiction switch gives back of the reference's lengthening.

# %%
ends = metrics.pendulum_swing_ends(case, ref["paper"].t, ref["paper"].q2, ref["paper"].q2dot).t


def rolling_ms(tr):
    phases = metrics.phase_runs(tr.t, tr.phase, "rolling", min_samples=metrics.MIN_PHASE_SAMPLES)
    return 1e3 * metrics.rolling_per_swing_end(ends, phases, tr.t[0])


rolling = {REF_LABEL["paper"]: rolling_ms(ref["paper"]), REF_LABEL["one mu"]: rolling_ms(ref["one mu"])}
rolling.update({label: rolling_ms(tr) for label, (tr, _) in runs.items()})
lines = ["| | rolling at swing end 1, 2, 3 (ms) | mean (ms) |", "|---|---|---|"]
for label, x in rolling.items():
    lines.append(f"| {label} | " + ", ".join(f"{v:.1f}" for v in x) + f" | {np.mean(x):.2f} |")
say("\n".join(lines))
gain_ref = float(np.mean(rolling[REF_LABEL["paper"]]) - np.mean(rolling[REF_LABEL["one mu"]]))
amp_paper = np.abs(metrics.pendulum_swing_ends(case, ref["paper"].t, ref["paper"].q2, ref["paper"].q2dot).q2) * DEG
amp_one = np.abs(metrics.pendulum_swing_ends(one_mu, ref["one mu"].t, ref["one mu"].q2, ref["one mu"].q2dot).q2) * DEG
amp_change = float(np.max(np.abs(amp_paper[:3] - amp_one[:3])))
recovered = {}
for label in TWO:
    sibling = SIBLING.get(label)
    if sibling in rolling:
        g = float(np.mean(rolling[label]) - np.mean(rolling[sibling]))
        recovered[label] = dict(sibling=sibling, gain=g, share=100 * g / gain_ref)
say(f"Stiction lengthens the reference's rolling by {gain_ref:.2f} ms per swing end on average, and changes its swing-end "
    f"amplitudes by at most {amp_change:.4f} deg.  "
    + " ".join(f"`{label}` lengthens it by {r['gain']:+.2f} ms against `{r['sibling']}`, {r['share']:.0f} % of the reference's."
               for label, r in recovered.items()))
if hold:
    say(f"On static-hold, which only mu_s can hold (with one coefficient the pendulum moves {q2_slide:.2g} deg in {T_HOLD:g} s; "
        "held: less than a tenth of that): " + "; ".join(
        f"`{label}` " + ("holds it" if h["held"] else "does not hold it")
        + f" (the pendulum moves {h['q2_moves']:.2g} deg, the contact slides {1e6 * h['slid']:.2g} um; median slip "
          f"{h['slip']:.2g} m/s, {100 * h['rolling']:.0f} % of the samples rolling by the engine's own test)"
        for label, h in hold.items() if label in TWO) + ".")
    fooled = [label for label, h in hold.items() if label in TWO and not h["held"] and h["rolling"] > 0.5]
    if fooled:
        say(", ".join(f"`{x}`" for x in fooled) + " counts most samples as rolling (its slip below its own threshold) and "
            "still lets the pendulum move about as far as one coefficient does: an engine's own \"rolling\" is no hold.")

# %% [markdown]
# * In the reference, lowering mu_s to mu_k **shortens the rolling**: the journal breaks away as soon
#   as the friction it needs reaches mu_k N instead of mu_s N.  The swing amplitude hardly changes:
#   stiction acts only during the few milliseconds of rolling.
# * An engine with one coefficient therefore reproduces the *aligned* reference, not the paper's
#   contact, and no step size or stiffness can fix that; only a change of the friction law can.
#   Each stiction variant switches its coefficient to mu_s after a stuck step; the sentences above
#   say how much of the reference's lengthening each recovers and whether it holds `static-hold`.
#   Mind that an engine's "rolling" is its own test of a stuck step (a slip below a threshold, or its
#   friction strictly inside the cone), where the reference holds the slip at exactly zero, so a
#   switch can recover less, or more, than the reference's lengthening.
#
# ## Try it: a single coefficient
#
# The single coefficient mu (mu_s = mu_k = mu) for the reference and the one-coefficient engines,
# around the first swing end.

# %%
def single_mu(mu=0.13):
    """The reference and the installed one-coefficient engines with mu_s = mu_k = mu: q1 and the slip speed."""
    c = load_case("paper", mu_kinetic=mu, mu_static=mu)
    r = simulate("coulomb", c, t_end=1.0)
    shown, labels = [r], [f"coulomb, mu = {mu:.2f}"]
    for name in ("exudyn", "mujoco", "pymunk-tangent"):
        if name in runs:
            shown.append(simulate(name, c, t_end=1.0))
            labels.append(f"{name}, mu = {mu:.2f}")
    fig = plotting.compare(shown, channels=("q1", "slip"), labels=labels, window=(0.72, 0.84), shade=r)
    legend_outside(fig)
    return fig


fig = single_mu(one_mu.mu_kinetic)

# %%
try:
    from ipywidgets import FloatSlider, interact
except ImportError:
    interact = None
    print("ipywidgets is not installed: no slider (pip install ipywidgets)")

if interact is not None:
    def _view(mu):
        single_mu(mu)
        plt.show()

    interact(_view, mu=FloatSlider(value=0.13, min=0.05, max=0.4, step=0.01, description="mu", continuous_update=False))

# %% [markdown]
# *In a static rendering of this notebook (the docs site, a rendered `.ipynb`) the slider does
# nothing: there is no kernel behind it.  The figure above is the default, mu = 0.13.*
#
# ## Exercises
#
# **1.**  The reference's chatter frequency follows from a pendulum of length R - r.  What is it for
# a journal on a *flat* side of pymunk-ring's polygon, and what does that predict for the ring's
# chatter?
#
# <details><summary>Answer</summary>
#
# $f_1 = \frac{1}{2\pi}\sqrt{g(mL^2+J)/((R-r)J)}$ goes to zero as the radius of the surface the
# journal centre runs on goes to infinity: on a flat side there is no restoring force, and at each
# corner the inelastic contact (elasticity 0) removes the velocity into the next side.  No chatter is
# predicted, and none is found: the ring's fast amplitude is a small share of the reference's, and
# the frequency error its row prints is that of the small remainder, not of a contact mode.
#
# </details>
#
# **2.**  The default step is 1/40 of the chatter's period.  How many steps per period does an
# engine take at 4 dt0, and what does the step study say happens there?
#
# <details><summary>Answer</summary>
#
# 40 / 4 = 10.  The cell below prints dt0 and the chatter period of the reference; at 4 dt0 the frequency
# error and the amplitude of each engine are printed in the step study.  With ten steps per period
# the chatter's **amplitude** is the quantity far from converged (every engine's is further from
# 100 % than its frequency error is from 0), and a rigid contact may lose contact there: the share
# of samples without contact is printed too.  The period printed is the reference's q1 mean
# frequency while sliding over the 2.5 s of the aligned case, one of several windows on the same
# chatter: notebook 1 explains why it runs faster than f1, and notebooks 2 and 4 quote it over the
# report's 15 s and at the bottom of a swing, where the load is largest.
#
# </details>
#
# **3.**  A penalty contact of stiffness k carries the load N by sinking N / k into the bore.  With
# k0 = 1000 N_peak / (R - r), how far does the journal sink under its weight mg, in clearances?
#
# <details><summary>Answer</summary>
#
# mg / k0 = (R - r) mg / (1000 N_peak), a thousandth of the clearance times mg / N_peak.  N_peak, the
# load at the bottom of the first swing, is larger than mg (the centripetal load of the swing,
# [notebook 1](01_journal_bearing_pendulum.py)), so a little less than a thousandth: the cell below
# prints N_peak and the sinking, as the stiffness study does at k = 1 k0.
#
# </details>

# %%
# checks for the exercises
print(f"1. pymunk-ring's chatter frequency: {ring_facts['freq_error']:+.0f} % off the reference's" if ring_facts
      else "1. pymunk-ring is not installed here")
period = 1 / metrics.mean_frequency(metrics.fast_part(ref['one mu'].q1, 1e-4, f1), 1e-4, sliding_mask(ref['one mu']))
dt0s = {name: runs[name][0].meta["settings"]["dt"] for name in STEP_ENGINES}
print(f"2. the reference's chatter period while sliding (its mean frequency over {T_END} s of the aligned case, "
      f"{1 / period:.0f} Hz; f1 = {f1:.0f} Hz): {1e3 * period:.2f} ms; "
      + ", ".join(f"{name} dt0 = {1e3 * d:.2f} ms, {period / (4 * d):.1f} steps per period at 4 dt0" for name, d in dt0s.items()))
if "exudyn" in runs:
    n_peak = runs["exudyn"][0].meta["settings"]["contact_stiffness"] * one_mu.clearance / 1000
    print(f"3. N_peak = {n_peak:.1f} N = {n_peak / one_mu.weight:.2f} mg: sinks {100 * one_mu.weight / n_peak / 1000:.3f} % "
          f"of the clearance under mg")

# %% [markdown]
# ## Summary

# %%
if runs:
    lines = ["| engine | held to | swing-end error (deg) | chatter frequency (%) | chatter amplitude (% of ref.) | failed metrics | wall time (s) |",
             "|---|---|---|---|---|---|---|"]
    for label, (tr, against) in runs.items():
        t = table[label]
        lines.append(f"| `{label}` | {REF_LABEL[against]} | {abs(t['swing_amplitude_error'].value):.2g} | "
                     f"{t['q1_sliding_frequency_error'].value:+.2f} | {100 + t['q1_fast_amplitude_error'].value:.0f} | "
                     f"{len(failed[label])} | {tr.meta['wall_time']:.2f} |")
    say("\n".join(lines))
else:
    print("no engine is installed: the summary has the reference only")
print(f"reference (coulomb): {ref['one mu'].meta['wall_time']:.2f} s wall for {T_END} s")
