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
# # 2. Four friction models, one pendulum
#
# Banerjee & Kane compare the two-angle Coulomb model of notebook 1 with three friction laws that
# need no contact point at all: the journal simply turns about its centre, the pendulum has **one**
# angle q (= q2), and friction is a torque on it,
#
# $$(mL^2 + J)\,\ddot q + mgL\sin q = -\tau .$$
#
# | model | friction torque tau | paper |
# |---|---|---|
# | **Coulomb** | none: a force F at the contact point C, two angles, three regimes (notebook 1) | Eqs. 1-10 |
# | **Dahl** | $\dot\tau = \gamma\,\dot q\,(1 - \frac{\tau}{\tau_s}\mathrm{sign}\,\dot q)^2$: a stiff spring (gamma) that saturates at tau_s | Eqs. 11-12 |
# | **friction circle** | $\mu_k r\,\lvert\mathbf R\rvert\,\mathrm{sign}\,\dot q$, R the resultant of gravity and inertia forces (implicit in q'') | Eqs. 13-14 |
# | **viscous** | $c\,\dot q$ | Eq. 17 |
# | viscous, power law | $(\frac{R}{R-r})^{2k-1}(\frac{\nu w d\,\dot q}{N})^k N r\,\mathrm{sign}\,\dot q$ (shown in the figure, not discussed) | Eqs. 15-16 |
#
# This notebook runs them side by side (the paper's Fig. 3), measures what each costs, shows where
# they agree and where they do not, and then asks the question the paper leaves open: **which
# Dahl tau_s and which viscous c dissipate like Coulomb friction?**  It fits them.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import minimize_scalar

from comparisons import load_case, simulate
from comparisons import plotting

# %matplotlib inline

IN, LBF = 0.0254, 4.4482216152605
IN_LBF = IN * LBF  # torque: 1 in lbf in N m
DEG = 180.0 / math.pi
MODELS = ("coulomb", "dahl", "friction-circle", "viscous", "viscous-power")

case = load_case("paper")
print(f"Dahl: gamma = {case.dahl_stiffness / IN_LBF:.0f} in lbf/rad, tau_s = {case.dahl_saturation_torque / IN_LBF:.2f} in lbf")
print(f"viscous: c = {case.viscous_coefficient / IN_LBF:.2f} in lbf s/rad;  friction circle: mu_k = {case.mu_kinetic}")

# %% [markdown]
# ## Side by side: the paper's Fig. 3
#
# 15 s from the release at 45 deg, every model with the paper's parameters:

# %%
runs = {name: simulate(name, case, t_end=15.0) for name in MODELS}
fig = plotting.paper_figure_3(list(runs.values()))

# %% [markdown]
# The paper calls these curves "essentially the same".  At the first swings they are; after 15 s
# they are not (next cells).  First, what each costs.
#
# ## What each costs

# %%
print(f"{'model':16s} {'steps':>7s} {'rhs calls':>10s} {'switches':>9s} {'wall (s)':>9s}")
for name, tr in runs.items():
    s = tr.meta["solver"]
    switches = sum(len(v) for v in tr.events.values())
    print(f"{name:16s} {s['n_steps']:7d} {s['n_rhs']:10d} {switches:9d} {tr.meta['wall_time']:9.3f}")

# %% [markdown]
# The Coulomb model takes 60 to 230 times more steps.  Its step is set by the contact-angle
# oscillation at about 250 Hz (some 20 steps per period), the one-angle models' by the 0.67 Hz swing;
# Dahl needs a few more for its stiff pre-sliding spring at every reversal.  Coulomb also has
# about 225 regime switches to locate in 15 s.  All run in well under a second here because the
# project compiles them (numba), but in a machine with many bearings the difference is the
# paper's closing argument for a simpler model.
#
# ## Where they agree, where they do not
#
# Compare the **swing ends**: the amplitude |q2| each time q2' changes sign.

# %%
def swing_ends(tr, min_separation=0.3):
    """(t, q2) at the sign changes of q2' (q2 interpolated linearly), the release as swing end 0;
    crossings closer than min_separation s to the previous one (chatter) are dropped."""
    v = tr.q2dot
    i = np.flatnonzero(np.signbit(v[1:]) != np.signbit(v[:-1]))
    u = v[i] / (v[i] - v[i + 1])
    t = tr.t[i] + u * (tr.t[i + 1] - tr.t[i])
    q = tr.q2[i] + u * (tr.q2[i + 1] - tr.q2[i])
    keep_t, keep_q = [tr.t[0]], [tr.q2[0]]
    for a, b in zip(t, q):
        if a - keep_t[-1] > min_separation:
            keep_t.append(a)
            keep_q.append(b)
    return np.array(keep_t), np.abs(np.array(keep_q))


