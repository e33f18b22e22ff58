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
# Banerjee & Kane, *Modeling and Simulation of Rotor Bearing Friction*, study the simplest
# machine with a bearing: a compound pendulum B whose journal (radius r) sits in a bearing
# (radius R) with a radial clearance R - r of only 0.002 in.  Nothing holds the journal but its
# contact with the bearing, and that contact has Coulomb friction.
#
# This notebook
#
# 1. draws the geometry and names the two angles q1 and q2;
# 2. explains why such a bearing has **two** degrees of freedom and why Coulomb friction needs
#    **three** sets of equations (sliding, rolling, the transition between them);
# 3. runs the project's exact Coulomb reference and looks at q1 and q2 (the paper's Fig. 2);
# 4. zooms on the end of a swing, where the contact stops sliding, rolls and breaks away;
# 5. checks the energy balance: what the pendulum loses is exactly what friction takes.
#
# Everything goes through the project's public API: `load_case`, `simulate` and
# `comparisons.plotting`.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, Circle, FancyArrowPatch, Wedge

from comparisons import load_case, simulate
from comparisons import plotting

# %matplotlib inline

IN, LBF = 0.0254, 4.4482216152605  # the paper's units, in SI
DEG = 180.0 / math.pi

# %% [markdown]
# ## The case
#
# `load_case("paper")` reads `comparisons/cases/paper.toml`, where every value carries its unit,
# and converts once to SI floats.  The paper's values, back in its own units:

# %%
case = load_case("paper")
print(f"journal radius r        {case.journal_radius / IN:8.4f} in")
print(f"bearing radius R        {case.bearing_radius / IN:8.4f} in   clearance R - r = {case.clearance / IN:.4f} in")
print(f"arm O'B*  L             {case.arm_length / IN:8.4f} in")
print(f"weight mg               {case.weight / LBF:8.4f} lbf")
print(f"centroidal inertia J    {case.centroidal_inertia / (LBF * IN):8.4f} lbf in s^2")
print(f"mu_k, mu_s              {case.mu_kinetic:8.4f}, {case.mu_static:.4f}")
print(f"eps1, eps2              {case.eps_roll / IN:8.4f}, {case.eps_slip / IN:.4f} in/s")
print(f"release                 q1 = {case.q1_initial * DEG:.0f} deg, q2 = {case.q2_initial * DEG:.0f} deg, at rest")

# %% [markdown]
# ## The geometry
#
# O is the centre of the bearing, O' the centre of the journal, C the contact point and B* the
# mass centre of the pendulum, a distance L from O' along the unit vector **b1**.  Both angles are
# measured from the downward vertical, counter-clockwise positive:
#
# * **q1**, the *contact angle*, is the direction of OC (and of OO', since O, O' and C are on one
#   line while the journal touches the bearing);
# * **q2**, the *pendulum angle*, is the direction of O'B*.
#
# At C the unit vector **a1** points out of the bearing (along OC), **a2** along the tangent.  The
# bearing pushes the journal with the normal force N along -**a1** and the friction force F along
# **a2** (drawn for the journal's point C sliding along -**a2**).  The clearance is exaggerated about 200
# times in the drawing: the real one is 0.2 % of r.

# %%
def draw_geometry(q1=math.radians(35.0), q2=math.radians(15.0), R=1.0, r=0.72, L=2.0):
    """Fig. 1 of the paper, drawn: bearing, journal, pendulum, contact point and angles (not to scale)."""
    def down(a):  # unit vector at angle a from the downward vertical
        return np.array([math.sin(a), -math.cos(a)])

    O, Op = np.zeros(2), (R - r) * down(q1)
    C, B = R * down(q1), (R - r) * down(q1) + L * down(q2)
    a1, a2, b1 = down(q1), np.array([math.cos(q1), math.sin(q1)]), down(q2)
    b2 = np.array([math.cos(q2), math.sin(q2)])
    fig, ax = plt.subplots(figsize=(6.5, 8.0))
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

    def arrow(start, vec, colour, label, off=(0.0, 0.0)):
        ax.add_patch(FancyArrowPatch(start, start + vec, arrowstyle="-|>", mutation_scale=15, color=colour, lw=1.6, zorder=6))
        ax.annotate(label, start + vec + np.array(off), color=colour, fontsize=13, zorder=6)

    arrow(1.18 * R * a1, 0.25 * a2, "C3", "a2", (0.03, -0.02))
    arrow(1.18 * R * a1, 0.25 * a1, "C3", "a1", (0.03, -0.06))
    arrow(C, 0.3 * a2, "C1", "F", (0.04, 0.0))
    arrow(C, -0.36 * a1, "C2", "N", (-0.12, 0.0))
    arrow(Op + 1.05 * b1 + 0.12 * b2, 0.3 * b1, "C0", "b1", (0.05, 0.0))
    ax.annotate("R - r, the clearance\n(exaggerated about 200x)", 0.5 * Op, xytext=(-1.45, 1.3),
                arrowprops=dict(arrowstyle="->", color="0.3"), fontsize=10, color="0.3")
    ax.annotate("L", Op + 1.45 * b1 - 0.14 * b2, fontsize=13, color="C0")
    ax.set_aspect("equal")
    ax.set_xlim(-1.45, 1.7)
    ax.set_ylim(-2.45, 1.45)
    ax.axis("off")
    ax.set_title("Journal-bearing pendulum (paper Fig. 1, clearance exaggerated)")
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.95)
    return fig


