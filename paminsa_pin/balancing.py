"""Static balancing by mass redistribution (the paper's eqs. (7)–(8), docs/balancing.md).

The legs load M1–M3 only through the heights z9_k, with the coefficient M_p2 (Appendix 2);
Q1 = Q2 = Q3 = 0 for every pose ⇔ M_p2 = 0. A counterweight on each leg — at joint 7, or on
B3 extended beyond 7, or on B8 extended beyond 8 — adds g·m·b to M_p2 (b < 0), so it cancels a
positive M_p2 with m = −M_p2 / (g b).
"""

from __future__ import annotations

from .exceptions import ParameterError
from .paper.coefficients import balancing_mass, base_coefficients
from .parameters import COUNTERWEIGHT_LOCATIONS as OPTIONS
from .parameters import Counterweight, PaminsaParameters


def balance(params: PaminsaParameters, option: str = "joint7", d: float | None = None) -> PaminsaParameters:
    """A copy of ``params`` with one counterweight per leg that makes M_p2 = 0.

    Parameters
    ----------
    params : PaminsaParameters
        The machine to balance; existing counterweights are replaced.
    option : {"joint7", "B3", "B8"}
        A point mass at joint 7; a mass on B3 extended beyond joint 7 by ``d``; a mass on B8
        extended beyond joint 8 by ``d``.
    d : float, optional
        Distance beyond the joint, m (> 0; required for "B3" and "B8", not allowed for "joint7").

    Returns
    -------
    PaminsaParameters
        With ``counterweights`` set; ``counterweights[0].mass`` is the mass added per leg (kg)
        and ``counterweight_mass`` the total.

    Raises
    ------
    ParameterError
        For an unknown option, a bad d, or a machine that a counterweight cannot balance
        (M_p2 ≤ 0: these counterweights can only lower M_p2).
    """
    if option not in OPTIONS:
        raise ParameterError(f"balancing option must be one of {OPTIONS}, got {option!r}")
    if option == "joint7":
        if d not in (None, 0, 0.0):
            raise ParameterError(f"option 'joint7' puts the mass at the joint: d must not be given (got {d})")
        d = 0.0
    elif d is None or not d > 0:
        raise ParameterError(f"option {option!r} needs a distance d > 0 m beyond the joint, got {d}")
    base = params.replace(counterweights=(None, None, None))
    mp2 = base_coefficients(base)["M_p2"]
    if not mp2 > 0:
        raise ParameterError(
            f"cannot balance with option {option!r}: M_p2 = {mp2:.6g} N ≤ 0, and a counterweight "
            f"beyond joint {'8' if option == 'B8' else '7'} can only lower M_p2"
        )
    mass = balancing_mass(base, option, d)
    cw = Counterweight(option, mass, d)  # type: ignore[arg-type]
    return base.replace(counterweights=(cw, cw, cw))
