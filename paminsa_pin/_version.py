"""The package's version: the installed distribution's, else the source tree's pyproject.toml."""

from __future__ import annotations

import importlib.metadata
import tomllib
from pathlib import Path

DISTRIBUTION = "paminsa-pin"


def read_version() -> str:
    """``importlib.metadata.version("paminsa-pin")``; from ``pyproject.toml`` when not installed."""
    try:
        return importlib.metadata.version(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
        try:
            return tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]["version"]
        except (OSError, tomllib.TOMLDecodeError, KeyError):
            return "0+unknown"


__version__ = read_version()
