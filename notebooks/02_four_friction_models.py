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
# Banerjee & Kane (*Modeling and Simulation of Rotor Bearing Friction*, Journal of Guidance,
# Control, and Dynamics 17(5), 1994) compare the two-angle Coulomb model of
# [notebook 1](01_journal_bearing_pendulum.py) with three friction laws that need no contact point
# at all: the journal simply turns about its centre, the pendulum has **one** angle q (= q2), and
# friction is a torque on it (Eq. 11),
#
# $$(mL^2 + J)\,\ddot q + mgL\sin q = -\tau .$$
#
# **Learning goals.**  After this notebook you can
#
# 1. state the four friction laws and what each needs as parameters (the paper's power law
#    corrected);
# 2. construct the **friction circle** from the Coulomb contact force and say why it tracks
#    Coulomb friction over the gross motion;
# 3. read the paper's Fig. 3 critically: which of its "essentially the same" survive a
#    measurement, and why;
# 4. fit a simple law's parameter to the exact model, and say what a fit can and cannot fix.
#
# The series: [1. the model](01_journal_bearing_pendulum.py), this notebook,
# [3. engines](03_engines.py), [4. clearance matters](04_clearance_matters.py).
# The project's committed report, [`reports/paper/report.md`](../reports/paper/report.md), judges
# the paper's claims about Fig. 3 in its claims table (*dahl-same*, *friction-circle-damped*,
# *viscous-reproduces*, *gross-motion-equal*); this notebook shows, with its own runs, where those
# verdicts come from.  Corrected equations: [`analytic/EQUATIONS.md`](../analytic/EQUATIONS.md).
# Units: SI (N m for torques), with the paper's in lbf beside its parameter values.
#
# | model | friction torque $\tau$ | paper |
# |---|---|---|
# | **Coulomb** | none: a force F at the contact point C, two angles, three regimes (notebook 1) | Eqs. 1-10 |
# | **Dahl** | $\dot\tau = \gamma\,\dot q\,(1 - \frac{\tau}{\tau_s}\mathrm{sign}\,\dot q)^2$: a stiff spring ($\gamma$) that saturates at $\tau_s$ | Eqs. 11-12 |
# | **friction circle** | $\mu_k r\,\lvert\mathbf R\rvert\,\mathrm{sign}\,\dot q$, $\mathbf R$ the load on the bearing (gravity and inertia forces, Eq. 13; implicit in $\ddot q$) | Eqs. 13-14 |
# | **viscous** | $c\,\dot q$ | Eq. 17 |
# | **viscous, power law** | $(\frac{R}{R-r})^{2k-1}(\frac{\eta\, w\, d\,\lvert\dot q\rvert}{N})^k N r\,\mathrm{sign}\,\dot q$, $N = m(L\dot q^2 + g\cos q)$ | Eqs. 15-16 |
#
# In the power law, $\eta$ is the lubricant's dynamic viscosity, w the bearing width and d = 2r the
# journal diameter.  *The paper prints* $\nu$, "the kinematic viscosity", which leaves the group
# $\nu w d\dot q/N$ with units, and $\dot q^k$, which is not real for $\dot q < 0$ (EQUATIONS.md, Eq. 15).
# At k = 1 it is Eq. 17 with $c = \eta w d r R/(R-r)$; the case's lubricant is chosen so that this is
# the paper's c, and its exponent k (the paper gives only 0.7 < k < 1) is printed below.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, Circle, FancyArrowPatch
from scipy.optimize import minimize_scalar

from comparisons import load_case, metrics, simulate
from comparisons import plotting

# %matplotlib inline

IN, LBF = 0.0254, 4.4482216152605
IN_LBF = IN * LBF  # torque: 1 in lbf in N m
DEG = 180.0 / math.pi
MODELS = ("coulomb", "dahl", "friction-circle", "viscous", "viscous-power")
COLOURS = {"coulomb": "k", "dahl": "C1", "friction-circle": "C2", "viscous": "C3", "viscous-power": "C4"}  # in every figure

case = load_case("paper")
MG = case.weight
print(f"Dahl: gamma = {case.dahl_stiffness:.0f} N m/rad ({case.dahl_stiffness / IN_LBF:.0f} in lbf/rad), "
      f"tau_s = {case.dahl_saturation_torque:.4f} N m ({case.dahl_saturation_torque / IN_LBF:.2f} in lbf)")
print(f"friction circle: mu_k = {case.mu_kinetic}, radius mu_k r = {1e3 * case.mu_kinetic * case.journal_radius:.2f} mm")
print(f"viscous: c = {case.viscous_coefficient:.4f} N m s/rad ({case.viscous_coefficient / IN_LBF:.2f} in lbf s/rad)")
print(f"power law: k = {case.viscous_exponent}, eta = {case.lubricant_viscosity:.2f} Pa s, w = {1e3 * case.bearing_width:.1f} mm, "
      f"d = 2r = {2e3 * case.journal_radius:.1f} mm")

