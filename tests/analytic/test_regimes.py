"""Each regime of the validation suite (comparisons/cases/*.toml) as the exact model's physics: what the
case file's header says the reference does there, against closed forms and bounds derived here."""

import math

import numpy as np
import pytest

from analytic.equations import coulomb
from analytic.runners import coulomb as coulomb_run
from comparisons import load_case, metrics
from comparisons.units import load_run


def _run(name, **changes):
    case = load_case(name)
    if changes:
        case = case.with_values(**changes)
    spec = load_run(name)
    return case, coulomb_run.simulate(case, t_end=spec.t_end, **spec.reference)


# --------------------------------------------------------------------------- spin-down
@pytest.fixture(scope="module")
def spin():
    case, tr = _run("spin-down")
    return case, tr, metrics.spin_down_closed_form(case), metrics.spin_down(case, tr)


def test_spin_down_decelerates_at_the_closed_form_of_its_orbit(spin):
    """At L = 0 the journal slides on a closed orbit about the friction angle; the rotor decelerates at
    mu_k r <N> / J.  A line fitted to q2' over a whole number of orbit periods is off by at most the q2'
    ripple along the orbit over the window."""
    case, tr, closed, run = spin
    t_lo, t_hi = 5 * closed["orbit_period_s"], run["stop_time_s"] - 2 * closed["end_game_s"]
    w = (tr.t >= t_lo) & (tr.t <= t_hi)
    trend = np.polyval(np.polyfit(tr.t[w], tr.q2dot[w], 1), tr.t[w])
    ripple = float(np.ptp(tr.q2dot[w] - trend))
    tol = ripple / (t_hi - t_lo) / closed["deceleration_chatter"]
    assert tol < 1e-4
    assert run["deceleration"] == pytest.approx(closed["deceleration_chatter"], rel=tol)
    # the chatter raises the mean load: faster than the plain closed form m g r sin(phi) / J, by <N> / (m g cos phi)
    assert run["deceleration"] / closed["deceleration"] - 1 == pytest.approx(
        closed["mean_normal_force"] / (case.mass * case.gravity * math.cos(closed["friction_angle_rad"])) - 1, rel=1e-3)


def test_spin_down_contact_sits_at_the_friction_angle_on_average(spin):
    """Mean contact angle = the orbit's mean within one sample of the window's ends; the orbit is centred
    beyond the friction angle by the chatter, q1 between its two turning points 0 and b."""
    case, tr, closed, run = spin
    dt = 1e-4
    window = run["stop_time_s"] - 2 * closed["end_game_s"] - 5 * closed["orbit_period_s"]
    tol = abs(closed["orbit_q1_min_rad"]) * dt / window
    assert run["mean_contact_angle_rad"] == pytest.approx(closed["mean_contact_angle_rad"], abs=tol)
    phi = math.atan(case.mu_kinetic)
    assert -closed["mean_contact_angle_rad"] - phi == pytest.approx(math.radians(0.0639), abs=math.radians(2e-4))
    sliding = tr.t < run["stop_time_s"] - closed["end_game_s"]
    assert tr.q1[sliding].min() == pytest.approx(closed["orbit_q1_min_rad"], abs=1e-4)  # an extremum between samples
    assert tr.q1[sliding].max() <= 1e-12


def test_spin_down_stops_within_its_end_game_and_then_rocks_in_rolling(spin):
    case, tr, closed, run = spin
    assert abs(run["stop_time_s"] - closed["stop_time_chatter_s"]) <= closed["end_game_s"]
    last = max(e["t"] for e in tr.meta["events"])
    after = tr.t > last
    assert set(np.unique(tr.phase[after])) == {"rolling"} and tr.t[-1] - last > 1.0
    friction = np.abs(tr.friction_torque[after] / case.journal_radius)
    assert np.all(friction <= case.mu_static * tr.normal_force[after])
    energy = coulomb.mechanical_energy(case, tr.q1, tr.q2, tr.q1dot, tr.q2dot)
    assert np.ptp(energy[after]) < 1e-9  # rolling is conservative


