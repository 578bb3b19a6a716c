"""Assertions for users' own test suites: "my MJCF still realizes the Chaplygin sleigh".

:func:`assert_agrees` reads a user's model (:func:`.fullbody.user.from_mjcf`), runs its
bodies with the exact knife and drive (:func:`.fullbody.user.validate`) against the reduced
model (eq 12) at the parameters read, and raises :class:`AssertionError` naming the quantity,
its error and the tolerance where they part; with ``params`` it also checks the reading
against the parameters the model was meant to have.  With pytest installed, the fixture
``sleigh_agrees`` (registered by the package's pytest plugin) gives the same function.

Example, in a user's ``tests/test_my_sleigh.py``::

    from sleigh_mj.testing import assert_agrees

    def test_my_sleigh_realizes_the_paper():
        assert_agrees("models/my_sleigh.xml", knife_site="blade_tip",
                      mass_joint="shuttle", eps=0.15, omega=3.14159, rtol=1e-6)
"""

from __future__ import annotations

import os

from .params import SleighParams

__all__ = ["assert_agrees", "QUANTITIES"]

#: The quantities compared, and what each is (:func:`.fullbody.crossval.validate`'s keys).
QUANTITIES = {
    "p_rel_err": "the momentum p (eq 4 against eq 12)",
    "q_rel_err": "the angular momentum q",
    "F_rel_err": "the knife's reaction force F (the multiplier against eq 10a)",
    "xy_rel_err": "the path of R (the joints against eq 10)",
}


def assert_agrees(
    path: str | os.PathLike,
    *,
    knife_site: str,
    mass_joint: str,
    eps: float,
    omega: float,
    platform: str | None = None,
    p0: float = 0.0,
    q0: float = 0.0,
    periods: int = 20,
    rtol: float = 1e-6,
    params: SleighParams | None = None,
    atol: float = 1e-9,
    knife: str = "exact",
    drive: str = "exact",
    steps_per_period: int | None = None,
):
    """Assert that a user's MJCF sleigh realizes the reduced model.

    Parameters
    ----------
    path : str or PathLike
        The model file.
    knife_site, mass_joint, eps, omega, platform
        As :func:`.fullbody.user.from_mjcf`.
    p0, q0 : float, keyword-only
        The run's start, in the paper's units.
    periods : int, keyword-only
        The run's length.
    rtol : float, keyword-only
        The largest relative error of each of :data:`QUANTITIES`.
    params : SleighParams, optional, keyword-only
        The parameters the model is meant to have: each read one within ``atol``.
    atol : float, keyword-only
        The reading's tolerance, with ``params``.
    knife, drive : str, keyword-only
        As :func:`.fullbody.user.user_model`: the model's own knife (``"model"``) or
        servo (``"actuator:NAME"``) is then what ``rtol`` bounds.
    steps_per_period : int, optional, keyword-only
        As :func:`.fullbody.user.validate`.

    Returns
    -------
    Comparison
        The run's comparison (:func:`.fullbody.user.validate`), where it agrees.

    Raises
    ------
    AssertionError
        Naming the parameter or the quantity, its value or error, and the tolerance (or
        how the model's own knife failed: slid or lifted off).
    ValueError
        A model that is not the paper's sleigh (:func:`.fullbody.user.from_mjcf`).
    """
    from .fullbody import user

    u = user.from_mjcf(
        path, knife_site=knife_site, mass_joint=mass_joint, eps=eps, omega=omega, platform=platform
    )
    where = f"{os.fspath(path)} (knife site {knife_site!r}, mass joint {mass_joint!r})"
    if params is not None:
        for name, want in params.as_dict().items():
            got = getattr(u.params, name)
            if not abs(got - want) <= atol:
                raise AssertionError(
                    f"{name} reads {got!r} from {where}, not {want!r} within {atol:g}"
                )
    res = user.validate(
        u,
        p0=p0,
        q0=q0,
        periods=periods,
        knife=knife,
        drive=drive,
        steps_per_period=steps_per_period,
    )
    if knife == "model" and res.knife_verdict != "holds":
        raise AssertionError(f"the knife of {where} {res.knife_verdict}")
    for key, what in QUANTITIES.items():
        err = getattr(res, key)
        if not err <= rtol:  # NaN included
            raise AssertionError(
                f"{key} {err:.3g} > rtol {rtol:g}: {what} of {where} parts from eq 12 at "
                f"{', '.join(f'{k}={v:g}' for k, v in u.params.as_dict().items())} over "
                f"{periods} periods from p0={p0:g}, q0={q0:g}"
            )
    return res