# %% [markdown]
# ## The friction circle
#
# The paper's third model rests on an old construction of machine design: *the total moment of
# all friction forces about the centre of the journal is the moment of a force tangent to a circle
# of radius $\mu_k r$*, the **friction circle**.  Where it comes from is notebook 1's Fig. 1.  While
# the contact slides, the contact force N + F is inclined to the normal by the friction angle
# $\varphi = \arctan\mu_k$.  The normal passes through the journal's centre O', so the contact force's
# line of action misses O' by $r\sin\varphi$: it is **tangent to a circle of radius $r\sin\varphi$ about
# O'**.  For small $\mu_k$, $r\sin\varphi = \mu_k r/\sqrt{1+\mu_k^2} \approx \mu_k r$.  The journal is light
# and moves slowly, so the contact force balances the load $\mathbf P$ the pendulum puts on it (the
# paper calls it $\mathbf R$; here R is the bearing's radius only): the load's line of action is the
# same tangent, and the friction torque about O' is $\lvert\mathbf P\rvert$ times the circle's
# radius, wherever the contact point is.  That is Eq. 14: no contact point, no q1, only
# $\lvert\mathbf P\rvert$ (the paper's $\lvert\mathbf R\rvert$, Eq. 13), with the paper's radius $\mu_k r$.

# %%
def draw_friction_circle(q1=math.radians(28.0), mu=0.35, r=1.0, R=1.08):
    """The journal (radius r), its friction circle (radius r sin(arctan mu)) and the contact force at the
    friction angle, whose line of action is tangent to it; the load on the journal along the same line."""
    def down(a):
        return np.array([math.sin(a), -math.cos(a)])

    phi = math.atan(mu)
    Op = np.zeros(2)
    a1, a2 = down(q1), np.array([math.cos(q1), math.sin(q1)])
    C = Op + r * a1
    u = -a1 * math.cos(phi) + a2 * math.sin(phi)  # direction of N + F (F along +a2)
    T = C + np.dot(Op - C, u) * u  # the foot of the perpendicular from O': the tangent point
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    ax.add_patch(Arc(Op + (R - r) * a1, 2 * R, 2 * R, theta1=math.degrees(q1) - 90 - 40, theta2=math.degrees(q1) - 90 + 40,
                     color="0.35", lw=5, alpha=0.5))  # a piece of the bearing
    ax.add_patch(Circle(Op, r, facecolor="#d6e6f5", edgecolor="C0", lw=1.6))
    ax.add_patch(Circle(Op, r * math.sin(phi), fill=False, edgecolor="C4", lw=1.4, ls="--"))
    ax.plot(*zip(C - 0.35 * u, C + 2.1 * u), color="C4", lw=0.9, ls=":")  # the line of action
    ax.plot(*zip(Op, C), color="C0", lw=0.8)
    ax.plot(*zip(Op, T), color="C4", lw=1.2)

    def arrow(start, vec, colour, label, off=(0.0, 0.0), lw=1.8):
        ax.add_patch(FancyArrowPatch(start, start + vec, arrowstyle="-|>", mutation_scale=15, color=colour, lw=lw, zorder=6))
        ax.annotate(label, start + vec + np.array(off), color=colour, fontsize=12, zorder=6)

    arrow(C, -0.55 * a1, "C2", "N", (-0.14, -0.02))
    arrow(C, 0.55 * mu * a2, "C1", "F", (0.03, -0.08))
    arrow(C, 0.55 / math.cos(phi) * u, "C4", "N + F", (0.05, 0.02), lw=2.2)
    arrow(T + 0.9 * u, -0.55 / math.cos(phi) * u, "k", "load P on the journal", (0.06, 0.3), lw=2.2)
    normal = math.degrees(math.atan2(-a1[1], -a1[0]))
    ax.add_patch(Arc(C, 0.7, 0.7, theta1=normal - math.degrees(phi), theta2=normal, color="C4", lw=1.2))
    ax.annotate("φ", C - 0.42 * a1 + 0.06 * a2, color="C4", fontsize=13)
    for p, name, off in ((Op, "O'", (-0.12, 0.05)), (C, "C", (0.04, -0.1)), (T, "", (0, 0))):
        ax.plot(*p, "ko", ms=4, zorder=7)
        if name:
            ax.annotate(name, p + np.array(off), fontsize=13)
    ax.annotate("r sin φ", 0.5 * (Op + T) + np.array([0.02, -0.12]), color="C4", fontsize=11)
    ax.annotate("friction circle", Op + r * math.sin(phi) * down(math.radians(200)) + np.array([-0.62, 0.05]), color="C4", fontsize=11)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.5)
    ax.set_ylim(-1.35, 1.45)
    ax.axis("off")
    ax.set_title(f"The friction circle (drawn for mu = {mu}, to show the angle)")
    fig.tight_layout()
    return fig