ends = {name: swing_ends(tr) for name, tr in runs.items()}
t_ref, a_ref = ends["coulomb"]
print(f"{'model':16s} {'ends':>4s} {'|q2| at the last (deg)':>22s} {'loss per half swing (deg)':>26s}")
for name, (t, a) in ends.items():
    loss = -np.diff(a) * DEG
    print(f"{name:16s} {a.size:4d} {a[-1] * DEG:22.2f} {loss[0]:12.3f} first, {loss[-1]:.3f} last")

fig, ax = plt.subplots(1, 2, figsize=(11, 4))
for name, (t, a) in ends.items():
    ax[0].plot(t, a * DEG, "o-", ms=3, label=name)
    n = min(a.size, a_ref.size)
    ax[1].plot(t[:n], (a[:n] - a_ref[:n]) * DEG, "o-", ms=3, label=name)
ax[0].set_ylabel("swing-end amplitude |q2| (deg)")
ax[1].set_ylabel("minus Coulomb's (deg)")
for a in ax:
    a.set_xlabel("t (s)")
    a.grid(alpha=0.3)
ax[0].legend(fontsize=8)
fig.tight_layout()

# %% [markdown]
# * **Friction circle and Coulomb agree** to about 0.1 deg over 15 s.  That is no accident: the
#   friction circle *is* the sliding Coulomb contact seen from the journal's centre.  The contact
#   force is inclined to the normal by the friction angle arctan(mu_k), so its line of action
#   passes O' at the distance r sin(arctan mu_k), close to mu_k r (notebook 1 measured the contact
#   point sitting arctan(mu_k) to one side of the arm).  Its torque follows the load, as Coulomb's does.
# * **Dahl and viscous with the paper's parameters lose amplitude much more slowly** than Coulomb:
#   after 15 s they end 8 and 5 deg higher.
# * **The shapes differ**: Coulomb-like friction (a torque independent of speed) takes a nearly
#   constant amplitude per half swing, so the envelope is a straight line and the pendulum stops
#   at a finite angle; viscous friction takes a constant *fraction*, the envelope is exponential and
#   never reaches zero.
# * **What only Coulomb has**: q1, the 250 Hz chatter of the contact, the rolling phases and the
#   oscillating normal force (notebook 1).  None of the one-angle models can say anything about them.
#
# The torques themselves, over one half swing:

# %%
fig, ax = plt.subplots(figsize=(9, 4))
for name in ("coulomb", "friction-circle", "dahl", "viscous"):
    w = runs[name].window(0.78, 1.55)
    ax.plot(w.t, -np.sign(w.q2dot) * w.friction_torque / IN_LBF, lw=0.6 if name == "coulomb" else 1.5, label=name)
ax.axhline(case.mu_kinetic * case.journal_radius * case.weight / math.sqrt(1 + case.mu_kinetic**2) / IN_LBF,
           color="k", ls=":", lw=1, label="mu_k r mg / sqrt(1 + mu_k^2)")
ax.set_xlabel("t (s)")
ax.set_ylabel("friction torque opposing q' (in lbf)")
ax.set_title("Friction torque on the pendulum from one swing end to the next")
ax.legend(fontsize=8, loc="lower center", ncol=3)
ax.grid(alpha=0.3)
fig.tight_layout()

# %% [markdown]
# ## How big is the Coulomb torque?
#
# Quasi-statically, the bearing's contact force balances the weight.  It has the normal component
# N and the friction component mu_k N, so $N\sqrt{1+\mu_k^2} = mg$, and the friction torque about
# the journal centre is
#
# $$\tau_C = \mu_k N r = \frac{\mu_k\, r\, mg}{\sqrt{1+\mu_k^2}} \approx 0.13 \times 1\ \mathrm{in} \times 10\ \mathrm{lbf} \approx 1.3\ \mathrm{in\,lbf}.$$
#
# The paper's Dahl saturation torque is **tau_s = 0.8 in lbf**, 60 % of that: its Dahl pendulum
# *must* decay more slowly than its Coulomb pendulum, and it does (above).  The figure also shows
# that 1.3 in lbf is still too low: while the pendulum swings, the bearing carries the centripetal
# load as well as the weight (up to 1.5 mg at the bottom of the first swing), so the torque the
# Coulomb contact actually applies is larger.  The torque that dissipates Coulomb's energy is the
# energy lost over the angle travelled:

