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
# # 1. The journal-bearing pendulum
#
# A. K. Banerjee and T. R. Kane, *Modeling and Simulation of Rotor Bearing Friction*, Journal of
# Guidance, Control, and Dynamics 17(5), 1994, study the simplest machine with a bearing: a compound
# pendulum B whose journal (radius r) sits in a bearing (radius R) with a radial clearance R - r of
# only 0.002 in (51 µm).  Nothing holds the journal but its contact with the bearing, and that
# contact has Coulomb friction.
#
# **Learning goals.**  After this notebook you can
#
# 1. name the two angles q1 and q2 of Fig. 1 and say why any clearance makes a bearing a
#    two-degree-of-freedom system;
# 2. write the three sets of equations Coulomb friction needs (sliding, rolling, the transition) and
#    say where the paper's printed equations are wrong;
# 3. read the exact reference's output: the release, the fast chatter of the contact angle, the
#    phases at a swing end, the events it records, and the energy balance that checks it all.
#
# The series: this notebook (the model), [2. four friction models](02_four_friction_models.py),
# [3. engines](03_engines.py), [4. clearance matters](04_clearance_matters.py).  The corrected
# equations and the table of the paper's misprints are in
# [`analytic/EQUATIONS.md`](../analytic/EQUATIONS.md); the project's committed report on the paper
# case is [`reports/paper/report.md`](../reports/paper/report.md).
#
# **Units.**  The paper works in inches and pounds-force; this notebook works in SI (N, m or mm,
# s, J), and quotes the paper's values in its units beside them.  Everything goes through the
# project's public API: `load_case`, `simulate`, `comparisons.plotting` and `comparisons.metrics`.

# %%
import itertools
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, Circle, FancyArrowPatch, Wedge
from matplotlib.ticker import FuncFormatter

from comparisons import load_case, metrics, simulate
from comparisons import plotting

# %matplotlib inline

IN, LBF = 0.0254, 4.4482216152605  # the paper's units, in SI

def as_ms(fig):
    """The time axis in milliseconds, the legend to the right of the traces."""
    for a in fig.axes:
        a.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{1e3 * v:g}"))
        if a.get_legend() is not None:
            a.get_legend().remove()
    fig.axes[-1].set_xlabel("t (ms)")
    handles, labels = fig.axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.97), fontsize=8)

DEG = 180.0 / math.pi

# %% [markdown]
# ## The case
#
# `load_case("paper")` reads `comparisons/cases/paper.toml`, where every value carries its unit,
# and converts once to SI floats.  The paper's values (text below its Eq. 10), in SI and in the
# paper's units:

# %%
case = load_case("paper")
MG = case.weight  # N
print(f"journal radius r        {1e3 * case.journal_radius:9.3f} mm     ({case.journal_radius / IN:g} in)")
print(f"bearing radius R        {1e3 * case.bearing_radius:9.3f} mm     ({case.bearing_radius / IN:g} in)")
print(f"clearance R - r         {1e6 * case.clearance:9.1f} µm     ({case.clearance / IN:g} in, "
      f"{100 * case.clearance / case.journal_radius:.1f} % of r)")
print(f"arm O'B*, L             {1e3 * case.arm_length:9.1f} mm     ({case.arm_length / IN:g} in)")
print(f"weight mg               {MG:9.2f} N      ({MG / LBF:g} lbf; m = {case.mass:.3f} kg)")
print(f"centroidal inertia J    {case.centroidal_inertia:9.4f} kg m^2 ({case.centroidal_inertia / (LBF * IN):g} lbf in s^2)")
print(f"mu_k, mu_s              {case.mu_kinetic:9.2f}, {case.mu_static:.2f}")
print(f"eps1, eps2 (slip)       {1e3 * case.eps_roll:9.3f}, {1e3 * case.eps_slip:.3f} mm/s ({case.eps_roll / IN:g}, {case.eps_slip / IN:g} in/s)")
print(f"release                 q1 = {case.q1_initial * DEG:.0f} deg, q2 = {case.q2_initial * DEG:.0f} deg, at rest")

# %% [markdown]
# ## The geometry
#
# O is the centre of the bearing (radius R), O' the centre of the journal (radius r), C the
# contact point and B* the mass centre of the pendulum, a distance L from O' along the unit vector
# **b1**.  Both angles are measured from the downward vertical, counter-clockwise positive:
#
# * **q1**, the *contact angle*, is the direction of OC (and of OO', since O, O' and C are on one
#   line while the journal touches the bearing);
# * **q2**, the *pendulum angle*, is the direction of O'B*.
#
# At C the unit vector **a1** points out of the bearing (along OC), **a2** along the tangent.  Gravity
# pulls on B* (mg, down).  The bearing pushes the journal at C with the normal force N along -**a1**
# and the friction force F along **a2** (drawn for the journal's point C sliding along -**a2**).
#
# **The contact force at the friction angle.**  While the contact slides, $|F| = \mu_k N$, so the
# contact force N + F (purple) is inclined to the normal by the *friction angle*
# $\varphi = \arctan\mu_k$, towards the side friction pushes.  Its line of action (dotted) misses O'
# by $r\sin\varphi$.  This construction carries the next notebooks: it is the paper's *friction
# circle* ([notebook 2](02_four_friction_models.py)), and where the contact sits while it slides and
# how far it can roll ([notebook 4](04_clearance_matters.py)).  The drawing exaggerates the
# clearance about 140 times, and the friction angle too (it is drawn for mu = 0.35; the paper's
# mu_k = 0.13 gives the angle printed below).