fig = draw_friction_circle()
rho_exact = case.journal_radius * math.sin(math.atan(case.mu_kinetic))
print(f"paper case: r sin(arctan mu_k) = {1e3 * rho_exact:.3f} mm, the paper's mu_k r = {1e3 * case.mu_kinetic * case.journal_radius:.3f} mm "
      f"({100 * (case.mu_kinetic * case.journal_radius / rho_exact - 1):.2f} % larger)")

# %% [markdown]
# The construction holds **while the contact slides**.  It says nothing about the rolling phases,
# where F is a reaction below $\mu_s N$ (below), nor about the chatter: the friction circle takes the
# torque at the load's own magnitude, and the exact model's contact force oscillates around it.
#
# ## Side by side: the paper's Fig. 3
#
# 15 s from the release at 45 deg, every model with the paper's parameters:

# %%
runs = {name: simulate(name, case, t_end=15.0) for name in MODELS}
fig = plotting.paper_figure_3(list(runs.values()))
for line in fig.axes[0].get_lines():  # the notebook's colours, one per model in every figure
    line.set_color(COLOURS.get(line.get_label(), line.get_color()))
fig.axes[0].set_title("Pendulum motion with each friction model (paper Fig. 3, plus the power law)")
if fig.axes[0].get_legend() is not None:  # the legend outside, off the last peaks where the curves separate
    fig.axes[0].get_legend().remove()
_ = fig.legend(*fig.axes[0].get_legend_handles_labels(), loc="upper left", bbox_to_anchor=(1.0, 0.93), fontsize=8)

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
coulomb = runs["coulomb"]
chatter = metrics.motion_summary(case, coulomb)["q1_frequency_hz"]
steps = {name: tr.meta["solver"]["n_steps"] for name, tr in runs.items()}
others = [steps["coulomb"] / n for name, n in steps.items() if name != "coulomb"]
print(f"Coulomb takes {min(others):.0f} to {max(others):.0f} times the steps of the one-angle models; "
      f"{steps['coulomb'] / (15.0 * chatter):.0f} steps per period of the {chatter:.0f} Hz chatter, "
      f"{sum(len(v) for v in coulomb.events.values())} events in 15 s; the swing is at "
      f"{metrics.pendulum_frequency(case) / (2 * math.pi):.2f} Hz")

# %% [markdown]
# The Coulomb model's step is set by the contact-angle chatter (the printed steps per period), the
# one-angle models' by the swing, a few hundred times slower; Dahl needs more steps than the other
# one-angle models for its stiff pre-sliding spring at every reversal.  Coulomb also has its regime
# switches to locate (notebook 1 explains the event kinds; a one-angle model's "switches" are its
# swing ends).  The project compiles every model (numba), so even Coulomb's run takes only moments
# here (the wall column), but in a machine with many bearings the difference is the paper's closing
# argument for a simpler model.
#
# ## Where they agree, where they do not
#
# Compare the **swing ends**: the amplitude |q2| each time q2' changes sign (the release is swing
# end 0; `metrics.pendulum_swing_ends`, as in the report).

# %%
def swing_ends(tr, case=case):
    """(t, |q2|) at the swing ends (q2' = 0, the release included; `metrics.pendulum_swing_ends`)."""
    ends = metrics.pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot)
    return ends.t, np.abs(ends.q2)


ends = {name: swing_ends(tr) for name, tr in runs.items()}
t_ref, a_ref = ends["coulomb"]
grid = np.arange(0.0, 15.0, 1e-3)
q2_ref = coulomb.resample(grid).q2
q2_difference = {name: float(np.max(np.abs(tr.resample(grid).q2 - q2_ref)) * DEG) for name, tr in runs.items()}
print(f"{'model':16s} {'ends':>4s} {'|q2| at the last':>17s} {'minus Coulomb':>14s} {'largest |difference|':>21s} "
      f"{'loss per half swing (deg)':>26s}")
for name, (t, a) in ends.items():
    loss = -np.diff(a) * DEG
    n = min(a.size, a_ref.size)
    print(f"{name:16s} {a.size:4d} {a[-1] * DEG:13.2f} deg {(a[n - 1] - a_ref[n - 1]) * DEG:+10.2f} deg "
          f"{np.max(np.abs(a[:n] - a_ref[:n])) * DEG:17.3f} deg {loss[0]:12.3f} first, {loss[-1]:.3f} last")
print("largest |q2 - q2 of Coulomb| over the run: " + ", ".join(f"{k} {d:.2f} deg" for k, d in q2_difference.items() if k != "coulomb")
      + f"  (the report's 'essentially the same': at most 2 % of Fig. 3's 90 deg range, {0.02 * 90:.1f} deg)")

fig, ax = plt.subplots(1, 2, figsize=(11, 4))
for name, (t, a) in ends.items():
    ax[0].plot(t, a * DEG, "o-", ms=3, color=COLOURS[name], label=name)
    n = min(a.size, a_ref.size)
    ax[1].plot(t[:n], (a[:n] - a_ref[:n]) * DEG, "o-", ms=3, color=COLOURS[name], label=name)