fig = draw_geometry()

# %% [markdown]
# ## Two degrees of freedom
#
# A journal that fitted its bearing exactly would be a hinge: one angle, q2.  With any
# clearance at all, O' is free to move on a circle of radius R - r about O, so the pendulum has
# **two** degrees of freedom, q1 and q2.  The point C *of the journal* moves along the bearing
# with the slip speed (paper Eq. 5)
#
# $$v_C = (R - r)\,\dot q_1 + r\,\dot q_2 .$$
#
# * **Sliding** (v_C != 0): q1 and q2 are independent.  The journal centre O' then behaves like a
#   pendulum of length R - r = 0.002 in, so q1 oscillates fast, at about
#   $f_1 = \frac{1}{2\pi}\sqrt{g\,(mL^2+J)/((R-r)\,J)}$, some 236 Hz here: the chatter of the paper's Fig. 2.
# * **Rolling** (v_C = 0): the journal rolls on the bearing without slipping, q1 is tied to q2 by
#   $\dot q_1 = -\frac{r}{R-r}\dot q_2$, **500 times faster** than the pendulum turns, and one degree of
#   freedom is left (Eq. 6).

# %%
def contact_mode_frequency(case):
    """f1 (Hz): O' as a pendulum of length R - r, with q2 free (the estimate in the text above)."""
    return math.sqrt(case.gravity * case.pivot_inertia / (case.clearance * case.centroidal_inertia)) / (2 * math.pi)


def pendulum_frequency(case):
    """omega0 (rad/s): the small swing of the pendulum about O, sqrt(m g L / (m L^2 + J))."""
    return math.sqrt(case.mass * case.gravity * case.arm_length / case.pivot_inertia)


w0 = pendulum_frequency(case)
print(f"pendulum: omega0 = {w0:.3f} rad/s, period {2 * math.pi / w0:.3f} s (small swings)")
print(f"contact angle: f1 = {contact_mode_frequency(case):.0f} Hz, period {1e3 / contact_mode_frequency(case):.2f} ms")
print(f"rolling: q1' = -{case.journal_radius / case.clearance:.0f} q2'")

# %% [markdown]
# ## Why Coulomb friction needs three sets of equations
#
# Coulomb's law is not a function of the slip speed.  While the contact slides it gives the
# friction force, $F = -\mu_k N\,\mathrm{sign}(v_C)$ (Eq. 1); while it sticks it gives only an
# inequality, $|F| \le \mu_s N$, and F is whatever force keeps $v_C = 0$.  Hence three regimes,
# each with its own equations of motion:
#
# | regime | equations | unknowns | valid while | ends when |
# |---|---|---|---|---|
# | **sliding** | Eqs. 2-4 | q1'', q2'', N (N contains q2'': one linear solve) | v_C != 0 | &#124;v_C&#124; falls to eps1 (Eq. 5) |
# | **rolling** (sticking) | Eq. 6, one angle | q2''; F and N are reactions | &#124;F&#124; <= mu_s N (Eqs. 7-8) | &#124;F&#124; reaches mu_s N |
# | **transition** | Eqs. 2-3 with Eq. 9 | q1'', q2'', N | &#124;v_C&#124; < eps2 | &#124;v_C&#124; reaches eps2 (Eq. 10) |
#
# The transition is needed because rolling ends with $v_C = 0$: the sliding law cannot say which
# way friction acts.  The paper keeps the direction friction had at the end of rolling, with the
# kinetic magnitude $\mu_k N$, until the slip has grown to eps2.  The other friction models of the
# paper (notebook 2) have none of this: one angle, one equation.
#
# The project's reference integrates each regime with a compiled DOP853 and locates every switch
# as an event on the solver's dense output (`analytic/runners/coulomb.py`).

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
fig = plotting.paper_figure_2(tr)

