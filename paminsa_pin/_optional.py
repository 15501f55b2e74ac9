"""Optional engines: import them where they are used, with an error that names the extra."""

from __future__ import annotations

import importlib
from types import ModuleType


def require(module: str, extra: str, user: str, *submodules: str) -> ModuleType:
    """Import ``module`` (and its ``submodules``) or raise ``ImportError`` naming the pip extra.

    ``user`` is the package module that needs it (for the message).
    """
    try:
        found = importlib.import_module(module)
        for sub in submodules:
            importlib.import_module(f"{module}.{sub}")
    except ImportError as exc:
        raise ImportError(f"{module} is needed for {user}: pip install paminsa-pin[{extra}]") from exc
    return found