# --------------------------------------------------------------------------- static-hold
def test_static_hold_is_held_by_the_exact_model():
    """Released in the rolling equilibrium r sin q1 = L sin q2 that needs |F|/N = tan q1 = 0.14 < mu_s: the
    contact moves no further than the release's offset from the float equilibrium and the solver's error
    allow, R [2 (r / (R - r)) |q2''(0)| M / K + n_steps (atol + rtol |q1|)] (the rock is conservative)."""
    case, tr = _run("static-hold")
    assert math.tan(case.q1_initial) == pytest.approx(0.14, rel=1e-12) and case.mu_kinetic < 0.14 < case.mu_static
    p = coulomb.params(case)
    q2dd, N, F = coulomb.rolling_accel(case.q1_initial, case.q2_initial, 0.0, p)
    assert F / N == pytest.approx(0.14, rel=1e-12)
    m, r, c, L, J = case.mass, case.journal_radius, case.clearance, case.arm_length, case.centroidal_inertia
    M = m * (r * r - 2 * r * L * math.cos(case.q2_initial - case.q1_initial) + L * L) + J
    K = m * case.gravity * (r * r * math.cos(case.q1_initial) / c + L * math.cos(case.q2_initial))
    solver = tr.meta["solver"]
    bound = case.bearing_radius * (2 * (r / c) * abs(q2dd) * M / K
                                   + solver["n_steps"] * (solver["atol"] + solver["rtol"] * abs(case.q1_initial)))
    assert set(np.unique(tr.phase)) == {"rolling"} and [e["kind"] for e in tr.meta["events"]] == ["rolling_start"]
    assert case.bearing_radius * np.max(np.abs(tr.q1 - case.q1_initial)) <= bound < 1e-10


def test_static_hold_slides_with_one_coefficient():
    """With mu_s = mu_k = 0.13 < 0.14 the load slides at once: it breaks away at t = 0, the slide ends in a
    rolling entry within half a contact-mode period, and the contact travels at least to the kinetic friction
    angle atan(mu_k)."""
    case, tr = _run("static-hold", mu_static=0.13)
    events = tr.meta["events"]
    assert events[0]["kind"] == "transition_start" and events[0]["t"] == 0.0
    f1 = metrics.contact_mode_frequency(case)
    t_entry = next(e["t"] for e in events if e["kind"] == "rolling_entry")
    assert 0 < t_entry < 0.5 / f1 and set(np.unique(tr.phase[tr.t < t_entry])) == {"sliding"}
    assert np.max(case.q1_initial - tr.q1) >= case.q1_initial - math.atan(case.mu_kinetic)
    assert not metrics.rest_state(case, tr)["rest_time_s"] == tr.t[0]  # not held from the start


# --------------------------------------------------------------------------- wide-clearance
def _rolling_per_swing_end(case, tr):
    (g,) = metrics.on_grid([tr], metrics.common_grid([tr]))
    sig = metrics.signals(case, g, 0.0)
    return metrics.rolling_per_swing_end(sig.ends.t, sig.rolling, float(g.t[0]))  # the release excluded


def test_wide_clearance_rolls_longer_at_every_swing_end():
    """Rolling lasts ~ sqrt(2 (R - r) dq1 / (r q2'')): 25 x the clearance, 5 x longer; within the two runs'
    scatter from one swing end to the next (the chatter's phase at the first touch)."""
    wide_case, wide = _run("wide-clearance")
    paper_case, paper = _run("paper")
    w, p = _rolling_per_swing_end(wide_case, wide), _rolling_per_swing_end(paper_case, paper)
    assert w.min() > p.max()
    expected = math.sqrt(wide_case.clearance / paper_case.clearance)
    scatter = w.std() / w.mean() + p.std() / p.mean()
    assert expected * (1 - scatter) <= w.mean() / p.mean() <= expected * (1 + scatter)