# %%
def draw_geometry(q1=math.radians(35.0), q2=math.radians(15.0), R=1.0, r=0.72, L=2.0, mu=0.35):
    """Fig. 1 of the paper, drawn: bearing, journal, pendulum, contact point, angles, radii, gravity and the
    contact force at the friction angle (not to scale)."""
    def down(a):  # unit vector at angle a from the downward vertical
        return np.array([math.sin(a), -math.cos(a)])

    O, Op = np.zeros(2), (R - r) * down(q1)
    C, B = R * down(q1), (R - r) * down(q1) + L * down(q2)
    a1, a2, b1 = down(q1), np.array([math.cos(q1), math.sin(q1)]), down(q2)
    b2 = np.array([math.cos(q2), math.sin(q2)])
    phi = math.atan(mu)
    fig, ax = plt.subplots(figsize=(7.0, 8.4))
    ax.add_patch(Wedge((0, 0), 1.18 * R, 0, 360, width=0.18 * R, facecolor="0.88", edgecolor="0.35", hatch="///", lw=1))
    ax.plot(*zip(Op + r * b1, B), color="C0", lw=6, solid_capstyle="butt", alpha=0.75, zorder=1)  # the arm
    ax.add_patch(Circle(Op, r, facecolor="#d6e6f5", edgecolor="C0", lw=1.6, zorder=2))
    ax.add_patch(Circle(B, 0.2, facecolor="#d6e6f5", edgecolor="C0", lw=1.6, zorder=2))
    ax.plot(*zip(Op, Op + r * b1), color="C0", lw=1.0, zorder=3)
    ax.plot(*zip(O, 1.42 * R * a1), color="k", lw=0.8, zorder=3)  # the line O O' C, on to the q1 arc
    for p, length in ((O, 1.45 * R), (Op, 1.3 * R)):  # the downward verticals the angles start from
        ax.plot([p[0], p[0]], [p[1], p[1] - length], color="0.45", lw=0.8, ls="--", zorder=3)
    ax.add_patch(Arc(O, 2.7 * R, 2.7 * R, theta1=-90, theta2=math.degrees(q1) - 90, color="k", lw=1.3))
    ax.annotate("q1", 1.42 * R * down(0.5 * q1) + np.array([-0.02, -0.1]), fontsize=14, ha="center")
    ax.add_patch(Arc(Op, 0.9 * r, 0.9 * r, theta1=-90, theta2=math.degrees(q2) - 90, color="C0", lw=1.3, zorder=3))
    ax.annotate("q2", Op + 0.62 * r * down(0.5 * q2) + np.array([0.0, -0.02]), fontsize=14, ha="center", color="C0", zorder=4)
    for p, name, off in ((O, "O", (-0.12, 0.04)), (Op, "O'", (0.04, 0.05)), (C, "C", (-0.05, -0.16)), (B, "B*", (0.24, -0.04))):
        ax.plot(*p, "ko", ms=4, zorder=5)
        ax.annotate(name, p + np.array(off), fontsize=14, zorder=5)

    def arrow(start, vec, colour, label, off=(0.0, 0.0), lw=1.6, style="-|>"):
        ax.add_patch(FancyArrowPatch(start, start + vec, arrowstyle=style, mutation_scale=15, color=colour, lw=lw, zorder=6))
        if label:
            ax.annotate(label, start + vec + np.array(off), color=colour, fontsize=13, zorder=6)

    # the radii: R from O (up and to the right, clear of the rest), r from O' (to the left)
    up_right = np.array([math.sin(math.radians(35)), math.cos(math.radians(35))])
    arrow(O, R * up_right, "0.25", "R", (-0.12, -0.12), lw=1.0, style="->")
    arrow(Op, r * np.array([-1.0, 0.0]), "C0", "r", (0.3, 0.03), lw=1.0, style="->")
    arrow(1.18 * R * a1, 0.25 * a2, "C3", "a2", (0.03, -0.02))
    arrow(1.18 * R * a1, 0.25 * a1, "C3", "a1", (0.03, -0.06))
    arrow(C, 0.5 * mu * a2, "C1", "F", (0.02, -0.1))
    arrow(C, -0.5 * a1, "C2", "N", (-0.12, 0.0))
    contact = -0.5 * a1 + 0.5 * mu * a2  # N + F, |F| = mu N
    arrow(C, contact, "C4", None, lw=2.0)
    ax.annotate("N + F", C + 0.55 * contact + 0.1 * a2, color="C4", fontsize=13, zorder=6)
    line = contact / np.linalg.norm(contact)
    ax.plot(*zip(C - 0.2 * line, C + 1.25 * line), color="C4", lw=0.9, ls=":", zorder=4)  # its line of action
    normal = math.degrees(math.atan2(-a1[1], -a1[0]))  # direction of -a1; N + F is turned clockwise from it by phi
    ax.add_patch(Arc(C, 0.6, 0.6, theta1=normal - math.degrees(phi), theta2=normal, color="C4", lw=1.2, zorder=6))
    ax.annotate("φ", C - 0.36 * a1 + 0.04 * a2, color="C4", fontsize=13, zorder=6)
    arrow(B, np.array([0.0, -0.45]), "k", "mg", (0.05, 0.05))
    arrow(Op + 1.05 * b1 + 0.12 * b2, 0.3 * b1, "C0", "b1", (0.05, 0.0))
    ax.annotate("R - r, the clearance\n(exaggerated about 140x)", 0.5 * Op, xytext=(-1.45, 1.3),
                arrowprops=dict(arrowstyle="->", color="0.3"), fontsize=10, color="0.3")
    ax.annotate("L", Op + 1.45 * b1 - 0.14 * b2, fontsize=13, color="C0")
    ax.set_aspect("equal")
    ax.set_xlim(-1.5, 1.75)
    ax.set_ylim(-2.85, 1.45)
    ax.axis("off")
    ax.set_title("Journal-bearing pendulum (paper Fig. 1, clearance exaggerated)")
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.95)
    return fig