ax[0].set_ylabel("swing-end amplitude |q2| (deg)")
ax[1].set_ylabel("minus Coulomb's (deg)")
for a in ax:
    a.set_xlabel("t (s)")
    a.grid(alpha=0.3)
ax[0].legend(fontsize=8)
fig.tight_layout()

# %% [markdown]
# * **Friction circle and Coulomb agree** to about a tenth of a degree over 15 s (the printed
#   largest difference of the swing-end amplitudes; q2 itself, the last printed line, stays as
#   close).  That is the construction above: the friction circle *is* the sliding
#   Coulomb contact seen from the journal's centre, and its torque follows the load, as Coulomb's
#   does.
# * **Dahl and viscous friction with the paper's parameters lose amplitude much more slowly** than
#   Coulomb: after 15 s they end several degrees higher (the printed "minus Coulomb").
# * **The shapes differ**: Coulomb-like friction (a torque independent of speed) takes a nearly
#   constant amplitude per half swing, so the envelope is a straight line and the pendulum stops
#   at a finite angle; viscous friction takes a constant *fraction*, the envelope is exponential and
#   never reaches zero (compare the first and last loss per half swing).
# * **What only Coulomb has**: q1, the chatter of the contact, the rolling phases and the
#   oscillating normal force (notebook 1).  None of the one-angle models can say anything about them.
#
# ### The power law, the curve nobody mentions
#
# The paper's Fig. 3 does not show Eq. 15, but its viscous section starts from it.  With the
# case's lubricant (the one that makes Eq. 17's c = 0.5 lbf in s at k = 1) and k < 1 it decays
# slowest of all (the table: the largest "minus Coulomb").  The reason is in the ratio of its torque
# to the linear one with the same lubricant:
#
# $$\frac{\tau_{\text{power}}}{c\,\lvert\dot q\rvert} = X^{\,k-1}, \qquad
#   X = \Big(\frac{R}{R-r}\Big)^2\frac{\eta\, w\, d\,\lvert\dot q\rvert}{N} = \frac{R}{R-r}\,\frac{c\,\lvert\dot q\rvert}{r N}.$$
#
# The clearance ratio R/(R-r) (printed below) makes X large at the pendulum's speeds, and with k < 1 a
# large X makes the ratio *small*: the power law brakes less than the linear law except very near
# the swing ends, where $\dot q \to 0$ and the ratio grows without bound.

# %%
vp = runs["viscous-power"]
moving = np.abs(vp.q2dot) > 1e-3
X = case.bearing_radius / case.clearance * case.viscous_coefficient * np.abs(vp.q2dot[moving]) / (case.journal_radius * vp.normal_force[moving])
ratio = np.abs(vp.friction_torque[moving]) / (case.viscous_coefficient * np.abs(vp.q2dot[moving]))
first = vp.t[moving] < ends["viscous-power"][0][1]  # the first half swing
print(f"viscous-power, first half swing: X = {X[first].min():.2g} to {X[first].max():.0f}; "
      f"tau / (c |q'|) = {ratio[first].min():.2f} at the fastest, {np.median(ratio[first]):.2f} median")
print(f"X^(k-1) at the fastest: {X[first].max() ** (case.viscous_exponent - 1):.2f}; the ratio exceeds 1 only where "
      f"|q'| < {np.abs(vp.q2dot[moving][first][ratio[first] > 1]).max():.3f} rad/s "
      f"(the swing's largest |q'| is {np.abs(vp.q2dot[moving][first]).max():.2f} rad/s)")
print(f"final amplitude: viscous-power {ends['viscous-power'][1][-1] * DEG:.2f} deg, viscous {ends['viscous'][1][-1] * DEG:.2f} deg, "
      f"Coulomb {a_ref[-1] * DEG:.2f} deg;  R / (R - r) = {case.bearing_radius / case.clearance:.0f}")

# %% [markdown]
# ## The torques, over one half swing
#
# The friction torque each model puts on the pendulum, signed so that positive opposes the motion,
# from just before one swing end to just after the next:

# %%
t1, t2 = ends["coulomb"][0][1], ends["coulomb"][0][2]
fig, ax = plt.subplots(figsize=(9, 4))
for name in ("coulomb", "friction-circle", "dahl", "viscous", "viscous-power"):
    w = runs[name].window(t1 - 0.03, t2 + 0.03)
    ax.plot(w.t, -np.sign(w.q2dot) * w.friction_torque, lw=0.6 if name == "coulomb" else 1.5, color=COLOURS[name], label=name)
quasi_static = case.mu_kinetic * case.journal_radius * MG / math.sqrt(1 + case.mu_kinetic**2)
ax.axhline(quasi_static, color="0.4", ls=":", lw=1, label="mu_k r mg / sqrt(1 + mu_k^2)")
for te in (t1, t2):
    ax.axvline(te, color="0.4", lw=0.8, ls="--")