# --------------------------------------------------------------------------- high-friction
def _smallest_painleve_ratio(case, tr):
    """The sliding equations' q2'' coefficient over its frictionless value, at every sliding or transition
    sample, with the direction of the friction acting there."""
    p = coulomb.params(case)
    sel = (tr.phase != "rolling") & (tr.friction_torque != 0)
    fdir = np.sign(tr.friction_torque[sel])
    return min(coulomb.painleve_ratio(a, b, f, p) for a, b, f in zip(tr.q1[sel], tr.q2[sel], fdir))


def _painleve_floor(case):
    """1 - mu_k / mu*, mu* = min over d of (J + m L^2 sin^2 d) / |m L sin d (L cos d - r)|: no state does worse."""
    d = np.linspace(-math.pi, math.pi, 200001)
    m, L, r, J = case.mass, case.arm_length, case.journal_radius, case.centroidal_inertia
    g = np.abs(m * L * np.sin(d) * (L * np.cos(d) - r))
    mu_star = np.min((J + m * L * L * np.sin(d) ** 2)[g > 0] / g[g > 0])
    return 1 - case.mu_kinetic / mu_star


def test_high_friction_keeps_a_painleve_margin():
    """At mu_k = 0.3 the sliding equations stay solvable: the run ends normally and every sliding state's
    q2'' coefficient is at least the floor 1 - mu_k / mu* (0.515 here, 0.790 for the paper's mu_k) and above 0.3."""
    case, tr = _run("high-friction")
    assert tr.meta["status"] == 0
    assert _painleve_floor(case) == pytest.approx(0.5149, abs=1e-4)
    smallest = _smallest_painleve_ratio(case, tr)
    assert smallest >= _painleve_floor(case) - 1e-9 and smallest > 0.3
    paper_case, paper = _run("paper")
    assert _painleve_floor(paper_case) == pytest.approx(0.7898, abs=1e-4)
    assert _smallest_painleve_ratio(paper_case, paper) >= _painleve_floor(paper_case) - 1e-9


# --------------------------------------------------------------------------- long-run
def test_long_run_comes_to_rest_and_is_held():
    """Over 60 s the swing decays through stick-slip and the pendulum comes to rest, held by static friction:
    nothing happens after the last stick, the friction it needs stays within mu_s N, and the energy is
    constant (rolling is conservative).  Counted without the rolling rocks, its swing ends are the swings'."""
    case, tr = _run("long-run")
    last = tr.meta["events"][-1]
    Tr = metrics.rolling_period(case)
    assert last["kind"] == "rolling_start" and last["t"] < tr.t[-1] - 2 * Tr
    after = tr.t > last["t"]
    assert np.all(np.abs(tr.friction_torque[after] / case.journal_radius) <= case.mu_static * tr.normal_force[after])
    energy = coulomb.mechanical_energy(case, tr.q1, tr.q2, tr.q1dot, tr.q2dot)
    assert np.ptp(energy[after]) < 1e-9
    rest = metrics.rest_state(case, tr)
    assert rest["at_rest"] and rest["rest_time_s"] <= last["t"] + Tr
    assert rest["rock_peak_to_peak_rad"] <= rest["band_rad"] and abs(rest["creep_rad"]) <= rest["band_rad"] / 2
    robust = metrics.pendulum_swing_ends(case, tr.t, tr.q2, tr.q2dot)
    every = metrics.swing_ends(tr.t, tr.q2, tr.q2dot, min_separation=metrics.swing_merge_window(case))
    assert len(every) > len(robust) and robust.t[-2] < rest["rest_time_s"]  # the rocks are dropped, the swings kept
    assert np.all(np.abs(np.diff(robust.q2)) >= metrics.rolling_rock_bound(case))
