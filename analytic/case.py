"""The problem's parameters: one frozen `Case` in SI units.

A `Case` holds plain floats in one consistent unit system (SI: m, kg, s, N, rad),
so that no model or engine ever handles units in an inner loop.  Case files with
units are read by :func:`comparisons.load_case`, which converts once at the
boundary and then builds a `Case`; this module only checks physical consistency.

>>> case = Case(**{**PAPER_SI, "name": "demo"})
>>> round(case.clearance * 1000, 4)   # 0.002 in, in mm
0.0508
>>> list(MEANINGS) == list(DIMENSIONS)   # every case key has its one-line meaning
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from types import MappingProxyType
from typing import Any, Mapping

from .errors import CaseError

UNIT_SYSTEM = "SI (m, kg, s, N, rad)"

#: Physical dimension of every case key, as a pint dimensionality string.
#: The SI unit each value is stored in is given alongside.
DIMENSIONS: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "journal_radius": ("[length]", "m"),
        "bearing_radius": ("[length]", "m"),
        "arm_length": ("[length]", "m"),
        "weight": ("[force]", "N"),
        "gravity": ("[acceleration]", "m/s**2"),
        "centroidal_inertia": ("[mass]*[length]**2", "kg*m**2"),
        "mu_kinetic": ("", "1"),
        "mu_static": ("", "1"),
        "eps_roll": ("[velocity]", "m/s"),
        "eps_slip": ("[velocity]", "m/s"),
        "dahl_stiffness": ("[force]*[length]", "N*m/rad"),
        "dahl_saturation_torque": ("[force]*[length]", "N*m"),
        "viscous_coefficient": ("[force]*[length]*[time]", "N*m*s/rad"),
        "viscous_exponent": ("", "1"),
        "bearing_width": ("[length]", "m"),
        "lubricant_viscosity": ("[pressure]*[time]", "Pa*s"),
        "q1_initial": ("", "rad"),
        "q2_initial": ("", "rad"),
        "q1dot_initial": ("1/[time]", "rad/s"),
        "q2dot_initial": ("1/[time]", "rad/s"),
    }
)

#: What every case key means, one line each, in the paper's symbols (Fig. 1; analytic/EQUATIONS.md).
#: Same keys as `DIMENSIONS`; the documentation's table of case keys is generated from both.
MEANINGS: Mapping[str, str] = MappingProxyType(
    {
        "journal_radius": "r, the radius of the journal (the pendulum's shaft)",
        "bearing_radius": "R, the radius of the bearing's bore; R - r is the radial clearance (R > r)",
        "arm_length": "L, from the journal centre O' to the pendulum's mass centre B* (0: a balanced rotor)",
        "weight": "m g, the pendulum's weight (its mass is weight / gravity)",
        "gravity": "g, the acceleration of gravity",
        "centroidal_inertia": "J, the pendulum's moment of inertia about its mass centre B*",
        "mu_kinetic": "mu_k, the kinetic (sliding) friction coefficient (Eqs. 1-4 and 9)",
        "mu_static": "mu_s, the static friction coefficient of the rolling test (Eqs. 7-8; mu_s >= mu_k)",
        "eps_roll": "eps1 of Eq. 5: the slip speed |(R - r) q1' + r q2'| below which sliding ends and rolling may start",
        "eps_slip": "eps2 of Eq. 10: the slip speed that ends the stick-to-slip transition (eps2 > eps1)",
        "dahl_stiffness": "gamma of Dahl's law (Eq. 12): the friction torque's slope against q at zero torque",
        "dahl_saturation_torque": "tau_s of Dahl's law (Eq. 12): the friction torque it approaches",
        "viscous_coefficient": "c of the linear viscous model (Eq. 17): friction torque c q'",
        "viscous_exponent": "k of the power law (Eq. 15), 0 < k <= 1 (the paper: 0.7 < k < 1)",
        "bearing_width": "w of Eq. 15, the bearing's width (not given in the paper)",
        "lubricant_viscosity": "eta of Eq. 15, the lubricant's dynamic viscosity",
        "q1_initial": "q1 at t = 0: the direction of the contact point from the bearing centre, from the downward vertical",
        "q2_initial": "q2 at t = 0: the pendulum's angle (O' to B*) from the downward vertical",
        "q1dot_initial": "q1' at t = 0, the contact point's angular speed",
        "q2dot_initial": "q2' at t = 0, the pendulum's angular speed",
    }
)

_IN = 0.0254
_LBF = 4.4482216152605
#: The paper's parameters (Banerjee & Kane, text below Eq. 10 and with Eqs. 12, 14, 17) in SI.
#: The lubricant (eq 15) is this project's choice; see analytic/EQUATIONS.md.
PAPER_SI: Mapping[str, float] = MappingProxyType(
    {
        "journal_radius": 1.0 * _IN,
        "bearing_radius": 1.002 * _IN,
        "arm_length": 20.0 * _IN,
        "weight": 10.0 * _LBF,
        "gravity": 9.80665,
        "centroidal_inertia": 1.0 * _LBF * _IN,
        "mu_kinetic": 0.13,
        "mu_static": 0.15,
        "eps_roll": 0.005 * _IN,
        "eps_slip": 0.025 * _IN,
        "dahl_stiffness": 1e5 * _LBF * _IN,
        "dahl_saturation_torque": 0.8 * _LBF * _IN,
        "viscous_coefficient": 0.5 * _LBF * _IN,
        "viscous_exponent": 0.85,
        "bearing_width": 1.0 * _IN,
        "lubricant_viscosity": 0.5 * 0.002 / (1.002 * 2.0) * _LBF / _IN**2,  # c (R-r) / (R w d r)
        "q1_initial": 0.0,
        "q2_initial": math.radians(45.0),
        "q1dot_initial": 0.0,
        "q2dot_initial": 0.0,
    }
)

_POSITIVE = (
    "journal_radius",
    "bearing_radius",
    "weight",
    "gravity",
    "centroidal_inertia",
    "dahl_stiffness",
    "dahl_saturation_torque",
    "bearing_width",
    "lubricant_viscosity",
)
#: arm_length may be zero: a balanced rotor (the mass centre on the journal axis, the spin-down case)
_NON_NEGATIVE = ("arm_length", "mu_kinetic", "mu_static", "eps_roll", "eps_slip", "viscous_coefficient")


@dataclass(frozen=True)
class Case:
    """One scenario of the journal-bearing pendulum, every value in SI units.

    Field names are the case keys of the case files (see `DIMENSIONS`).
    `engines` holds per-engine numerical settings (``{"pymunk-ring": {"segments": 720}}``),
    already converted to SI floats where they carried units.
    """

    journal_radius: float
    bearing_radius: float
    arm_length: float
    weight: float
    gravity: float
    centroidal_inertia: float
    mu_kinetic: float
    mu_static: float
    eps_roll: float
    eps_slip: float
    dahl_stiffness: float
    dahl_saturation_torque: float
    viscous_coefficient: float
    viscous_exponent: float
    bearing_width: float
    lubricant_viscosity: float
    q1_initial: float
    q2_initial: float
    q1dot_initial: float
    q2dot_initial: float
    name: str = "unnamed"
    source: str = ""
    engines: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in DIMENSIONS:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise CaseError(key, f"expected a number, got {value!r}")
            if not math.isfinite(value):
                raise CaseError(key, f"must be finite, got {value}")
            object.__setattr__(self, key, float(value))
        for key in _POSITIVE:
            if getattr(self, key) <= 0:
                raise CaseError(key, f"must be positive, got {getattr(self, key):g} {DIMENSIONS[key][1]}")
        for key in _NON_NEGATIVE:
            if getattr(self, key) < 0:
                raise CaseError(key, f"must not be negative, got {getattr(self, key):g}")
        if self.bearing_radius <= self.journal_radius:
            raise CaseError(
                "bearing_radius",
                f"{self.bearing_radius:g} m must exceed journal_radius {self.journal_radius:g} m",
            )
        if self.mu_static < self.mu_kinetic:
            raise CaseError("mu_static", f"{self.mu_static:g} must be >= mu_kinetic {self.mu_kinetic:g}")
        if self.eps_slip <= self.eps_roll:
            raise CaseError("eps_slip", f"{self.eps_slip:g} m/s must exceed eps_roll {self.eps_roll:g} m/s")
        if not 0 < self.viscous_exponent <= 1:
            raise CaseError("viscous_exponent", f"must lie in (0, 1] (eq 15: 0.7 < k < 1), got {self.viscous_exponent:g}")
        object.__setattr__(
            self, "engines", MappingProxyType({k: MappingProxyType(dict(v)) for k, v in dict(self.engines).items()})
        )

    # Derived quantities -------------------------------------------------------------
    @property
    def mass(self) -> float:
        """m = weight / gravity, kg."""
        return self.weight / self.gravity

    @property
    def clearance(self) -> float:
        """Radial clearance R - r, m."""
        return self.bearing_radius - self.journal_radius

    @property
    def pivot_inertia(self) -> float:
        """m L^2 + J, the one-angle models' inertia about the journal centre (eq 11), kg m^2."""
        return self.mass * self.arm_length**2 + self.centroidal_inertia

    def with_values(self, **values: Any) -> "Case":
        """A copy with some SI values replaced (validated again)."""
        unknown = set(values) - {f.name for f in fields(self)}
        if unknown:
            key = sorted(unknown)[0]
            raise CaseError(key, "unknown case key")
        return replace(self, **values)

    def changes_to(self, other: "Case") -> dict[str, tuple[float, float]]:
        """The physical values `other` changes: {key: (this case's value, other's)}."""
        a, b = self.physical(), other.physical()
        return {k: (a[k], b[k]) for k in a if a[k] != b[k]}

    def physical(self) -> dict[str, float]:
        """The physical values only (no name, source or engine settings), in SI."""
        return {key: getattr(self, key) for key in DIMENSIONS}

    def to_dict(self) -> dict[str, Any]:
        """Everything, as plain JSON-ready types."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["engines"] = {k: dict(v) for k, v in self.engines.items()}
        d["unit_system"] = UNIT_SYSTEM
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Case":
        """Inverse of `to_dict`."""
        data = {k: v for k, v in data.items() if k != "unit_system"}
        return cls(**data)

    def __reduce__(self):
        """Pickled as its dict (its read-only mappings are not picklable themselves)."""
        return (Case.from_dict, (self.to_dict(),))