ax.set_xlabel("t (s)")
ax.set_ylabel("friction torque opposing q' (N m)")
ax.set_title("Friction torque on the pendulum from one swing end to the next (dashed verticals: swing ends)")
ax.legend(fontsize=8, loc="lower center", ncol=3)
ax.grid(alpha=0.3)
fig.tight_layout()

w = coulomb.window(t1 - 0.03, t2 + 0.03)
rolling = w.phase == "rolling"
opposing = -np.sign(w.q2dot) * w.friction_torque
ratio_fn = w.friction_torque[rolling] / (case.journal_radius * w.normal_force[rolling])
print(f"Coulomb while sliding: |F| / N = {np.median(np.abs(w.friction_torque[w.phase == 'sliding']) / (case.journal_radius * w.normal_force[w.phase == 'sliding'])):.3f} (mu_k)")
print(f"Coulomb while rolling: torque opposing q' down to {opposing[rolling].min():+.4f} N m ({opposing[rolling].min() / IN_LBF:+.2f} in lbf); "
      f"F / N from {ratio_fn.min():+.3f} to {ratio_fn.max():+.3f} (|F| / N <= mu_s = {case.mu_static})")
wd = runs["dahl"].window(t1 - 0.03, t2 + 0.03)
dahl_opposing = -np.sign(wd.q2dot) * wd.friction_torque
print(f"Dahl after a reversal: down to {dahl_opposing.min():+.4f} N m (tau_s = {case.dahl_saturation_torque:.4f} N m), negative for "
      f"{1e3 * np.sum(dahl_opposing < 0) * metrics.sampling_step(wd) / 2:.1f} ms per swing end")
swing = np.abs(w.q2) / np.abs(w.q2).max()
sliding_w = w.phase == "sliding"
torque_ends = float(np.median(opposing[sliding_w & (swing > 0.9)]))  # sliding, near the swing ends
torque_bottom = float(np.median(opposing[sliding_w & (swing < 0.1)]))  # sliding, through the bottom of the swing
print(f"Coulomb's torque while sliding (median): {torque_ends:.4f} N m near the swing ends (|q2| > 0.9 of the swing), "
      f"{torque_bottom:.4f} N m through the bottom (|q2| < 0.1 of it); the quasi-static torque {quasi_static:.4f} N m")

# %% [markdown]
# **Coulomb's dip below zero** is the rolling phase at each swing end.  While the contact rolls, F
# is not $\mu_k N$ but a *reaction*: whatever keeps the contact point at rest, anywhere within
# $\pm\mu_s N$ (Eq. 8).  It keeps the direction it had while sliding as the pendulum turns round, so
# just after q2' = 0 it *helps* the motion (the negative torque), swings through zero as the contact
# rolls across, and reaches $\mu_s N$ on the other side at the break-away (the printed F / N range).
# The one-angle laws have no such phase.  The friction circle's torque switches sign with q', the
# viscous laws' pass through zero with it.  Dahl's lags the reversal: for a brief moment (the printed
# milliseconds) it dips all the way to $-\tau_s$ (the orange curve's full-depth dip, printed): until
# its stiff spring has turned round, the old torque acts *with* the new motion; then it saturates
# on the other side.
#
# ## How big is the Coulomb torque?
#
# Quasi-statically, the bearing's contact force balances the weight.  It has the normal component
# N and the friction component $\mu_k N$, so $N\sqrt{1+\mu_k^2} = mg$, and the friction torque about
# the journal centre is
#
# $$\tau_C = \mu_k N r = \frac{\mu_k\, r\, mg}{\sqrt{1+\mu_k^2}}$$
#
# (the dotted line above).  The paper's Dahl saturation torque $\tau_s$ is smaller than that (the
# ratio is printed below): its Dahl pendulum *must* decay more slowly than its Coulomb pendulum,
# and it does.  The figure also shows that $\tau_C$ is not Coulomb's torque: it is too low through
# the bottom of the swing, where the bearing carries the centripetal load as well as the weight (N /
# mg up to about 1.5 at the bottom of the first swing, notebook 1), too high near the swing ends,
# where the pendulum is slow and N falls below mg (the printed medians), and too low on average.
# The torque that dissipates Coulomb's energy, its average, is the energy lost over the angle
# travelled (below).
#
# To turn a torque into a loss per half swing, mind the **large-amplitude factor**.  A constant
# torque $\tau$ takes, over a half swing from A to A', $mgL(\cos A' - \cos A) = \tau(A + A')$, so
# $A - A' \approx \frac{2\tau}{mgL}\,\frac{A}{\sin A}$: the small-swing $2\tau/(mgL)$ (notebook 1,
# exercise 3) times $A/\sin A$, which is larger than 1 and grows with A (the cell prints it at the
# first and last swing ends).  With the effective torque it gives Coulomb's measured loss:

# %%
travel = np.trapezoid(np.abs(coulomb.q2dot), coulomb.t)  # rad travelled by the pendulum in 15 s
effective = -coulomb.friction_work[-1] / travel
print(f"quasi-static torque mu_k r mg / sqrt(1 + mu_k^2)    {quasi_static:.4f} N m ({quasi_static / IN_LBF:.3f} in lbf)")
print(f"Coulomb run: friction work / angle travelled       {effective:.4f} N m ({effective / IN_LBF:.3f} in lbf), "
      f"{-coulomb.friction_work[-1]:.3f} J over {travel:.2f} rad")
print(f"paper's Dahl tau_s                                 {case.dahl_saturation_torque:.4f} N m ({case.dahl_saturation_torque / IN_LBF:.3f} in lbf): "
      f"{100 * case.dahl_saturation_torque / quasi_static:.0f} % of the quasi-static torque, "
      f"{100 * case.dahl_saturation_torque / effective:.0f} % of the effective one")
mid = 0.5 * (a_ref[1:] + a_ref[:-1])  # each half swing's mean amplitude
amplitude_factor = mid / np.sin(mid)
loss_effective = 2 * effective / (MG * case.arm_length) * amplitude_factor * DEG  # deg per half swing
loss_measured = -np.diff(a_ref) * DEG
print(f"A / sin A: {amplitude_factor[0]:.3f} at the first half swing ({mid[0] * DEG:.1f} deg), {amplitude_factor[-1]:.3f} at the last "
      f"({mid[-1] * DEG:.1f} deg)")
print(f"2 tau / (m g L) x A / sin A with the effective torque: {loss_effective.mean():.3f} deg per half swing (mean); "
      f"Coulomb's measured {loss_measured.mean():.3f} deg; without the factor {2 * effective / (MG * case.arm_length) * DEG:.3f} deg")

# %% [markdown]
# ## Fitting Dahl and viscous friction to Coulomb
#
# Choose $\tau_s$ (Dahl) and c (viscous) so that the swing-end amplitudes over 15 s match Coulomb's
# in the least-squares sense.  Each trial is a `load_case("paper", dahl_saturation_torque=...)`
# and a 15 s run (sampled every millisecond: enough for the swing ends, and a tenth of the output);
# a one-dimensional bounded search (`scipy.optimize.minimize_scalar`) needs about ten runs (printed)
# of a fraction of a second each.

# %%
def envelope_mismatch(model, key, value, unit):
    """Sum of squared swing-end amplitude differences to Coulomb (deg^2), for case key = value [unit]."""
    trial = load_case("paper", **{key: f"{value} {unit}"})
    _, a = swing_ends(simulate(model, trial, t_end=15.0, sample_dt=1e-3), trial)
    n = min(a.size, a_ref.size)
    missing = a_ref.size - n  # a trial that stops swinging early is penalised per missing swing end
    return float(np.sum(((a[:n] - a_ref[:n]) * DEG) ** 2) + 100.0 * missing)


fits = {}
for model, key, unit, bounds in (("dahl", "dahl_saturation_torque", "N*m", (0.03, 0.35)),
                                 ("viscous", "viscous_coefficient", "N*m*s/rad", (0.01, 0.35))):
    result = minimize_scalar(lambda v, model=model, key=key, unit=unit: envelope_mismatch(model, key, v, unit), bounds=bounds, method="bounded",
                             options={"xatol": 1e-4})
    fits[model] = result
    rms = math.sqrt(result.fun / a_ref.size)
    print(f"{model:8s} {key} = {result.x:.4f} {unit}   ({result.nfev} runs, RMS amplitude mismatch {rms:.3f} deg)")

tau_fit, c_fit = fits["dahl"].x, fits["viscous"].x
# the viscous c that takes the energy of a constant torque per swing, at the mean amplitude:
# c pi omega A^2 / 2 = 2 tau A per half swing -> c = 4 tau / (pi omega A)
omega = metrics.pendulum_frequency(case)
c_energy = 4 * effective / (math.pi * omega * np.mean(a_ref))
print()
print(f"{'':26s} {'paper':>8s} {'fitted':>8s} {'estimate':>9s}")
print(f"{'Dahl tau_s (N m)':26s} {case.dahl_saturation_torque:8.4f} {tau_fit:8.4f} {effective:9.4f}  (Coulomb's effective torque)")
print(f"{'viscous c (N m s/rad)':26s} {case.viscous_coefficient:8.4f} {c_fit:8.4f} {c_energy:9.4f}  (4 tau / (pi omega A), mean A)")
print(f"fitted / paper: Dahl {tau_fit / case.dahl_saturation_torque:.2f}, viscous {c_fit / case.viscous_coefficient:.2f}; "
      f"fitted tau_s / effective torque {tau_fit / effective:.3f}")

# %% [markdown]
# The fitted $\tau_s$ lands on Coulomb's effective torque: a Dahl torque saturates within a fraction
# of a degree after every reversal ($\gamma$ is large), so it acts as a constant torque.  The paper's
# $\tau_s$ and c are both well below the fitted values (the printed ratios).  The envelopes, with the
# paper's and the fitted values:

# %%
fitted = {
    "dahl": simulate("dahl", load_case("paper", dahl_saturation_torque=f"{tau_fit} N*m"), t_end=15.0, sample_dt=1e-3),
    "viscous": simulate("viscous", load_case("paper", viscous_coefficient=f"{c_fit} N*m*s/rad"), t_end=15.0, sample_dt=1e-3),
}
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
ax[0].plot(t_ref, a_ref * DEG, "o-", ms=4, color=COLOURS["coulomb"], label="coulomb")
ax[1].axhline(0.0, color=COLOURS["coulomb"], lw=1)
residual = {}
for name in ("dahl", "viscous"):
    for label, tr, style in (("paper", runs[name], ":"), ("fitted", fitted[name], "-")):
        t, a = swing_ends(tr)
        n = min(a.size, a_ref.size)
        residual[name, label] = (a[:n] - a_ref[:n]) * DEG
        ax[0].plot(t, a * DEG, style, marker="o", ms=3, color=COLOURS[name], label=f"{name}, {label}")
        ax[1].plot(t[:n], residual[name, label], style, marker="o", ms=3, color=COLOURS[name], label=f"{name}, {label}")
ax[0].set_ylabel("swing-end amplitude (deg)")
ax[1].set_ylabel("minus Coulomb's (deg)")
ax[1].set_ylim(-1.5, 1.5)
for a in ax:
    a.set_xlabel("t (s)")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
fig.tight_layout()
fc_diff = np.abs(ends["friction-circle"][1][: a_ref.size] - a_ref) * DEG
loss_ref = -np.diff(a_ref) * DEG
print(f"largest |difference| to Coulomb: Dahl fitted {np.max(np.abs(residual['dahl', 'fitted'])):.2f} deg, "
      f"viscous fitted {np.max(np.abs(residual['viscous', 'fitted'])):.2f} deg, friction circle (no fit) {fc_diff.max():.2f} deg")
print(f"viscous fitted: {residual['viscous', 'fitted'][1]:+.2f} deg at the first swing end, "
      f"{residual['viscous', 'fitted'][a_ref.size // 2]:+.2f} deg mid-run, {residual['viscous', 'fitted'][-1]:+.2f} deg at the last")
print(f"Coulomb's loss per half swing: {loss_ref[:3].mean():.2f} deg over the first three, {loss_ref[-3:].mean():.2f} deg over the last three")
factor_drop = amplitude_factor[:3].mean() / amplitude_factor[-3:].mean()
print(f"first three / last three: Coulomb's loss {loss_ref[:3].mean() / loss_ref[-3:].mean():.3f}; the amplitude factor A / sin A "
      f"{factor_drop:.3f} (what a constant torque's loss drops by)")

# %% [markdown]
# * **Dahl, fitted**, stays within a few tenths of a degree of Coulomb for all 15 s.  What is left
#   is that Coulomb's torque follows the load, which falls as the swings shrink: Coulomb's loss per
#   half swing drops over the run (printed), more than the amplitude factor $A/\sin A$ alone makes
#   Dahl's constant torque's drop (the cell prints both ratios): part of Coulomb's drop is the
#   factor, the rest the load.  The
#   friction circle, with $\mu_k$ alone and no fitted parameter, does better.
# * **Viscous, fitted**, cannot match: the exponential envelope takes too much from the large
#   swings and too little from the small ones, so the residual bows (the printed first, middle and
#   last values).  A viscous c fitted on one amplitude range is wrong on another.
# * So the honest reading of Fig. 3 is the report's: the *shape* of the gross motion is reproduced
#   by all four laws, its *rate of decay* only by the friction circle and by laws whose parameters
#   are chosen to match (and the paper's are not), and nothing about the contact by any but
#   Coulomb.  The report's claims table says so claim by claim: *dahl-same*, *viscous-reproduces*
#   and *gross-motion-equal* do not hold, *friction-circle-damped* does.
#
# ## Try it by hand
#
# With a live kernel, the sliders below re-run Dahl or viscous friction (a fraction of a second
# each) against Coulomb's envelope.  Each figure is drawn first at the fitted value.

# %%
SYMBOL = {"dahl": "tau_s", "viscous": "c"}


