"""The columns of a study's table: their SI units, their labels, which are design variables."""

from __future__ import annotations

import pandas as pd

from .design import BALANCE, FLOAT_FIELDS
from .metrics import METRICS

_VARIABLE_UNITS = {"k": "1", "g": "m/s²"}


def unit(column: str) -> str:
    """The SI unit of a column of the table (metrics, design variables), "" for the others."""
    if column in METRICS:
        return METRICS[column][0]
    if column in _VARIABLE_UNITS:
        return _VARIABLE_UNITS[column]
    if column in FLOAT_FIELDS:
        return "m" if column.startswith(("l_", "R_")) else "kg·m²" if column.startswith("I_") else "kg"
    return ""


def label(column: str) -> str:
    """``column [unit]``."""
    return f"{column} [{unit(column)}]" if unit(column) else column


def variables(table: pd.DataFrame) -> list[str]:
    """The design-variable columns of a study's table."""
    return [c for c in table.columns if c in FLOAT_FIELDS or c == BALANCE]