fig = draw_geometry()
print(f"friction angle arctan(mu_k) = {math.degrees(math.atan(case.mu_kinetic)):.2f} deg; the line of action misses O' by "
      f"r sin(arctan mu_k) = {1e3 * case.journal_radius * math.sin(math.atan(case.mu_kinetic)):.3f} mm "
      f"(mu_k r = {1e3 * case.mu_kinetic * case.journal_radius:.3f} mm)")

# %% [markdown]
# ## Two degrees of freedom
#
# A journal that fitted its bearing exactly would be a hinge: one angle, q2.  With any
# clearance at all, O' is free to move on a circle of radius R - r about O, so the pendulum has
# **two** degrees of freedom, q1 and q2.  The point C *of the journal* moves along the bearing
# with the slip speed (paper Eq. 5)
#
# $$\sigma = v_C = (R - r)\,\dot q_1 + r\,\dot q_2 .$$
#
# * **Sliding** ($\sigma \ne 0$): q1 and q2 are independent.  The journal centre O' then behaves
#   like a pendulum of length R - r, so q1 oscillates fast, at about
#   $f_1 = \frac{1}{2\pi}\sqrt{g\,(mL^2+J)/((R-r)\,J)}$ (exercise 1): the chatter of the paper's Fig. 2.
# * **Rolling** ($\sigma = 0$): the journal rolls on the bearing without slipping, q1 is tied to q2 by
#   $\dot q_1 = -\frac{r}{R-r}\dot q_2$, and one degree of freedom is left (Eq. 6).
#
# The numbers (`comparisons.metrics` has the first two as functions):

# %%
w0 = metrics.pendulum_frequency(case)
f1 = metrics.contact_mode_frequency(case)
print(f"pendulum: omega0 = sqrt(mgL / (mL^2 + J)) = {w0:.3f} rad/s, period {2 * math.pi / w0:.3f} s (small swings)")
print(f"contact angle: f1 = {f1:.0f} Hz, period {1e3 / f1:.2f} ms")
print(f"rolling: q1' = -{case.journal_radius / case.clearance:.0f} q2'")

# %% [markdown]
# ## Why Coulomb friction needs three sets of equations
#
# Coulomb's law is not a function of the slip speed.  While the contact slides it gives the
# friction force, $F = -\mu_k N\,\mathrm{sign}\,\sigma$ (Eq. 1); while it sticks it gives only an
# inequality, $|F| \le \mu_s N$, and F is whatever force keeps $\sigma = 0$.  Hence three regimes,
# each with its own equations of motion:
#
# | regime | equations | unknowns | valid while | ends when |
# |---|---|---|---|---|
# | **sliding** | Eqs. 2-4 | q1'', q2'', N (N contains q2'': one linear solve) | &#124;σ&#124; > eps1 | &#124;σ&#124; falls to eps1 (Eq. 5) |
# | **rolling** (sticking) | Eq. 6, one angle | q2''; F and N are reactions | &#124;F&#124; <= mu_s N (Eqs. 7-8) | &#124;F&#124; reaches mu_s N |
# | **transition** | Eqs. 2-3 with Eq. 9 | q1'', q2'', N | &#124;σ&#124; < eps2 | &#124;σ&#124; reaches eps2 (Eq. 10) |
#
# The equations, as the reference codes them (`analytic/equations/coulomb.py`, derived again with
# Kane's method in `analytic/derivation.py`; the paper's misprints are corrected, each noted):
#
# **Sliding**, with $F = -\mu_k N\,\mathrm{sign}\,\sigma$ (Eq. 1):
#
# $$m\left[(R-r)\ddot q_1 + L\ddot q_2\cos(q_2-q_1) - L\dot q_2^2\sin(q_2-q_1) + g\sin q_1\right] = F \tag{2}$$
#
# $$mL\left[(R-r)\ddot q_1\cos(q_2-q_1) + L\ddot q_2 + (R-r)\dot q_1^2\sin(q_2-q_1) + g\sin q_2\right] + J\ddot q_2 = rF \tag{3}$$
#
# $$N = m\left[(R-r)\dot q_1^2 + L\ddot q_2\sin(q_2-q_1) + L\dot q_2^2\cos(q_2-q_1) + g\cos q_1\right] \tag{4}$$
#
# *The paper prints* $gL\sin q_2$ inside the bracket of Eq. 3: the gravity torque multiplied once
# more by L, dimensionally wrong (coded as printed it would scale gravity by 20 in inches, 0.508 in
# metres).  Eq. 4 contains $\ddot q_2$, so Eqs. 2-4 are one linear system for $\ddot q_1$, $\ddot q_2$
# and N (the paper does not say so).
#
# **Rolling** starts when $\lvert\sigma\rvert$ falls to $\epsilon_1$ (Eq. 5: *the paper prints* "the zero
# is replaced by $\epsilon_1$"; the slip may have either sign).  Then $\dot q_1 = -r\dot q_2/(R-r)$ and
#
# $$\left\{m\left[r^2 - 2rL\cos(q_2-q_1) + L^2\right] + J\right\}\ddot q_2
#   = -\frac{R}{R-r}\,mrL\,\dot q_2^2\sin(q_2-q_1) + mg\,(r\sin q_1 - L\sin q_2), \tag{6}$$
#
# valid while the friction that rolling needs, $F = m(\mathbf a^{B^*} - g\,\mathbf n_1)\cdot\mathbf a_2$
# (Eq. 7), stays within $\mu_s N$; with m cancelled:
#
# $$\left\lvert[-r + L\cos(q_2-q_1)]\ddot q_2 - L\dot q_2^2\sin(q_2-q_1) + g\sin q_1\right\rvert
#   \le \mu_s\left[\frac{r^2\dot q_2^2}{R-r} + L\ddot q_2\sin(q_2-q_1) + L\dot q_2^2\cos(q_2-q_1) + g\cos q_1\right]. \tag{8}$$
#
# **The transition** starts when Eq. 8 fails.  The slip is zero there, so Eq. 1 cannot say which
# way friction acts; the paper keeps the direction friction had at the end of rolling, with the
# kinetic magnitude, in Eqs. 2-3:
#
# $$F = +\mu_k N\,\mathrm{sign}\left[(\tilde{\mathbf a}^{B^*} - g\,\mathbf n_1)\cdot\mathbf a_2\right] \tag{9}$$
#
# ($\tilde{\mathbf a}^{B^*}$ the acceleration of B* as Eq. 8 fails).  *The paper prints* $-\mu_k N$: with
# that sign the friction would push the slip along and do positive work.  The transition ends at
#
# $$\lvert(R-r)\dot q_1 + r\dot q_2\rvert = \epsilon_2, \qquad \epsilon_2 > \epsilon_1. \tag{10}$$
#
# *The paper prints* no absolute value: a slip developing in the negative sense would never end the
# transition.  The other friction models of the paper ([notebook 2](02_four_friction_models.py))
# have none of this: one angle, one equation.  The reference integrates each regime with a
# compiled DOP853 and locates every switch as an event on the solver's dense output
# (`analytic/runners/coulomb.py`).

