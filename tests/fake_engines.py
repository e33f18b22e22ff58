"""Adapters that misbehave on purpose (raise, return NaN, hang, crash, or need a package that is not
installed), registered for one test at a time by the `register_engines` fixture (tests/conftest.py)."""

import os
import time

import numpy as np

from analytic.trajectory import Trajectory, uniform_grid
from engines.base import Capabilities, Requires


class _Fake:
    description = "fake engine for the report tests"
    capabilities = Capabilities(False, True, "rigid")
    requires = Requires("numpy")

    def versions(self):
        return {"fake": "0"}

    def default_settings(self, case):
        return {"dt": 1e-4}

    def aligned_case(self, case):
        return case

    def alignment_notes(self, case):
        return ["a fake engine"]


class Exploding(_Fake):
    name = "fake-exploding"

    def simulate(self, case, t_end=15.0, sample_dt=1e-4, progress=None, **kw):
        raise RuntimeError("boom at t = 0.1 s")


class NotANumber(_Fake):
    name = "fake-nan"

    def simulate(self, case, t_end=15.0, sample_dt=1e-4, progress=None, **kw):
        t = uniform_grid(t_end, sample_dt)
        q = np.where(t < t_end / 2, 0.1, np.nan)
        return Trajectory(t=t, q1=q, q2=q, q1dot=q, q2dot=q, normal_force=q, slip=q,
                          phase=np.full(t.size, "sliding"), meta={"model": self.name, "status": 0})


class Sleeper(_Fake):
    name = "fake-sleeper"

    def simulate(self, case, t_end=15.0, sample_dt=1e-4, progress=None, **kw):
        while True:
            time.sleep(0.02)
            if progress is not None:
                progress(0.0, t_end)


class Crash(_Fake):
    name = "fake-crash"

    def simulate(self, case, t_end=15.0, sample_dt=1e-4, progress=None, **kw):
        os._exit(3)


class Missing(_Fake):
    """An engine whose package is not installed: unavailable, with its install hint."""

    name = "fake-missing"
    requires = Requires("bc-no-such-package", install="pip install bc-no-such-package")


class OneCoefficient(_Fake):
    """An ideal rigid contact with one friction coefficient: the exact model itself on its aligned case
    (mu_s = mu_k), with eps1 = eps2 = 0 (a rigid contact has no creep band).  It passes against its aligned
    reference by construction and still cannot hold a load that needs mu_k < |F|/N < mu_s."""

    name = "fake-one-coefficient"
    capabilities = Capabilities(False, True, "rigid")

    def aligned_case(self, case):
        return case.with_values(mu_static=case.mu_kinetic)

    def simulate(self, case, t_end=15.0, sample_dt=1e-4, progress=None, **kw):
        from analytic.runners import coulomb

        tr = coulomb.simulate(self.aligned_case(case), t_end=t_end, sample_dt=sample_dt, eps_limit=True)
        return tr.with_meta(model=self.name)


FAILING = {"fake-exploding": "tests.fake_engines:Exploding", "fake-nan": "tests.fake_engines:NotANumber",
           "fake-sleeper": "tests.fake_engines:Sleeper", "fake-crash": "tests.fake_engines:Crash"}
MISSING = {"fake-missing": "tests.fake_engines:Missing"}
ONE_COEFFICIENT = {"fake-one-coefficient": "tests.fake_engines:OneCoefficient"}
