"""A third party's adapter, as small as one can be: the pendulum on a fixed pin (no clearance, so
no contact angle), Coulomb friction torque mu_k r |R| about the pin with |R| ~ m g, stepped by
semi-implicit Euler.  `tests/test_plugins.py` registers it through the entry-point group
``bearing_crosscheck.engines`` from a distribution that exists only for that test."""

from __future__ import annotations

import math

import numpy as np

from engines.base import Capabilities, Requires, StepEngine


class ToyPin(StepEngine):
    name = "toy-pin"
    description = "a toy: the pendulum on a fixed pin, Coulomb torque mu_k r m g, semi-implicit Euler"
    capabilities = Capabilities(static_and_kinetic_friction=False, exact_bore_geometry=False, contact="rigid",
                                two_angles=False)
    requires = Requires("numpy")  # the "engine" is numpy itself: always installed

    def versions(self) -> dict[str, str]:
        return {"numpy": np.__version__}

    def default_settings(self, case) -> dict:
        return {"dt": 1e-4}

    def _build(self, case, settings) -> tuple[float, ...]:
        self._case, self._q, self._w = case, case.q2_initial, case.q2dot_initial
        return (self._q, self._w)

    def _advance(self, samples: int, per_sample: int, dt: float, out) -> None:
        c = self._case
        inertia, moment, torque = c.pivot_inertia, c.weight * c.arm_length, c.mu_kinetic * c.journal_radius * c.weight
        q, w = self._q, self._w
        for _ in range(samples):
            for _ in range(per_sample):
                drive = -moment * math.sin(q)
                if w != 0.0 or abs(drive) > torque:  # sliding, or breaking away from rest
                    w_new = w + dt * (drive - math.copysign(torque, w if w != 0.0 else drive)) / inertia
                    w = 0.0 if w != 0.0 and w_new * w < 0.0 else w_new  # friction stops it, never reverses it
                q += dt * w
            out.extend((q, w))
        self._q, self._w = q, w

    def _outputs(self, records: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
        c = self._case
        q, w = records[:, 0], records[:, 1]
        nan = np.full(q.size, np.nan)
        return nan, q, nan, w, np.full(q.size, c.weight), c.journal_radius * w, w == 0.0, np.ones(q.size)