# %% [markdown]
# ## Run the Coulomb model
#
# 15 s from the release at q2 = 45 deg, sampled every 0.1 ms:

# %%
tr = simulate("coulomb", case, t_end=15.0)
solver = tr.meta["solver"]
counts = {kind: len(times) for kind, times in tr.events.items()}
print(f"{solver['n_steps']} steps, {solver['n_rhs']} right-hand-side calls, {tr.meta['wall_time']:.2f} s wall time")
print("events:", counts)

# %% [markdown]
# **The events.**  The run records every switch it locates (`tr.meta["events"]`, by kind in
# `tr.events`):
#
# * `rolling_entry`: $\lvert\sigma\rvert$ has fallen to $\epsilon_1$; the leftover slip is removed by a
#   tiny impulse (its energy is in `meta["projection_energy_loss"]`);
# * `rolling_start`: Eq. 8 holds at that state, the contact rolls;
# * `rolling_end`: Eq. 8 fails, the contact breaks away;
# * `transition_start`: the transition of Eq. 9 begins;
# * `sliding_start`: the slip has reached $\epsilon_2$ (Eq. 10), sliding again.
#
# So the counts need not be equal, and they say something:

# %%
log = tr.meta["events"]
failed = [e["t"] for e, nxt in itertools.pairwise(log) if e["kind"] == "rolling_entry" and nxt["kind"] != "rolling_start"]
print(f"{counts['rolling_entry']} rolling entries, {counts['rolling_start']} rolling starts: {len(failed)} "
      f"entr{'y' if len(failed) == 1 else 'ies'} where Eq. 8 failed at once (at t = "
      + ", ".join(f"{1e3 * t:.2f} ms" for t in failed) + "), straight into the transition")
print(f"{counts['transition_start']} transition starts = {counts['rolling_end']} break-aways + {len(failed)} failed "
      f"entr{'y' if len(failed) == 1 else 'ies'} + {int(log[0]['kind'] == 'transition_start')} at the release "
      f"(t = {log[0]['t']:g} s: Eq. 8 fails at the release state)")

# %% [markdown]
# ## The paper's Fig. 2

# %%
fig = plotting.paper_figure_2(tr)

# %% [markdown]
# q2 (dashed) is a damped swing.  q1 (solid) follows it, offset and blurred by the fast
# oscillation, and jumps at every swing end: that is where the contact rolls.  Two things need
# explaining first: the very start, and where q1 sits.
#
# ## The release
#
# The pendulum is released at rest with the arm at 45 deg but the contact at the bottom, q1 = 0.
# The bearing can push only within the friction angle of its normal, which points straight up
# there, while the pendulum's load on the journal points nearly along the arm: Eq. 8 fails at once
# (the events above), and the journal centre O' falls sideways.  O' is a pendulum of length
# R - r, released some 45 deg from where it belongs; it swings across in a few milliseconds and
# overshoots.  Its speed on that tiny circle is a centripetal acceleration $(R-r)\dot q_1^2$ that the
# bearing must supply (the first term of Eq. 4), so N spikes.  The first 20 ms:

# %%
release = tr.window(0.0, 0.02)
i_q1, i_n = np.argmax(release.q1), np.argmax(release.normal_force)
centripetal = case.clearance * release.q1dot[i_n] ** 2
print(f"at the release N = {release.normal_force[0] / MG:.2f} mg: the journal is almost in free fall")
settled = tr.window(0.01, 0.04).q1
print(f"q1 swings from 0 to {release.q1[i_q1] * DEG:.1f} deg at t = {1e3 * release.t[i_q1]:.1f} ms (q2 is still "
      f"{release.q2[i_q1] * DEG:.2f} deg), then chatters about {settled.mean() * DEG:.1f} deg (its mean from 10 to 40 ms)")
print(f"N peaks at {release.normal_force[i_n] / MG:.2f} mg at t = {1e3 * release.t[i_n]:.1f} ms, q1 = {release.q1[i_n] * DEG:.1f} deg, "
      f"where q1' = {release.q1dot[i_n]:.0f} rad/s: (R - r) q1'^2 = {centripetal / case.gravity:.2f} g of it is the centripetal term")