def envelope(name, value):
    """Swing-end envelope of Dahl (tau_s, N m) or viscous friction (c, N m s/rad) against Coulomb's."""
    key, unit = {"dahl": ("dahl_saturation_torque", "N*m"), "viscous": ("viscous_coefficient", "N*m*s/rad")}[name]
    trial = load_case("paper", **{key: f"{value} {unit}"})
    t, a = swing_ends(simulate(name, trial, t_end=15.0, sample_dt=1e-3), trial)
    fig, ax = plt.subplots(figsize=(8, 3.4))
    ax.plot(t_ref, a_ref * DEG, "o-", ms=4, color=COLOURS["coulomb"], label="coulomb")
    ax.plot(t, a * DEG, "o-", ms=3, color=COLOURS[name], label=f"{name} ({SYMBOL[name]} = {value:.4f} {unit.replace('*', ' ')})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("swing-end amplitude (deg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


try:
    from ipywidgets import FloatSlider, interact
except ImportError:
    interact = None
    print("ipywidgets is not installed: no sliders (pip install ipywidgets)")


def _show(name):
    def draw(value):
        envelope(name, value)
        plt.show()
    return draw


fig = envelope("dahl", tau_fit)

# %%
if interact is not None:
    interact(_show("dahl"), value=FloatSlider(value=round(tau_fit, 3), min=0.02, max=0.35, step=0.005, readout_format=".3f",
                                              description="tau_s (N m)", continuous_update=False,
                                              style={"description_width": "initial"}))

# %% [markdown]
# *In a static rendering of this notebook (the docs site, a rendered `.ipynb`) the slider does
# nothing: there is no kernel behind it.  The figure above is the default, the fitted $\tau_s$.*

# %%
fig = envelope("viscous", c_fit)

# %%
if interact is not None:
    interact(_show("viscous"), value=FloatSlider(value=round(c_fit, 3), min=0.01, max=0.25, step=0.005, readout_format=".3f",
                                                 description="c (N m s/rad)", continuous_update=False,
                                                 style={"description_width": "initial"}))

# %% [markdown]
# *In a static rendering the slider does nothing either; the figure above is the default, the
# fitted c.*
#
# ## Exercises
#
# **1.**  For a single contact point the friction circle's radius is $r\sin(\arctan\mu_k)$, not the
# paper's $\mu_k r$.  Show it, and say how much the difference matters here.
#
# <details><summary>Answer</summary>
#
# The contact force makes the angle $\varphi = \arctan\mu_k$ with the normal, which passes through
# O'; the distance from O' to its line of action is $r\sin\varphi = r\,\mu_k/\sqrt{1+\mu_k^2}$.  At
# $\mu_k = 0.13$ the paper's radius is less than one per cent larger (printed under the drawing), so
# the friction-circle pendulum loses slightly more per half swing than a single exact contact
# would: compare its loss per half swing with Coulomb's in the table above (the cell below prints
# the mean of both).  The difference is small against what the other models get wrong.
#
# </details>
#
# **2.**  Show that viscous friction takes a constant *fraction* of the amplitude per half swing
# (small swings), and predict that fraction for the fitted c.  Why can no single c match Coulomb?
#
# <details><summary>Answer</summary>
#
# With $I = mL^2 + J$, small swings obey $I\ddot q + c\dot q + mgL\,q = 0$, whose amplitude decays as
# $e^{-ct/(2I)}$; a half swing lasts $\pi/\omega$, so each takes the factor $e^{-c\pi/(2I\omega)}$ (the
# cell below prints it, and the fitted run's measured ratios).  A constant torque takes a constant
# *amount*, $2\tau/(mgL)$ (notebook 1, exercise 3).  A fraction of a large amplitude is a lot, of a small
# one little: a c that matches the loss at 40 deg takes too little at 25 deg, whatever c is.
#
# </details>
#
# **3.**  Which of the paper's claims about Fig. 3 does this notebook contradict, and with which
# printed number?  Compare with the report's claims table.
#
# <details><summary>Answer</summary>
#
# "The q-vs-t curve ... for the Dahl friction model is essentially the same as that for the Coulomb
# model" (*dahl-same*) and "the motion ... is essentially reproduced by the simple model of viscous
# friction" (*viscous-reproduces*): with the paper's parameters Dahl and viscous end several degrees
# above Coulomb (the swing-end table's "minus Coulomb"), and their q2 leaves Coulomb's by far more
# than the report's 1.8 deg (the printed largest difference of q2), where the friction circle stays
# within a tenth of a degree; "the gross motion of the rotor is reproduced equally well by all four models"
# (*gross-motion-equal*) falls with them.  The friction circle's "usual damped motion"
# (*friction-circle-damped*) holds, and it even matches Coulomb.  The report's claims table
# ([`reports/paper/report.md`](../reports/paper/report.md#the-papers-claims)) gives the same verdicts, with
# its criterion for "essentially the same" written out.
#
# </details>

# %%
# checks for the exercises
fc = ends["friction-circle"][1]
print(f"1. mean loss per half swing: friction circle {np.mean(-np.diff(fc)) * DEG:.4f} deg, Coulomb {np.mean(loss_ref):.4f} deg")
I = case.pivot_inertia
_, a_fit = swing_ends(fitted["viscous"])
print(f"2. exp(-c pi / (2 I omega)) = {math.exp(-c_fit * math.pi / (2 * I * omega)):.4f} per half swing; the fitted run: "
      f"{(a_fit[1:] / a_fit[:-1]).min():.4f} to {(a_fit[1:] / a_fit[:-1]).max():.4f}")