# %% [markdown]
# This is the paper's Fig. 2.  q2 (dashed) is a damped swing.  q1 (solid) follows it, offset and
# blurred by the fast oscillation, and jumps at every swing end: that is where the contact rolls.
#
# Two things to look at.  First, **where the contact sits while sliding**: the contact force (N and
# F together) is inclined to the normal by the friction angle $\varphi = \arctan\mu_k$, and it
# balances the load on the journal, so C sits $\varphi$ to one side of the load line, the side set
# by the sliding direction.  The load line is close to the arm; it tilts away from it while the
# pendulum accelerates, which makes q1 - q2 ramp within each half swing around $\pm\varphi$.
# Second, the **fast part of q1**: its frequency, against the estimate f1.

# %%
sliding = tr.phase == "sliding"
offset = (tr.q1 - tr.q2) * DEG
for sign, name in ((1, "v_C > 0"), (-1, "v_C < 0")):
    sel = sliding & (np.sign(tr.slip) == sign)
    print(f"sliding with {name}: mean q1 - q2 = {offset[sel].mean():+.2f} deg")
print(f"friction angle arctan(mu_k) = {math.degrees(math.atan(case.mu_kinetic)):.2f} deg")

# the fast part of q1: q1 minus its running mean over one f1 period; its frequency by zero crossings
dt = tr.t[1] - tr.t[0]
width = int(round(1 / (contact_mode_frequency(case) * dt)))
window = tr.window(0.1, 0.7)  # one sliding stretch of the first swing
fast = window.q1 - np.convolve(window.q1, np.ones(width) / width, mode="same")
inner = fast[width:-width]
crossings = np.count_nonzero(np.signbit(inner[1:]) != np.signbit(inner[:-1]))
f_measured = crossings / 2 / (window.t[-width] - window.t[width])
print(f"fast part of q1 from 0.1 s to 0.7 s: {f_measured:.0f} Hz (estimate f1 = {contact_mode_frequency(case):.0f} Hz)")

fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
ax[0].plot(tr.t, offset, lw=0.3, color="k")
ax[0].set_ylabel("q1 - q2 (deg)")
ax[0].axhline(math.degrees(math.atan(case.mu_kinetic)), color="C3", lw=0.8, ls="--", label="+-arctan(mu_k)")
ax[0].axhline(-math.degrees(math.atan(case.mu_kinetic)), color="C3", lw=0.8, ls="--")
ax[0].set_ylim(-30, 30)
ax[0].legend(loc="upper right")
ax[1].plot(tr.t, tr.normal_force / case.weight, lw=0.3, color="C2")
ax[1].set_ylabel("N / mg")
ax[1].set_xlabel("t (s)")
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()

# %% [markdown]
# The fast oscillation is measured faster than f1: f1 assumed the bearing carries mg, but through
# the bottom of a swing it carries mg plus the centripetal load (N / mg above, seen through the
# chatter, reaches about 1.5 in the first swing), and q1 is a pendulum in that stronger "gravity".
# Notebook 4 follows f1 as the clearance changes.
#
# ## Zoom on a swing end
#
# The swing ends are where q2' changes sign.  Around each one the slip speed runs down to
# zero through the chatter, and the contact rolls (green) and breaks away through the
# transition (orange).  `plotting.compare(..., shade=tr)` shades the phases.

# %%
def swing_end_times(tr, case):
    """Times of the sign changes of q2' (swing ends), chatter within a quarter period merged."""
    v = tr.q2dot
    i = np.flatnonzero(np.signbit(v[1:]) != np.signbit(v[:-1]))
    t = tr.t[i] + (tr.t[i + 1] - tr.t[i]) * v[i] / (v[i] - v[i + 1])
    keep, quarter = [], 0.5 * math.pi / pendulum_frequency(case)
    for ti in t:
        if not keep or ti - keep[-1] > quarter:
            keep.append(ti)
    return np.array(keep)


ends = swing_end_times(tr, case)
print(f"{ends.size} swing ends in 15 s, every {np.mean(np.diff(ends)):.3f} s")


def zoom(k=2, half_width_ms=50.0):
    """q1, q2, slip speed and N around swing end number k, phases shaded."""
    te, h = ends[k], half_width_ms / 1e3
    fig = plotting.compare([tr], channels=("q1", "q2", "slip", "normal_force"), window=(te - h, te + h), shade=tr)
    fig.axes[0].set_title(f"swing end {k} at t = {te:.3f} s")
    return fig


fig = zoom(2)

