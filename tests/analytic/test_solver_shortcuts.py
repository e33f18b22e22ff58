"""The integrator's shortcuts give what the plain evaluation gives, bit for bit, or are proven safe:

* `coulomb.rhs_events` (the right-hand side and the event functions at one state together) equals
  `coulomb.rhs` and `coulomb.events` called apart, in every mode;
* `coulomb.slip_events` gives g[0] and g[2] exactly as `coulomb.events` does;
* where `coulomb.sliding_events_certain` says a box of states is free of contact events (1), N and the
  Painleve margin are positive at every state in it (corners, random points); where it says no event
  can fire there (2), the slip's event function is positive there too.
"""

import itertools
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analytic.case import PAPER_SI, Case
from analytic.equations import coulomb

from .test_properties import cases

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

states = st.tuples(st.floats(-0.6, 0.6), st.floats(-1.6, 1.6), st.floats(-30.0, 30.0), st.floats(-8.0, 8.0),
                   st.floats(-1.0, 1.0))


def _params(case, mode, fdir):
    p = coulomb.run_params(case, case.eps_roll, case.eps_slip)
    p[coulomb.MODE_SLOT], p[coulomb.FDIR_SLOT] = mode, fdir
    return p


@SETTINGS
@given(case=cases(), y=states, mode=st.sampled_from([coulomb.SLIDING, coulomb.ROLLING, coulomb.TRANSITION]),
       fdir=st.sampled_from([-1.0, 1.0]))
def test_rhs_events_is_rhs_and_events_bit_for_bit(case, y, mode, fdir):
    p = _params(case, mode, 0.0 if mode == coulomb.ROLLING else fdir)
    y = np.array(y)
    dy, g = np.full(5, np.nan), np.full(4, np.nan)
    dy2, g2 = np.full(5, np.nan), np.full(4, np.nan)
    trig = coulomb.rhs_events(0.0, y, p, dy, g)
    coulomb.rhs(0.0, y, p, dy2)
    coulomb.events(0.0, y, p, g2)
    assert dy.tobytes() == dy2.tobytes() and g.tobytes() == g2.tobytes()
    d = y[1] - y[0]
    assert trig == (math.sin(d), math.cos(d), math.sin(y[0]), math.cos(y[0]), math.sin(y[1]))


@SETTINGS
@given(case=cases(), y=states, mode=st.sampled_from([coulomb.SLIDING, coulomb.TRANSITION]),
       fdir=st.sampled_from([-1.0, 1.0]))
def test_slip_events_are_the_events_slip_functions(case, y, mode, fdir):
    p = _params(case, mode, fdir)
    y = np.array(y)
    g, g2 = np.full(4, np.nan), np.full(4, np.nan)
    coulomb.slip_events(0.0, y, p, g)
    coulomb.events(0.0, y, p, g2)
    assert g[[0, 2]].tobytes() == g2[[0, 2]].tobytes()
    assert g[1] > 0 and g[3] > 0


def _level(y, rad, p):
    d = y[1] - y[0]
    trig = (math.sin(d), math.cos(d), math.sin(y[0]), math.cos(y[0]), math.sin(y[1]))
    return coulomb.sliding_events_certain(y, rad, p, trig)


def _certain(y, rad, p):
    return _level(y, rad, p) >= 1


def _contact_values(y, p):
    g = np.empty(4)
    coulomb.events(0.0, y, p, g)
    return g[1], g[3]


def _slip_value(y, p):
    g = np.empty(4)
    coulomb.events(0.0, y, p, g)
    return g[0]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=cases(), y=states, fdir=st.sampled_from([-1.0, 1.0]), mode=st.sampled_from([coulomb.SLIDING, coulomb.TRANSITION]),
       log_rad=st.tuples(*[st.floats(-12.0, 0.0)] * 4), seed=st.integers(0, 2**32 - 1))
def test_a_certain_box_has_no_contact_event_anywhere(case, y, fdir, mode, log_rad, seed):
    p = _params(case, mode, fdir)
    y = np.array(y)
    rad = np.concatenate([10.0 ** np.array(log_rad), [0.0]])
    level = _level(y, rad, p)
    if level == 0:
        return
    assert level == 1 or mode == coulomb.SLIDING
    rng = np.random.default_rng(seed)
    points = [y + np.concatenate([np.array(s) * rad[:4], [0.0]]) for s in itertools.product((-1.0, 1.0), repeat=4)]
    points += [y + rng.uniform(-1, 1, 5) * rad for _ in range(64)]
    for q in points:
        N, margin = _contact_values(q, p)
        assert N > 0 and margin > 0, (q, N, margin)
        if level == 2:
            assert _slip_value(q, p) > 0, q


def test_the_enclosure_is_tight_and_refuses_where_the_contact_opens():
    case = Case(**PAPER_SI, name="paper")
    p = _params(case, coulomb.SLIDING, -1.0)
    y = np.array([0.01, 0.3, 0.5, 2.0, 0.0])  # slip > 0, as sliding with friction_dir -1 has it
    N, _ = _contact_values(y, p)
    assert N > 0
    assert _level(y, np.array([1e-4, 1e-4, 1e-2, 1e-2, 0.0]), p) == 2  # a step's typical motion
    # the slip near eps1: N still certain, the slip's event not
    near = y.copy()
    near[3] = (case.eps_roll * 1.001 + case.clearance * y[2]) / case.journal_radius
    assert _slip_value(near, p) > 0 and _level(near, np.array([1e-4, 1e-4, 1e-2, 1e-2, 0.0]), p) == 1
    assert not _certain(y, np.array([1e-4, 1e-4, 1e3, 1e3, 0.0]), p)  # rates that would lift the journal
    # a state where N is below zero (spinning fast, upside down) is never certain
    up = np.array([math.pi, math.pi, 0.0, 0.0, 0.0])
    assert _contact_values(up, p)[0] < 0 and not _certain(up, np.full(5, 1e-9), p)
    # smaller boxes around a certain state stay certain
    for scale in (1e-3, 1e-6, 1e-9):
        assert _certain(y, np.full(5, scale), p)