# %%
quasi_static = case.mu_kinetic * case.journal_radius * case.weight / math.sqrt(1 + case.mu_kinetic**2)
coulomb = runs["coulomb"]
travel = np.trapezoid(np.abs(coulomb.q2dot), coulomb.t)  # rad travelled by the pendulum in 15 s
effective = -coulomb.friction_work[-1] / travel
print(f"quasi-static torque mu_k r mg / sqrt(1 + mu_k^2)    {quasi_static / IN_LBF:.3f} in lbf")
print(f"Coulomb run: friction work / angle travelled       {effective / IN_LBF:.3f} in lbf  "
      f"({-coulomb.friction_work[-1]:.3f} J over {travel:.2f} rad)")
print(f"paper's Dahl tau_s                                 {case.dahl_saturation_torque / IN_LBF:.3f} in lbf")

# %% [markdown]
# ## Fitting Dahl and viscous friction to Coulomb
#
# Choose tau_s (Dahl) and c (viscous) so that the swing-end amplitudes over 15 s match Coulomb's
# in the least-squares sense.  Each trial is a `load_case("paper", dahl_saturation_torque=...)`
# and a 15 s run (sampled every millisecond: enough for the swing ends, and a tenth of the output);
# a one-dimensional bounded search (`scipy.optimize.minimize_scalar`) needs a dozen runs of a
# fraction of a second each.

# %%
def envelope_mismatch(model, key, value, unit):
    """Sum of squared swing-end amplitude differences to Coulomb (deg^2), for case key = value [unit]."""
    trial = load_case("paper", **{key: f"{value} {unit}"})
    _, a = swing_ends(simulate(model, trial, t_end=15.0, sample_dt=1e-3))
    n = min(a.size, a_ref.size)
    missing = a_ref.size - n  # a trial that stops swinging early is penalised per missing swing end
    return float(np.sum(((a[:n] - a_ref[:n]) * DEG) ** 2) + 100.0 * missing)


fits = {}
for model, key, unit, bounds in (("dahl", "dahl_saturation_torque", "in*lbf", (0.3, 3.0)),
                                 ("viscous", "viscous_coefficient", "in*lbf*s/rad", (0.1, 3.0))):
    result = minimize_scalar(lambda v: envelope_mismatch(model, key, v, unit), bounds=bounds, method="bounded",
                             options={"xatol": 1e-3})
    fits[model] = result
    rms = math.sqrt(result.fun / a_ref.size)
    print(f"{model:8s} {key} = {result.x:.3f} {unit}   ({result.nfev} runs, RMS amplitude mismatch {rms:.3f} deg)")

tau_fit, c_fit = fits["dahl"].x, fits["viscous"].x
# the viscous c that takes the energy of a constant torque per swing, at the mean amplitude:
# c pi omega A^2 / 2 = 2 tau A per half swing -> c = 4 tau / (pi omega A)
omega = math.sqrt(case.mass * case.gravity * case.arm_length / case.pivot_inertia)
c_energy = 4 * effective / (math.pi * omega * np.mean(a_ref))
print()
print(f"{'':26s} {'paper':>8s} {'fitted':>8s} {'estimate':>9s}")
print(f"{'Dahl tau_s (in lbf)':26s} {case.dahl_saturation_torque / IN_LBF:8.3f} {tau_fit:8.3f} {effective / IN_LBF:9.3f}  (Coulomb's effective torque)")
print(f"{'viscous c (in lbf s/rad)':26s} {case.viscous_coefficient / IN_LBF:8.3f} {c_fit:8.3f} {c_energy / IN_LBF:9.3f}  (4 tau / (pi omega A), mean A)")

# %% [markdown]
# The fitted tau_s lands on Coulomb's effective torque: a Dahl torque saturates within a fraction
# of a degree after every reversal (gamma is large), so it acts as a constant torque.  The paper's
# 0.8 in lbf is about half of it.  The fitted c is about 1.5 times the paper's 0.5.  The envelopes,
# with the paper's and the fitted values:

# %%
fitted = {
    "dahl": simulate("dahl", load_case("paper", dahl_saturation_torque=f"{tau_fit} in*lbf"), t_end=15.0, sample_dt=1e-3),
    "viscous": simulate("viscous", load_case("paper", viscous_coefficient=f"{c_fit} in*lbf*s/rad"), t_end=15.0, sample_dt=1e-3),
}
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
ax[0].plot(t_ref, a_ref * DEG, "ko-", ms=4, label="coulomb")
ax[1].axhline(0.0, color="k", lw=1)
for i, name in enumerate(("dahl", "viscous")):
    for label, tr, style in (("paper", runs[name], ":"), ("fitted", fitted[name], "-")):
        t, a = swing_ends(tr)
        n = min(a.size, a_ref.size)
        ax[0].plot(t, a * DEG, style, marker="o", ms=3, color=f"C{i + 1}", label=f"{name}, {label}")
        ax[1].plot(t[:n], (a[:n] - a_ref[:n]) * DEG, style, marker="o", ms=3, color=f"C{i + 1}", label=f"{name}, {label}")
ax[0].set_ylabel("swing-end amplitude (deg)")
ax[1].set_ylabel("minus Coulomb's (deg)")
ax[1].set_ylim(-1.5, 1.5)
for a in ax:
    a.set_xlabel("t (s)")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
fig.tight_layout()

# %% [markdown]
# * **Dahl, fitted**, stays within a few tenths of a degree of Coulomb for all 15 s.  What is left
#   is that Coulomb's torque follows the load, which falls as the swings shrink: Coulomb's loss
#   per half swing drops from about 1.0 to 0.85 deg, Dahl's constant torque takes the same each time.
#   The friction circle, with mu_k alone and no fitted parameter, does better.
# * **Viscous, fitted**, cannot match: the exponential envelope is too steep at the start and too
#   flat at the end, the residual bows by about half a degree.  A viscous c fitted on one amplitude
#   range is wrong on another.
# * So the honest reading of Fig. 3 is: the *shape* of the gross motion is reproduced by all four
#   laws, its *rate of decay* only when the simple laws' parameters are chosen to match (and the
#   paper's are not), and nothing about the contact by any but Coulomb.
#
# ## Try it by hand
#
# With a live kernel, the sliders re-run Dahl and viscous friction (a tenth of a second each)
# against Coulomb's envelope.  The figure below is drawn once at the fitted values, so that the
# notebook reads the same when it runs headless.

# %%
def envelopes(tau_s=tau_fit, c=c_fit):
    """Swing-end envelopes of Dahl (tau_s, in lbf) and viscous (c, in lbf s/rad) against Coulomb."""
    fig, ax = plt.subplots(figsize=(8, 3.6))
    ax.plot(t_ref, a_ref * DEG, "ko-", ms=4, label="coulomb")
    for name, key, value, unit in (("dahl", "dahl_saturation_torque", tau_s, "in*lbf"),
                                   ("viscous", "viscous_coefficient", c, "in*lbf*s/rad")):
        t, a = swing_ends(simulate(name, load_case("paper", **{key: f"{value} {unit}"}), t_end=15.0, sample_dt=1e-3))
        ax.plot(t, a * DEG, "o-", ms=3, label=f"{name} ({value:.2f})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("swing-end amplitude (deg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


fig = envelopes()

try:
    import ipywidgets as widgets
    from IPython.display import display
except ImportError:
    widgets = None
    print("ipywidgets is not installed: no sliders (pip install ipywidgets)")

if widgets is not None:
    tau_slider = widgets.FloatSlider(value=round(tau_fit, 2), min=0.2, max=3.0, step=0.05, description="tau_s (in lbf)",
                                     continuous_update=False, style={"description_width": "initial"})
    c_slider = widgets.FloatSlider(value=round(c_fit, 2), min=0.1, max=2.0, step=0.05, description="c (in lbf s/rad)",
                                   continuous_update=False, style={"description_width": "initial"})
    out = widgets.Output()

    def redraw(change=None):
        with out:
            out.clear_output(wait=True)
            envelopes(tau_slider.value, c_slider.value)
            plt.show()

    tau_slider.observe(redraw, names="value")
    c_slider.observe(redraw, names="value")
    display(widgets.VBox([widgets.HBox([tau_slider, c_slider]), out]))