release_rolls = [(a, b) for a, b in metrics.phase_runs(tr.t, tr.phase, "rolling") if a < 0.02]
release_failed = [t for t in failed if t < 0.02]
print("in the first 20 ms: rolling " + ", ".join(f"{1e3 * a:.2f} to {1e3 * b:.2f} ms ({1e3 * (b - a):.2f} ms)" for a, b in release_rolls)
      + "; failed entries at " + (", ".join(f"{1e3 * t:.2f} ms" for t in release_failed) or "none"))
fig = plotting.compare([tr], channels=("q1", "q2", "normal_force"), window=(0.0, 0.02), shade=tr)
fig.axes[-1].axhline(MG, color="k", lw=0.8, ls="--")
fig.axes[-1].annotate("mg", (0.0185, MG), xytext=(0, 4), textcoords="offset points", fontsize=9)
for t in release_failed:
    for a in fig.axes:
        a.axvline(t, color=plotting.PHASE_COLOURS["transition"], lw=1.2, ls="-.")
as_ms(fig)
_ = fig.axes[0].set_title("The release: the first 20 ms (dash-dotted: the failed entry)")

# %% [markdown]
# In the figure, the green band is the release's own **roll** (printed above: it is swing end 0's
# rolling in the table further down, which the report's rolling per swing end leaves out), and the
# dash-dotted line the **failed entry** of the event log (an entry into rolling that fails at once,
# straight into a transition).
#
# ## Where the contact sits while it slides, and how fast it chatters
#
# The contact force is inclined to the normal by the friction angle $\varphi = \arctan\mu_k$ (Fig. 1),
# and it balances the load on the journal, so C sits $\varphi$ to one side of the load line, the side
# set by the sliding direction.  The load line is close to the arm; it tilts away from it while the
# pendulum accelerates, which makes q1 - q2 ramp within each half swing around $\pm\varphi$.  And the
# fast part of q1: its frequency, against the estimate f1.

# %%
sliding = tr.phase == "sliding"
offset = (tr.q1 - tr.q2) * DEG
for sign, name in ((1, "slip > 0"), (-1, "slip < 0")):
    sel = sliding & (np.sign(tr.slip) == sign)
    print(f"sliding with {name}: mean q1 - q2 = {offset[sel].mean():+.2f} deg")
print(f"friction angle arctan(mu_k) = {math.degrees(math.atan(case.mu_kinetic)):.2f} deg")

# the fast part of q1: q1 minus its running mean over one f1 period; its frequency by zero crossings
dt = metrics.sampling_step(tr)  # the output grid's step, 0.1 ms
width = round(1 / (f1 * dt))
window = tr.window(0.1, 0.7)  # one sliding stretch of the first swing
fast = window.q1 - np.convolve(window.q1, np.ones(width) / width, mode="same")
inner = fast[width:-width]
crossings = np.count_nonzero(np.signbit(inner[1:]) != np.signbit(inner[:-1]))
f_measured = crossings / 2 / (window.t[-width] - window.t[width])
first_swing = tr.window(0.05, 0.73)  # release transient and first swing end left out
n_slow = metrics.slow_part(first_swing.normal_force, dt, f1)
n_bottom = 1 + 2 * (case.mass * case.arm_length**2 / case.pivot_inertia) * (1 - math.cos(case.q2_initial))
print(f"fast part of q1 from 0.1 s to 0.7 s: {f_measured:.0f} Hz (estimate f1 = {f1:.0f} Hz, for N = mg)")
print(f"slow part of N in the first swing: up to {n_slow.max() / MG:.2f} mg "
      f"(a rigid pendulum from 45 deg: mg (1 + 2 (mL^2 / (mL^2 + J)) (1 - cos 45 deg)) = {n_bottom:.2f} mg)")

fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
ax[0].plot(tr.t, offset, lw=0.3, color="k")
ax[0].set_ylabel("q1 - q2 (deg)")
ax[0].axhline(math.degrees(math.atan(case.mu_kinetic)), color="C3", lw=0.8, ls="--", label="+-arctan(mu_k)")
ax[0].axhline(-math.degrees(math.atan(case.mu_kinetic)), color="C3", lw=0.8, ls="--")
ax[0].set_ylim(-30, 30)  # the release (q1 - q2 = -45 deg at t = 0) is clipped
ax[0].set_title("q1 - q2 and N (the release's first milliseconds run off the top panel's scale)", fontsize=9)
ax[0].legend(loc="upper right")
ax[1].plot(tr.t, tr.normal_force / MG, lw=0.3, color="C2")
ax[1].set_ylabel("N / mg")
ax[1].set_xlabel("t (s)")
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()

# %% [markdown]
# The fast oscillation is measured faster than f1: f1 assumed the bearing carries mg, but through
# the bottom of a swing it carries mg plus the centripetal load (the slow part of N / mg printed
# above), and q1 is a pendulum in that stronger "gravity".  [Notebook 4](04_clearance_matters.py)
# follows f1 as the clearance changes.
#
# ## Zoom on a swing end
#
# The swing ends are where q2' changes sign (`metrics.pendulum_swing_ends`; the release is swing
# end 0).  Around each one the slip speed runs down to zero through the chatter, and the contact
# rolls (green) and breaks away through the transition (orange).  `plotting.compare(..., shade=tr)`
# shades the phases.

# %%
ends = metrics.pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot)
print(f"{len(ends)} swing ends in 15 s (the release included), every {np.mean(np.diff(ends.t)):.3f} s")