# %% [markdown]
# Read it from left to right:
#
# 1. **Sliding** towards the swing end: q1 chatters at the fast frequency, offset by the friction
#    angle from q2; the slip speed falls with the swing, oscillating with q1.
# 2. A chatter trough touches eps1: a first, brief **rolling** phase (a millisecond or two), the
#    friction limit is reached at once, a **transition** and sliding again.
# 3. The slip reaches zero for good near q2' = 0: the long **rolling** phase.  q1 now runs 500
#    times faster than q2, from one side of the arm to the other (through roughly twice the
#    friction angle), while the friction force needed to roll grows.
# 4. At |F| = mu_s N the contact breaks away: a short **transition** (orange), then sliding the
#    other way, the chatter starting again.
#
# With a live kernel, the slider picks another swing end (the figure above is the default, so the
# notebook reads the same when executed headless).

# %%
try:
    import ipywidgets as widgets
    from IPython.display import display
except ImportError:  # the figure above is all there is without ipywidgets
    widgets = None
    print("ipywidgets is not installed: no slider (pip install ipywidgets)")

if widgets is not None:
    pick = widgets.IntSlider(value=2, min=0, max=ends.size - 1, description="swing end", continuous_update=False)
    width_ms = widgets.FloatSlider(value=50.0, min=5.0, max=200.0, step=5.0, description="+- ms", continuous_update=False)
    out = widgets.Output()

    def redraw(change=None):
        with out:
            out.clear_output(wait=True)
            zoom(pick.value, width_ms.value)
            plt.show()

    pick.observe(redraw, names="value")
    width_ms.observe(redraw, names="value")
    display(widgets.VBox([widgets.HBox([pick, width_ms]), out]))

# %% [markdown]
# The rolling phases, swing end by swing end: the long one lasts about ten milliseconds, a couple of
# periods of the fast mode.

# %%
rolling = [(a, b) for phase, a, b in tr.phase_intervals() if phase == "rolling"]
print(f"{len(rolling)} rolling phases, {1e3 * sum(b - a for a, b in rolling):.1f} ms in all")
print(" k   t_end (s)   rolling phases near it (ms)")
for k, te in enumerate(ends[:8]):
    near = [1e3 * (b - a) for a, b in rolling if abs(0.5 * (a + b) - te) < 0.1]
    print(f"{k:2d}   {te:8.3f}    {', '.join(f'{d:.2f}' for d in near)}")

# %% [markdown]
# ## The energy balance
#
# The mechanical energy of the two-angle pendulum (B* at $(R-r)\,\mathbf{a_1} + L\,\mathbf{b_1}$ from O)
#
# $$E = \tfrac12 m\left[(R-r)^2\dot q_1^2 + L^2\dot q_2^2 + 2(R-r)L\,\dot q_1\dot q_2\cos(q_2-q_1)\right]
#      + \tfrac12 J\dot q_2^2 - mg\left[(R-r)\cos q_1 + L\cos q_2\right]$$
#
# can only be lost to friction.  The reference carries the friction work $W(t)=\int F\,v_C\,dt$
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
at_rest = -case.weight * (case.clearance + case.arm_length)  # E hanging still
print(f"energy lost in 15 s     {lost[-1]:.6f} J  ({100 * lost[-1] / (E[0] - at_rest):.0f} % of the release's {E[0] - at_rest:.2f} J)")
print(f"friction work           {-tr.friction_work[-1]:.6f} J")
print(f"largest |lost + W|      {np.max(np.abs(residual)):.2e} J")
print(f"projection losses       {tr.meta['projection_energy_loss']:.2e} J")
try:  # the project's metric, when comparisons.metrics is installed
    from comparisons import metrics
    print(f"metrics.dissipated_energy agrees to {np.max(np.abs(metrics.dissipated_energy(case, tr) - lost)):.1e} J")
except ImportError:
    pass

fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
ax[0].plot(tr.t, lost, label="E(0) - E(t)")
ax[0].plot(tr.t, -tr.friction_work, "--", label="-W(t), friction work")
ax[0].set_ylabel("J")
ax[0].legend()
ax[1].plot(tr.t, residual * 1e6, color="C3")
ax[1].set_ylabel("(E(0) - E) + W  (uJ)")
ax[1].set_xlabel("t (s)")
for a in ax:
    a.grid(alpha=0.3)
fig.tight_layout()

# %% [markdown]
# The energy goes in steps, one per half swing, largest where the pendulum is fastest; the
# balance closes to a fraction of a microjoule, and that remainder is the projection loss at the
# starts of rolling.  The amplitude falls by about a degree per half swing, almost linearly: the
# signature of a friction torque that does not depend on speed.  Notebook 2 puts numbers on that
# torque and compares the paper's three simpler friction models with it.
