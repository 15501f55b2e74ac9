"""The command line's argument types: every value checked while the arguments are read.

Used by :mod:`paminsa_pin.cli` and the subcommands of other modules (``study``): a bad value is
an ``argparse.ArgumentTypeError`` (usage error, exit status 2) before any work starts.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

_UNITS = {
    "length": {"": 1.0, "m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "angle": {"": 1.0, "rad": 1.0, "deg": math.pi / 180, "°": math.pi / 180},
}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-z°]*)\s*$")


class UsageError(Exception):
    """A command-line usage error (exit status 2)."""


def parse_quantity(text: str, kind: str) -> float:
    """A number with an optional unit: lengths m/cm/mm, angles rad/deg/°; returns SI (m, rad).

    A bare angle (no unit) is read in radians and refused above 2π in magnitude (``60`` is
    almost surely meant as ``60deg``); ``60rad`` is accepted as written.
    """
    match = _QUANTITY.match(text)
    if not match or match.group(2) not in _UNITS[kind]:
        units = ", ".join(u for u in _UNITS[kind] if u)
        article = "an" if kind[0] in "aeiou" else "a"
        raise UsageError(f"cannot read {text.strip()!r} as {article} {kind} "
                         f"(a number, optionally with {units})")
    number, unit = match.group(1), match.group(2)
    value = float(number) * _UNITS[kind][unit]
    if not math.isfinite(value):
        raise UsageError(f"{text.strip()!r} is not a finite {kind}")
    if kind == "angle" and not unit and abs(value) > 2 * math.pi:
        raise UsageError(f"bare angle {number} would be {number} rad, more than 2π: write {number}deg for "
                         f"degrees, or {number}rad if radians are meant")
    return value


def parse_pose(values: list[str]) -> np.ndarray:
    """``x y theta z`` (m, m, rad, m; units accepted where written: 60deg, -300mm)."""
    import numpy as np  # here, not at the top: building the parser loads no numpy

    if len(values) != 4:
        raise UsageError(f"a pose is 4 values 'x y theta z', got {len(values)}")
    kinds = ("length", "length", "angle", "length")
    return np.array([parse_quantity(v, k) for v, k in zip(values, kinds)])


# ---------------------------------------------------------------------------------- argument types
# (for every subcommand, the coming ones included: each checks its value while the arguments are
# parsed, so that a bad one is a usage error before any work)
def _number_type(unit: str, test, condition: str):
    def check(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and test(value)):
            raise argparse.ArgumentTypeError(f"must be a {condition} ({unit}), got {text.strip()!r}")
        return value
    return check


def positive(unit: str):
    """Argument type: a finite number > 0 in ``unit`` (named in the message)."""
    return _number_type(unit, lambda v: v > 0, "number > 0")


def nonnegative(unit: str):
    """Argument type: a finite number ≥ 0 in ``unit``."""
    return _number_type(unit, lambda v: v >= 0, "number ≥ 0")


def finite(unit: str):
    """Argument type: a finite number in ``unit``."""
    return _number_type(unit, lambda v: True, "finite number")


def integer_at_least(low: int, what: str):
    """Argument type: an integer ≥ ``low``, ``what`` naming it in the error."""

    def check(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if value < low:
            raise argparse.ArgumentTypeError(f"must be an integer ≥ {low} ({what}), got {text.strip()!r}")
        return value

    return check


#: argument type: an integer ≥ 2 (grid points per axis)
grid_points = integer_at_least(2, "grid points per axis")


def port_number(text: str) -> int:
    """Argument type: a TCP port, an integer in [0, 65535] (0: one the system picks)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port number in [0, 65535] (0: any free port), "
                                         f"got {text.strip()!r}")
    return value


def host_address(text: str) -> str:
    """Argument type: an IP address of this machine's interfaces to listen on (127.0.0.1, 0.0.0.0
    for every IPv4 interface, ::1, ...) or ``localhost``."""
    import ipaddress

    if text != "localhost":
        try:
            ipaddress.ip_address(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an IP address like 127.0.0.1 (this machine only) or "
                                             f"0.0.0.0 (every interface), got {text!r}") from None
    return text


def input_file(text: str) -> Path:
    """Argument type: a file that exists and can be read (opened here, before any work)."""
    path = Path(text)
    try:
        with path.open("rb"):
            pass
    except OSError as exc:
        raise argparse.ArgumentTypeError(f"cannot read {text}: {exc.strerror}") from None
    return path


def _writable_parent(path: Path, text: str) -> None:
    parent = path.parent
    if not parent.is_dir():
        raise argparse.ArgumentTypeError(f"cannot write {text}: folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"cannot write {text}: folder {str(parent)!r} is not writable")


def output_file(text: str) -> Path:
    """Argument type: a file to write; its folder exists and is writable, it is not a folder."""
    path = Path(text)
    _writable_parent(path, text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"cannot write {text}: it is a folder")
    return path


def output_folder(text: str) -> Path:
    """Argument type: a folder to write into; its parent exists and is writable, it is no file."""
    path = Path(text)
    _writable_parent(path, text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"cannot write into {text}: it is a file, not a folder")
    return path