def zoom(k=2, half_width_ms=50.0):
    """q1, q2, slip speed and N around swing end number k, phases shaded."""
    te, h = ends.t[k], half_width_ms / 1e3
    fig = plotting.compare([tr], channels=("q1", "q2", "slip", "normal_force"), window=(te - h, te + h), shade=tr)
    fig.axes[0].set_title(f"swing end {k} at t = {te:.3f} s (dash-dotted: transitions, too brief to see shaded)")
    transitions = [a for a, b in metrics.phase_runs(tr.t, tr.phase, "transition") if te - h < a < te + h]
    for a in fig.axes:
        a.axvline(te, color="k", lw=0.8, ls=":")
        for t0 in transitions:
            a.axvline(t0, color=plotting.PHASE_COLOURS["transition"], lw=1.2, ls="-.")
    as_ms(fig)
    return fig


fig = zoom(2)

# %% [markdown]
# Read it from left to right (the dotted line is q2' = 0):
#
# 1. **Sliding** towards the swing end: q1 chatters at the fast frequency, offset by the friction
#    angle from q2; the slip speed falls with the swing, oscillating with q1.
# 2. A chatter trough touches zero slip: a first, brief **rolling** phase, the friction limit is
#    reached at once, a **transition** and sliding again.
# 3. The next trough that reaches zero starts the long **rolling** phase, here shortly before
#    q2' = 0.  q1 now runs 500 times faster than q2, from one side of the load line to the other,
#    while the friction force needed to roll grows.
# 4. At |F| = mu_s N the contact breaks away: a short **transition** (orange; it lasts a sample
#    or two, so a dash-dotted line marks it), then sliding the other way, the chatter starting again.
#
# With a live kernel, the sliders below pick another swing end and the width of the window.

# %%
try:
    from ipywidgets import FloatSlider, IntSlider, interact
except ImportError:
    interact = None
    print("ipywidgets is not installed: no slider (pip install ipywidgets)")

if interact is not None:
    def _zoom(k, half_width_ms):
        zoom(k, half_width_ms)
        plt.show()

    interact(_zoom, k=IntSlider(value=2, min=0, max=len(ends) - 1, description="swing end", continuous_update=False),
             half_width_ms=FloatSlider(value=50.0, min=5.0, max=200.0, step=5.0, description="+- ms", continuous_update=False))

# %% [markdown]
# *In a static rendering of this notebook (the docs site, a rendered `.ipynb`) the sliders do
# nothing: there is no kernel behind them.  The figure above is the default, swing end 2.*
#
# ## The rolling phases, swing end by swing end
#
# The rolling per swing end is all the rolling in the window between the midpoints to its
# neighbours (`metrics.rolling_time_near`, the report's definition); "long roll" is the longest
# phase in the window, with its start and its end measured from q2' = 0.  Swing ends alternate
# between right (q2 > 0, R) and left (L).

# %%
runs = metrics.phase_runs(tr.t, tr.phase, "rolling")
per_end = metrics.rolling_time_near(ends.t, runs)
edges = np.concatenate([[-np.inf], 0.5 * (ends.t[1:] + ends.t[:-1]), [np.inf]])
long_start, long_end, n_phases = [], [], []
for k, te in enumerate(ends.t):
    inside = [(a, b) for a, b in runs if edges[k] <= a < edges[k + 1]]
    a, b = max(inside, key=lambda ab: ab[1] - ab[0])
    long_start.append(a - te)
    long_end.append(b - te)
    n_phases.append(len(inside))
long_start, long_end = np.array(long_start), np.array(long_end)
print(f"{len(runs)} rolling phases, {1e3 * np.sum(runs[:, 1] - runs[:, 0]):.1f} ms in all "
      f"({100 * np.sum(runs[:, 1] - runs[:, 0]) / tr.t[-1]:.1f} % of the run)")
print(" k  side  t (s)   amplitude   rolling   phases   long roll from .. to (ms from q2' = 0)")
for k, te in enumerate(ends.t):
    side = "R" if ends.q2[k] > 0 else "L"
    print(f"{k:2d}   {side}  {te:7.3f}  {abs(ends.q2[k]) * DEG:7.2f} deg  {1e3 * per_end[k]:6.2f} ms  {n_phases[k]:4d}"
          f"      {1e3 * long_start[k]:+6.2f} .. {1e3 * long_end[k]:+6.2f}")
after = slice(1, None)  # the swing ends after the release
f_mean = metrics.motion_summary(case, tr)["q1_frequency_hz"]
chatter_periods = per_end[after] * f_mean
print(f"after the release: {1e3 * per_end[after].min():.1f} to {1e3 * per_end[after].max():.1f} ms per swing end, "
      f"{chatter_periods.min():.1f} to {chatter_periods.max():.1f} periods of the chatter (its mean frequency while sliding over "
      f"the 15 s, {f_mean:.0f} Hz; the {f_measured:.0f} Hz above is the 0.1 to 0.7 s stretch, through the bottom of the first swing)")
inner_k = np.arange(2, len(ends) - 1)  # swing ends with two neighbours after the release
longer = [k for k in inner_k if per_end[k] > max(per_end[k - 1], per_end[k + 1])]
shorter = [k for k in inner_k if per_end[k] < min(per_end[k - 1], per_end[k + 1])]
side = lambda k: "R" if ends.q2[k] > 0 else "L"
print("rolling longer than both neighbours at swing ends " + ", ".join(f"{k} {side(k)}" for k in longer))
print("rolling shorter than both neighbours at swing ends " + ", ".join(f"{k} {side(k)}" for k in shorter))
print(f"from one swing end to the next, the long roll's end moves by {1e3 * np.mean(np.abs(np.diff(long_end[after]))):.2f} ms "
      f"on average, its start by {1e3 * np.mean(np.abs(np.diff(long_start[after]))):.2f} ms")

