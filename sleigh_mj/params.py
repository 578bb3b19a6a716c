"""Parameters of the sleigh: the single source of truth.

Implements the dimensionless parameter set of Section 1 of the paper
(``m = m0 + mp = 1``, ``Omega = 1``) and the derived constants of eqs 7-8:
``D = a - mu*a + mu*s`` and ``J = I0 + a**2 + mu*(s**2 - a**2)``, together with
named presets for every parameter set in the paper's figure captions.
"""

from __future__ import annotations

import dataclasses
import math

from .errors import ArgumentError

__all__ = [
    "SleighParams",
    "PRESETS",
    "PRESET_ALIASES",
    "PRESET_NOTES",
    "preset",
    "PARAM_NAMES",
    "PARAM_RANGES",
    "PARAM_SYMBOLS",
    "PARAM_LIMITS",
    "MUJOCO_LIMITS",
    "range_text",
    "in_range",
]

#: The seven parameters, in the paper's order (Section 1).
PARAM_NAMES = ("mu", "I0", "a", "s", "eps", "nu1", "nu3")

#: The paper's symbol of each parameter, for axis labels (matplotlib mathtext).
PARAM_SYMBOLS = {
    "mu": r"$\mu$",
    "I0": r"$I_0$",
    "a": r"$a$",
    "s": r"$s$",
    "eps": r"$\varepsilon$",
    "nu1": r"$\nu_1$",
    "nu3": r"$\nu_3$",
}

#: Range of each parameter in which the model is computable: ``(low, high, low_open,
#: high_open)``.  Lengths (``a, s, eps``) and the inertia ``I0`` are kept within 1e6 of the
#: paper's units (the figures use values of order 1), so ``J``, ``J**2`` and ``D**3`` stay
#: far from overflow; ``I0 >= 1e-6`` keeps ``J`` (``>= I0``) away from underflow; frictions
#: within 1e6 (stiffness beyond what the step policy allows is refused by
#: :func:`sleigh_mj.reduced.kernels.steps_for`).  The README's table is this one.
PARAM_LIMITS = {
    "mu": (0.0, 1.0, True, True),
    "I0": (1e-6, 1e6, False, False),
    "a": (-1e6, 1e6, False, False),
    "s": (-1e6, 1e6, False, False),
    "eps": (0.0, 1e6, False, False),
    "nu1": (0.0, 1e6, False, False),
    "nu3": (0.0, 1e6, False, False),
}


def range_text(name: str, limits=None) -> str:
    """The allowed range of a parameter as text, e.g. ``"1e-06 <= I0 <= 1e+06"``.

    Parameters
    ----------
    name : str
        A key of ``limits``.
    limits : dict, optional
        ``{name: (low, high, low_open, high_open)}``; default :data:`PARAM_LIMITS`.

    Returns
    -------
    str
    """
    lo, hi, lo_open, hi_open = (limits or PARAM_LIMITS)[name]
    return f"{lo:g} {'<' if lo_open else '<='} {name} {'<' if hi_open else '<='} {hi:g}"


def in_range(name: str, v: float, limits=None) -> bool:
    """Whether ``v`` is finite and inside the range of ``name`` (:data:`PARAM_LIMITS`).

    Parameters
    ----------
    name : str
        A key of ``limits``.
    v : float
    limits : dict, optional
        As :func:`range_text`; default :data:`PARAM_LIMITS`.

    Returns
    -------
    bool
    """
    lo, hi, lo_open, hi_open = (limits or PARAM_LIMITS)[name]
    return (
        math.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    )


#: Narrower ranges for the MuJoCo full body (``SleighModel``): its compiler needs every
#: moving body's mass above ``mjMINVAL``, and the particle body carries a rotational
#: inertia of 1e-6, which ``I0`` must exceed.
MUJOCO_LIMITS = {
    "mu": (1e-6, 1.0 - 1e-6, False, False),
    "I0": (2e-6, 1e6, True, False),
}

#: Allowed range of each parameter, as text used in every error message.
PARAM_RANGES = {name: range_text(name) for name in PARAM_NAMES}


