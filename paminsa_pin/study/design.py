"""What a design is: overrides of a base parameter set, an optional balancing option, and its id.

A design is a plain dict ``{field: value, ..., "balance": option}``: any float field of
:class:`~paminsa_pin.parameters.PaminsaParameters` (the derived lengths ``l_B7 = l_B4/k`` and
``l_B8 = l_B3`` stay derived) and, optionally, ``"balance"`` — ``"none"``, ``"joint7"``,
``"B3:<d>"`` or ``"B8:<d>"`` (d in m, > 0), the counterweights :func:`paminsa_pin.balance` adds
before the design is evaluated. Without ``"balance"`` the base's counterweights are kept.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any

from ..balancing import balance
from ..exceptions import PaminsaError, ParameterError
from ..parameters import COUNTERWEIGHT_LOCATIONS, DERIVED, INERTIAS, LENGTHS, MASSES, PaminsaParameters

#: the fields of PaminsaParameters a design may override (all floats)
FLOAT_FIELDS = ("k", *LENGTHS, *MASSES, *INERTIAS, "g")
BALANCE = "balance"


def check_variable(name: str) -> None:
    """Raise :class:`ParameterError` unless ``name`` can be a design variable."""
    if name in DERIVED:
        rule = "l_B4/k" if name == "l_B7" else "l_B3"
        raise ParameterError(f"{name} is derived ({name} = {rule}, the parallelogram 8-9-4-7): "
                             f"it cannot be a design variable; vary {'l_B4 or k' if name == 'l_B7' else 'l_B3'}")
    if name == "counterweights":
        raise ParameterError("counterweights are not a design variable: use the 'balance' option")
    if name != BALANCE and name not in FLOAT_FIELDS:
        raise ParameterError(f"unknown design variable {name!r}; allowed: 'balance' and the float fields "
                             f"of PaminsaParameters {list(FLOAT_FIELDS)}")


def parse_balance(option: Any) -> tuple[str, float | None]:
    """``"none"`` / ``"joint7"`` / ``"B3:<d>"`` / ``"B8:<d>"`` → (location, d in m or None).

    Raises :class:`ParameterError` for anything else (a d that is not a finite number > 0 m).
    """
    if option in ("none", "joint7"):
        return option, None
    text = option if isinstance(option, str) else ""
    location, _, value = text.partition(":")
    if location in COUNTERWEIGHT_LOCATIONS and location != "joint7":
        try:
            d = float(value)
        except ValueError:
            d = math.nan
        if math.isfinite(d) and d > 0:
            return location, d
        raise ParameterError(f"balance option {option!r}: '{location}:<d>' needs a distance d > 0 m, "
                             f"got {value!r}")
    raise ParameterError(f"balance option must be 'none', 'joint7', 'B3:<d>' or 'B8:<d>' (d in m), "
                         f"got {option!r}")


def check_design(design: Any) -> None:
    """Raise before anything is evaluated if ``design`` is not a design (see the module doc).

    Values are only checked to be numbers here; their admissibility (k > 1, positive lengths)
    is the parameter set's and gives an ``"invalid"`` row.
    """
    if not isinstance(design, dict):
        raise ParameterError(f"a design is a dict of parameter overrides, got {type(design).__name__}")
    for name, value in design.items():
        check_variable(name)
        if name == BALANCE:
            parse_balance(value)
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"design variable {name} must be a number, got {value!r}")


def parameters(design: dict, base: PaminsaParameters) -> PaminsaParameters:
    """The base with the design's float overrides (counterweights dropped if it is balanced).

    Raises :class:`ParameterError` where the overrides give an invalid set (the ``"invalid"`` rows).
    """
    overrides: dict[str, Any] = {name: float(value) for name, value in design.items() if name != BALANCE}
    if BALANCE in design:
        overrides["counterweights"] = (None, None, None)
    return base.replace(**overrides)


def balanced(design: dict, params: PaminsaParameters) -> PaminsaParameters:
    """``params`` with the counterweights of the design's balancing option (unchanged without one)."""
    if BALANCE not in design:
        return params
    location, d = parse_balance(design[BALANCE])
    return params if location == "none" else balance(params, location, d)


def resolve(design: dict, base: PaminsaParameters) -> PaminsaParameters:
    """The parameter set a design stands for (overrides, then balancing)."""
    return balanced(design, parameters(design, base))


def design_id(design: dict, base: PaminsaParameters) -> str:
    """A stable id: the first 16 hex digits of the SHA-256 of the resolved parameters' TOML text.

    A design whose parameters cannot be resolved (invalid values, a balancing refused) is
    hashed from the base's TOML text and the design's canonical JSON instead.
    """
    try:
        text = resolve(design, base).to_toml_string()
    except PaminsaError:  # an invalid or unbalanceable design: its row says why, its id must exist
        canonical = {k: (v if k == BALANCE else float(v)) for k, v in design.items()}
        text = "unresolved design\n" + base.to_toml_string() + json.dumps(canonical, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def base_value(name: str, base: PaminsaParameters) -> Any:
    """The value a design without ``name`` takes: the base's field; for ``"balance"``, ``"none"``
    if the base has no counterweights, else ``"base"`` (the base's own counterweights)."""
    if name == BALANCE:
        return "none" if all(c is None for c in base.counterweights) else "base"
    return float(getattr(base, name))