# %% [markdown]
# Every swing end rolls, for a few chatter periods: the paper's "rolling occurs briefly at the
# end of each swing" (the report's claim *rolling-brief*).  Look at the rolling column: it
# **alternates**.  For most of the run every other swing end rolls a few milliseconds longer than
# its neighbours on either side; for a stretch of swing ends the longer ones are all on one side,
# then the pattern slips and they are on the other (the two printed lists).  The last two columns
# say where the difference comes from: the long roll's *end* hardly moves from one swing end to
# the next, its *start* does (the printed averages).  Exercise 2 asks why.
#
# ## The energy balance
#
# The mechanical energy of the two-angle pendulum (B* at $(R-r)\,\mathbf{a_1} + L\,\mathbf{b_1}$ from O)
#
# $$E = \tfrac12 m\left[(R-r)^2\dot q_1^2 + L^2\dot q_2^2 + 2(R-r)L\,\dot q_1\dot q_2\cos(q_2-q_1)\right]
#      + \tfrac12 J\dot q_2^2 - mg\left[(R-r)\cos q_1 + L\cos q_2\right]$$
#
# can only be lost to friction.  The reference carries the friction work $W(t)=\int F\,\sigma\,dt$
# (`tr.friction_work`, negative) as a state, so the balance $E(0) - E(t) = -W(t)$ is a test of the
# whole hybrid integration.  The one other loss is the tiny impulse that removes the leftover
# slip (below eps1) when rolling starts, reported as `meta["projection_energy_loss"]`.

# %%
def mechanical_energy(case, tr):
    """T + V of the two-angle pendulum (V = 0 with O' and B* level with O), J."""
    m, c, L = case.mass, case.clearance, case.arm_length
    T = 0.5 * m * ((c * tr.q1dot) ** 2 + (L * tr.q2dot) ** 2 + 2 * c * L * tr.q1dot * tr.q2dot * np.cos(tr.q2 - tr.q1))
    T += 0.5 * case.centroidal_inertia * tr.q2dot**2
    return T - m * case.gravity * (c * np.cos(tr.q1) + L * np.cos(tr.q2))


E = mechanical_energy(case, tr)
lost = E[0] - E
residual = lost + tr.friction_work
at_rest = -MG * (case.clearance + case.arm_length)  # E hanging still
print(f"energy lost in 15 s     {lost[-1]:.6f} J  ({100 * lost[-1] / (E[0] - at_rest):.0f} % of the release's {E[0] - at_rest:.2f} J)")
print(f"friction work           {-tr.friction_work[-1]:.6f} J")
print(f"largest |lost + W|      {1e6 * np.max(np.abs(residual)):.3f} µJ")
print(f"projection losses       {1e6 * tr.meta['projection_energy_loss']:.3f} µJ")
print(f"metrics.dissipated_energy agrees to {np.max(np.abs(metrics.dissipated_energy(case, tr) - lost)):.1e} J")

fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
ax[0].plot(tr.t, lost, label="E(0) - E(t)")
ax[0].plot(tr.t, -tr.friction_work, "--", label="-W(t), friction work")
ax[0].set_ylabel("energy (J)")
ax[0].legend()
ax[1].plot(tr.t, residual * 1e6, color="C3")
ax[1].set_ylabel("(E(0) - E) + W  (µJ)")
ax[1].set_xlabel("t (s)")
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()

# %% [markdown]
# The energy goes in steps, one per half swing, largest where the pendulum is fastest; the
# balance closes to a fraction of a microjoule, and that remainder is the projection loss at the
# starts of rolling (the two printed numbers).  The amplitude falls by about a degree per half
# swing, almost linearly (the amplitude column above): the signature of a friction torque that
# does not depend on speed.  [Notebook 2](02_four_friction_models.py) puts numbers on that torque
# and compares the paper's three simpler friction models with it.
#
# ## Exercises
#
# **1.**  Derive the chatter frequency $f_1 = \frac{1}{2\pi}\sqrt{g\,(mL^2+J)/((R-r)\,J)}$ from Eqs. 2-3
# without friction, linearized about $q_1 = q_2 = 0$.  Why does J, the pendulum's centroidal inertia (the
# whole body B about its mass centre B*, printed at the top), appear?
#
# <details><summary>Answer</summary>
#
# Linearized, Eq. 2 is $(R-r)\ddot q_1 + L\ddot q_2 + g q_1 = 0$ and Eq. 3 is
# $mL[(R-r)\ddot q_1 + L\ddot q_2 + g q_2] + J\ddot q_2 = 0$.  Subtracting mL times the first from the
# second leaves $J\ddot q_2 = mgL\,(q_1 - q_2)$: the pendulum turns only through the small torque of
# gravity about O' when O' is off the vertical.  At a high frequency $\omega$ that torque can hardly
# move it: $q_2 \approx -\frac{mgL}{\omega^2 J}q_1$.  Put back into the first equation,
# $-\omega^2(R-r) + g + \frac{mgL^2}{J} = 0$, so $\omega^2 = \frac{g\,(mL^2+J)}{(R-r)\,J}$.  The mass centre
# B* stays nearly put while O' swings on its circle of radius R - r, so the arm tilts and gravity
# restores O' with the lever $mL^2/J$ on top of its own weight: a small J (a pendulum whose inertia
# about O' is mostly $mL^2$) makes the chatter fast.  The cell below checks it against the exact
# eigenfrequencies of the linearized two-angle system.
#
# </details>
#
# **2.**  The problem is mirror-symmetric: left and right swing ends are alike.  Why then do the
# rolling times alternate from one swing end to the next?
#
# <details><summary>Answer</summary>
#
# The table's last two columns: the long roll *ends* at nearly the same time after q2' = 0 at every
# swing end (the break-away of Eq. 8 is set by the slow swing), but it *starts* either a few
# milliseconds before q2' = 0 or near it.  A roll starts at a trough of the chatter that brings the
# slip to zero (the zoom), and which trough holds (rather than giving a brief roll that breaks away
# at once) depends on the phase of the chatter as the swing end approaches.  That phase is not set
# by the side: the chatter is started anew at every break-away (the contact leaves rolling with q1
# turning r/(R-r) times as fast as q2, which launches an oscillation as large as the chatter
# itself: the cell below), and then runs for a whole half swing, a couple of hundred periods whose
# count changes a little from one half swing to the next.  Here the phase it arrives with happens
# to alternate, so long and short rolls alternate, and the pattern slips whenever the count has
# drifted by enough.  It is a property of the chatter's timing, not of left and right.
#
# </details>
#
# **3.**  A friction torque $\tau$ that does not depend on speed takes the same amplitude from every
# half swing.  How much, for small swings?  Predict it from the quasi-static Coulomb torque
# $\mu_k r\,mg/\sqrt{1+\mu_k^2}$ (the contact force balancing the weight at the friction angle) and
# compare with the run.
#
# <details><summary>Answer</summary>
#
# Over a half swing from A to A' the pendulum loses $mgL(\cos A' - \cos A)$ of potential energy to
# the friction work $\tau(A + A')$.  For small swings $\cos A \approx 1 - A^2/2$, so
# $mgL(A^2 - A'^2)/2 = \tau(A + A')$, and $A - A' = 2\tau/(mgL)$.  These swings are not small (45 down
# to below 30 deg): keeping $\cos A' - \cos A \approx \sin A\,(A - A')$ gives
# $A - A' \approx \frac{2\tau}{mgL}\,\frac{A}{\sin A}$, the **large-amplitude factor** $A/\sin A$ a few to
# ten per cent above 1 here (printed).  The cell below prints both predictions and the run's mean
# loss: the run loses more still, because the bearing carries more than mg over most of the angle
# a swing covers (N / mg above: it drops below 1 only near the swing ends; the cell prints the
# share), so the Coulomb torque is larger than the quasi-static one.  With the torque that actually
# dissipates the energy, the friction work over the angle travelled (notebook 2), and the factor,
# the prediction meets the run's loss (printed).
#
# </details>