def _check(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ArgumentError(
            name, f"{{arg}} must be a number ({PARAM_RANGES[name]}), got {value!r}"
        ) from None
    if not in_range(name, v):
        raise ArgumentError(name, f"{{arg}} must satisfy {PARAM_RANGES[name]}, got {value!r}")
    return v


@dataclasses.dataclass(frozen=True)
class SleighParams:
    """Dimensionless parameters of the Chaplygin sleigh with an oscillating mass.

    Parameters
    ----------
    mu : float
        ``mp/m``, share of the oscillating mass, ``0 < mu < 1``.
    I0 : float
        ``J0/m``, platform moment of inertia about its own centre of mass, ``1e-6..1e6``.
    a : float
        Distance from the knife point R to the platform's centre of mass C along xi.
    s : float
        The xi coordinate of the line along which the mass oscillates.
    eps : float
        Oscillation amplitude, ``eta_p = eps*sin(tau)``, ``>= 0``.
    nu1 : float
        Translational viscous friction ``c1/m``, ``>= 0``.
    nu3 : float
        Rotational viscous friction ``c3/m``, ``>= 0``.

    Raises
    ------
    ArgumentError
        If a value is not finite or out of its range (:data:`PARAM_LIMITS`: lengths
        and ``I0`` within 1e6, frictions in ``0..1e6``); the message names the
        parameter and the allowed range (a ``ValueError``).
    """

    mu: float = 0.2
    I0: float = 1.0
    a: float = 1.0
    s: float = 3.0
    eps: float = 0.3
    nu1: float = 0.001
    nu3: float = 0.0

    def __post_init__(self) -> None:
        for name in PARAM_NAMES:
            object.__setattr__(self, name, _check(name, getattr(self, name)))

    @property
    def D(self) -> float:
        """``D = a - mu*a + mu*s`` (eq 7): xi of the centre of mass of the whole system."""
        return self.a - self.mu * self.a + self.mu * self.s

    @property
    def J(self) -> float:
        """``J = I0 + a**2 + mu*(s**2 - a**2)`` (eq 8): inertia about R with ``eta_p = 0``."""
        return self.I0 + self.a**2 + self.mu * (self.s**2 - self.a**2)

    def replace(self, **changes: float) -> SleighParams:
        """Return a copy with some parameters changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, float]:
        """The seven parameters as a plain ``dict`` (JSON-ready)."""
        return {name: getattr(self, name) for name in PARAM_NAMES}

    def as_tuple(self) -> tuple[float, ...]:
        """The seven parameters in the order of :data:`PARAM_NAMES`."""
        return tuple(getattr(self, name) for name in PARAM_NAMES)


_FIG2 = dict(I0=1.0, a=1.0, eps=0.3, nu1=0.001, nu3=0.0)
_PARAMETRIC = dict(I0=0.15, a=0.0, mu=0.85, nu1=0.35, nu3=0.1, eps=1.0)
_FIG8 = dict(I0=0.15, nu3=0.1, eps=1.0, a=0.0, s=0.1, nu1=0.35)
_FRICTIONLESS = dict(eps=1.0, a=0.5, I0=0.05, nu3=0.0)

PRESETS: dict[str, SleighParams] = {}
PRESET_NOTES: dict[str, str] = {}


def _add(name: str, note: str, **values: float) -> None:
    PRESETS[name] = SleighParams(**values)
    PRESET_NOTES[name] = note


_add(
    "fig2",
    "Fig 2: acceleration stabilised by friction. The caption leaves s, mu open: "
    "chosen s=3, mu=0.2 (conditions 19 hold: D=1.4, s(Ds-J)=1.8).",
    mu=0.2,
    s=3.0,
    **_FIG2,
)
_add(
    "fig3",
    "Fig 3: (s, mu) chart of acceleration regions; the point is the Fig 2 choice "
    "s=3, mu=0.2, the chart axes are s and mu.",
    mu=0.2,
    s=3.0,
    **_FIG2,
)
_add(
    "fig4",
    "Fig 4: parametric instability on (nu1, mu) with J=0.15, eps=1. Chosen a=0, s=0 "
    "(so D=0 and J=I0=0.15), mu=0.85, nu1=0.35, nu3=0.1 (one of the caption's nu3 levels).",
    s=0.0,
    **_PARAMETRIC,
)
_add(
    "fig5a",
    "Fig 5a: unbounded parametric acceleration, s=0 (mass on the line through the centre of mass).",
    s=0.0,
    **_PARAMETRIC,
)
_add(
    "fig5b",
    "Fig 5b: bounded acceleration to a chaotic attractor. The caption gives s only "
    "in the missing figure: chosen s=0.0011, the value of Fig 6b.",
    s=0.0011,
    **_PARAMETRIC,
)
_add(
    "fig5c",
    "Fig 5c: bounded acceleration to a chaotic attractor, larger offset. The caption "
    "gives s only in the missing figure: chosen s=0.01.",
    s=0.01,
    **_PARAMETRIC,
)
_add("fig6a", "Fig 6a: unbounded reaction force at s=0.", s=0.0, **_PARAMETRIC)
_add("fig6b", "Fig 6b: bounded reaction force at s=0.0011.", s=0.0011, **_PARAMETRIC)
_add(
    "fig8",
    "Fig 8: charts on (mu, nu1); the point is the midline nu1=0.35 at mu=0.85.",
    mu=0.85,
    **_FIG8,
)
_add("fig9", "Fig 9: orbit diagram over mu along nu1=0.35; base mu=0.8.", mu=0.8, **_FIG8)
for _letter, _mu in zip("abcdefghi", (0.75, 0.78, 0.81, 0.816, 0.825, 0.83, 0.89, 0.9, 0.92)):
    _add(
        f"fig10{_letter}",
        f"Fig 10{_letter}: attractor at mu={_mu}, nu1=0.35 (Fig 9's midline).",
        mu=_mu,
        **_FIG8,
    )
_add(
    "knife8",
    "The knife verdicts' friction test point, on the Fig 8 chart near Fig 10g: mu=0.93, "
    "nu1=0.30 (called robust8 until 2026-12-24, which is still accepted). Chaotic itself; "
    "not robust at the 1 % level: `sleigh-mj robust` finds 4 of "
    "300 samples of its +-1 % neighbourhood not chaotic (1.3 %, 95 % upper bound 3.0 %; "
    "periodic windows of period 18, 21 and 342), where Fig 10g has 19 (6.3 %).",
    mu=0.93,
    **{**_FIG8, "nu1": 0.30},
)
_add(
    "fig11a",
    "Fig 11a: frictionless, fat attractor, mu=0.25, s=0.25 (from p=5, q=0).",
    mu=0.25,
    s=0.25,
    nu1=0.0,
    **_FRICTIONLESS,
)
_add(
    "fig11b",
    "Fig 11b: frictionless, fat attractor, mu=0.25, s=0.75 (from p=5, q=0).",
    mu=0.25,
    s=0.75,
    nu1=0.0,
    **_FRICTIONLESS,
)
_add(
    "fig11c",
    "Fig 11c: frictionless, thin attractor, mu=0.75, s=0.25 (from p=5, q=0).",
    mu=0.75,
    s=0.25,
    nu1=0.0,
    **_FRICTIONLESS,
)
for _letter, _nu1 in zip("abc", (0.0, 0.05, 0.1)):
    _add(
        f"fig12{_letter}",
        f"Fig 12{_letter}: Lyapunov chart on (mu, s) with nu1={_nu1}; the "
        "caption leaves the point open: chosen mu=0.6, s=0.2 (Fig 13's point).",
        mu=0.6,
        s=0.2,
        nu1=_nu1,
        **_FRICTIONLESS,
    )
    _add(
        f"fig13{_letter}",
        f"Fig 13{_letter}: attractor at mu=0.6, s=0.2, nu1={_nu1}.",
        mu=0.6,
        s=0.2,
        nu1=_nu1,
        **_FRICTIONLESS,
    )


#: Old names of presets, still accepted by :func:`preset` (not listed): ``robust8`` was
#: named for a robustness that ``sleigh-mj robust`` does not find at the 1 % level.
PRESET_ALIASES = {"robust8": "knife8"}


def preset(name: str) -> SleighParams:
    """Return the named preset (an old name of :data:`PRESET_ALIASES` too).

    Parameters
    ----------
    name : str
        A key of :data:`PRESETS` or of :data:`PRESET_ALIASES`.

    Returns
    -------
    SleighParams

    Raises
    ------
    ArgumentError
        If ``name`` is not a preset (a ``ValueError`` naming ``name``); the message lists
        the allowed names.
    """
    try:
        return PRESETS[PRESET_ALIASES.get(name, name)]
    except KeyError:
        raise ArgumentError(
            "name", f"{{arg}} must be one of {', '.join(PRESETS)}; got {name!r}"
        ) from None