# %%
# checks for the exercises
from scipy.linalg import eigh

m, c, L, J, g = case.mass, case.clearance, case.arm_length, case.centroidal_inertia, case.gravity
M = np.array([[m * c * c, m * c * L], [m * c * L, m * L * L + J]])  # kinetic energy 1/2 u^T M u at q1 = q2 = 0
K = np.diag([m * g * c, m * g * L])  # potential energy 1/2 q^T K q
slow, fast_mode = np.sqrt(eigh(K, M, eigvals_only=True)) / (2 * math.pi)
print(f"1. linearized two-angle system: {fast_mode:.1f} Hz and {slow:.4f} Hz; f1 = {f1:.1f} Hz, omega0 / 2 pi = {w0 / (2 * math.pi):.4f} Hz")

brk = np.array([b for _, b in runs])  # the break-aways: the first sample after each rolling phase
i_brk = np.searchsorted(tr.t, brk) - 1  # the last rolling sample
launch = np.abs(tr.q1dot[i_brk]) / (2 * math.pi * f1 * np.sqrt(tr.normal_force[i_brk] / MG))
rms = metrics.signals(case, tr.resample(np.arange(0.0, 15.0, dt)), event_tol=0.0).q1_fast_rms
print(f"2. long rolls end {1e3 * long_end[after].min():.1f} to {1e3 * long_end[after].max():.1f} ms after q2' = 0 and start "
      f"{1e3 * long_start[after].min():+.1f} to {1e3 * long_start[after].max():+.1f} ms from it;")
print(f"   at the break-aways q1' / (2 pi f) = {DEG * np.median(launch):.1f} deg (median): the chatter's RMS is {DEG * rms:.2f} deg, "
      f"its peak about {DEG * rms * math.sqrt(2):.1f} deg; a half swing holds about "
      f"{metrics.motion_summary(case, tr)['q1_frequency_hz'] * np.mean(np.diff(ends.t)):.0f} chatter periods")
quasi_static = case.mu_kinetic * case.journal_radius * MG / math.sqrt(1 + case.mu_kinetic**2)
predicted = 2 * quasi_static / (MG * case.arm_length)
mid = 0.5 * (np.abs(ends.q2[1:]) + np.abs(ends.q2[:-1]))  # each half swing's mean amplitude
amplitude_factor = mid / np.sin(mid)
effective = -tr.friction_work[-1] / np.trapezoid(np.abs(tr.q2dot), tr.t)  # friction work / angle travelled
print(f"3. 2 tau / (m g L) = {predicted * DEG:.3f} deg per half swing with tau = {quasi_static:.4f} N m; x A / sin A "
      f"({amplitude_factor.min():.3f} to {amplitude_factor.max():.3f}): {predicted * amplitude_factor.mean() * DEG:.3f} deg; "
      f"the run loses {metrics.motion_summary(case, tr)['mean_loss_per_half_swing_deg']:.3f} deg per half swing (mean)")
print(f"   with the effective torque {effective:.4f} N m and the factor: "
      f"{2 * effective / (MG * case.arm_length) * amplitude_factor.mean() * DEG:.3f} deg")
half = tr.window(ends.t[1], ends.t[2])  # the second half swing, clear of the release
turned = np.abs(np.diff(half.q2))
above = metrics.slow_part(half.normal_force, dt, f1)[1:] > MG
above_mg_share = turned[above].sum() / turned.sum()
print(f"   from swing end 1 to 2, N (slow part) exceeds mg over {100 * above_mg_share:.0f} % of the angle the pendulum turns")
