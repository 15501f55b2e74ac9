"""Machine parameters: lengths, masses, inertias and counterweights of the PAMINSA.

Names follow the paper (Appendix 4); every field, its unit and value: ``docs/parameters.md``.
``l_Bi`` is the length of bar B_i, ``m_i`` the point mass of joint i, ``m_Bi`` the mass of bar B_i,
``I_Bi_XX`` / ``I_Bi_YY`` its inertia about its own axis / transversally (kg·m², about its centre
of mass). The parallelogram lengths are derived, never stored: ``l_B8 = l_B3`` and
``l_B7 = l_B4 / k``.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

from .exceptions import ParameterError

CounterweightLocation = Literal["joint7", "B3", "B8"]
#: where a counterweight can sit (and the balancing options of the paper's eqs. (7)–(8))
COUNTERWEIGHT_LOCATIONS: tuple[str, ...] = get_args(CounterweightLocation)

LENGTHS = ("R_b", "R_pl", "l_B1", "l_B2", "l_B3", "l_B4", "l_B5", "l_B10")
MASSES = (
    "m2", "m3", "m4", "m5", "m7", "m8", "m9",
    "m_pl", "m_B1", "m_B2", "m_B3", "m_B4", "m_B7", "m_B8", "m_B10",
)  # fmt: skip
INERTIAS = (
    "I_B3_XX", "I_B3_YY", "I_B4_XX", "I_B4_YY", "I_B7_XX", "I_B7_YY",
    "I_B8_XX", "I_B8_YY", "I_B2", "I_B10", "I_pl",
)  # fmt: skip
DERIVED = ("l_B7", "l_B8")


@dataclass(frozen=True)
class Counterweight:
    """A balancing mass added to one leg (docs/balancing.md).

    Attributes
    ----------
    location : {"joint7", "B3", "B8"}
        ``"joint7"``: a point mass at joint 7; ``"B3"``: on bar B3 extended beyond joint 7 by
        ``d``; ``"B8"``: on bar B8 extended beyond joint 8 by ``d``.
    mass : float
        Added mass, kg (> 0).
    d : float
        Distance beyond the joint along the bar, m (0 for ``"joint7"``, > 0 otherwise).
    """

    location: CounterweightLocation
    mass: float
    d: float = 0.0

    def __post_init__(self) -> None:
        if self.location not in COUNTERWEIGHT_LOCATIONS:
            raise ParameterError(
                f"counterweight location must be 'joint7', 'B3' or 'B8', got {self.location!r}"
            )
        _check_finite("counterweight mass", self.mass)
        _check_finite("counterweight d", self.d)
        if self.mass <= 0.0:
            raise ParameterError(f"counterweight mass must be > 0 kg, got {self.mass!r}")
        if self.location == "joint7" and self.d != 0.0:
            raise ParameterError(f"a joint-7 counterweight sits at the joint: d must be 0, got {self.d}")
        if self.location != "joint7" and self.d <= 0.0:
            raise ParameterError(
                f"a counterweight on {self.location} extended needs d > 0 m, got {self.d!r}"
            )


def read_toml(path: str | Path, what: str) -> dict[str, Any]:
    """The table of a TOML file; :class:`ParameterError` naming the file (``what``: its kind) if
    it cannot be read or parsed."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from exc
    except OSError as exc:
        raise ParameterError(f"cannot read {what} {path}: {exc.strerror}") from exc


def _check_finite(name: str, value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value!r}")


@dataclass(frozen=True)
class PaminsaParameters:
    """All parameters of the machine, SI units (m, kg, kg·m², m/s²).

    Build the paper's set with :meth:`paper`, any other with keyword arguments (every field has
    the paper's value as default), or from a file with :meth:`from_toml`. Instances are
    immutable and validated on construction; use :meth:`replace` for a modified copy.
    """

    k: float = 3.0
    R_b: float = 0.35
    R_pl: float = 0.1
    l_B1: float = 0.308
    l_B2: float = 0.442
    l_B3: float = 0.42
    l_B4: float = 0.63
    l_B5: float = 0.0275
    l_B10: float = 0.3635
    m2: float = 0.214
    m3: float = 0.338
    m4: float = 0.262
    m5: float = 0.233
    m7: float = 0.28
    m8: float = 0.305
    m9: float = 0.259
    m_pl: float = 2.301
    m_B1: float = 1.221
    m_B2: float = 0.921
    m_B3: float = 0.406
    m_B4: float = 0.672
    m_B7: float = 0.107
    m_B8: float = 0.403
    m_B10: float = 0.436
    I_B3_XX: float = 0.0038
    I_B3_YY: float = 0.02
    I_B4_XX: float = 0.0012
    I_B4_YY: float = 0.048
    I_B7_XX: float = 8e-4
    I_B7_YY: float = 0.003
    I_B8_XX: float = 0.0024
    I_B8_YY: float = 0.02
    I_B2: float = 0.003
    I_B10: float = 0.02
    I_pl: float = 0.015
    g: float = 9.81
    counterweights: tuple[Counterweight | None, Counterweight | None, Counterweight | None] = field(
        default=(None, None, None)
    )

    # ------------------------------------------------------------------ construction
    @classmethod
    def paper(cls) -> PaminsaParameters:
        """The Appendix-4 set of the paper (typos corrected, docs/parameters.md), unbalanced."""
        return cls()

    def __post_init__(self) -> None:
        for name in ("k", "g", *LENGTHS, *MASSES, *INERTIAS):
            _check_finite(name, getattr(self, name))
        if not self.k > 1.0:
            raise ParameterError(f"magnification k must be > 1, got k = {self.k}")
        for name in LENGTHS:
            if getattr(self, name) <= 0.0:
                raise ParameterError(f"length {name} must be > 0 m, got {getattr(self, name)}")
        for name in MASSES:
            if getattr(self, name) <= 0.0:
                raise ParameterError(f"mass {name} must be > 0 kg, got {getattr(self, name)}")
        for name in INERTIAS:
            if getattr(self, name) < 0.0:
                raise ParameterError(f"inertia {name} must be >= 0 kg·m², got {getattr(self, name)}")
        if self.g < 0.0:
            raise ParameterError(f"gravity g must be >= 0 m/s², got {self.g}")
        if self.R_pl >= self.R_b:
            raise ParameterError(
                f"platform radius R_pl = {self.R_pl} m must be smaller than base radius R_b = {self.R_b} m"
            )
        cws = tuple(self.counterweights)
        if len(cws) != 3 or not all(c is None or isinstance(c, Counterweight) for c in cws):
            raise ParameterError("counterweights must be 3 entries (one per leg), each a Counterweight or None")
        object.__setattr__(self, "counterweights", cws)

    def replace(self, **changes: Any) -> PaminsaParameters:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ derived lengths
    @property
    def l_B8(self) -> float:
        """Length of B8 (8→9), m: equal to l_B3 (parallelogram 8-9-4-7)."""
        return self.l_B3

    @property
    def l_B7(self) -> float:
        """Length of B7 (8→7), m: equal to l_B4 / k (parallelogram 8-9-4-7)."""
        return self.l_B4 / self.k

    @property
    def rho_range(self) -> tuple[float, float]:
        """Admissible distance |P8P5| in a leg plane, m: [l_B4 − l_B8, l_B4 + l_B8]."""
        return (abs(self.l_B4 - self.l_B8), self.l_B4 + self.l_B8)

    @property
    def counterweight_mass(self) -> float:
        """Total mass of the counterweights of the three legs, kg."""
        return float(sum(c.mass for c in self.counterweights if c is not None))

    # ------------------------------------------------------------------ TOML
    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form (the TOML layout): sections geometry, masses, inertias, counterweights."""
        out: dict[str, Any] = {
            "geometry": {"k": self.k, **{n: getattr(self, n) for n in LENGTHS}},
            "masses": {n: getattr(self, n) for n in MASSES},
            "inertias": {n: getattr(self, n) for n in INERTIAS},
            "gravity": {"g": self.g},
        }
        cws = [
            {"leg": i + 1, "location": c.location, "mass": c.mass, "d": c.d}
            for i, c in enumerate(self.counterweights)
            if c is not None
        ]
        if cws:
            out["counterweights"] = cws
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PaminsaParameters:
        """Inverse of :meth:`to_dict`; unknown keys and contradicting derived lengths are errors."""
        # [limits] holds the actuator limits of the same file (ActuatorLimits.from_toml), not parameters
        known_sections = {"geometry", "masses", "inertias", "gravity", "counterweights", "limits"}
        unknown = set(data) - known_sections
        if unknown:
            raise ParameterError(f"unknown TOML section(s) {sorted(unknown)}; known: {sorted(known_sections)}")
        kwargs: dict[str, Any] = {}
        allowed = {
            "geometry": {"k", *LENGTHS, *DERIVED},
            "masses": set(MASSES),
            "inertias": set(INERTIAS),
            "gravity": {"g"},
        }
        derived: dict[str, float] = {}
        for section, names in allowed.items():
            table = data.get(section, {})
            if not isinstance(table, dict):
                raise ParameterError(f"TOML section [{section}] must be a table")
            bad = set(table) - names
            if bad:
                raise ParameterError(f"unknown key(s) {sorted(bad)} in [{section}]; allowed: {sorted(names)}")
            for key, value in table.items():
                (derived if key in DERIVED else kwargs)[key] = value
        cw: list[Counterweight | None] = [None, None, None]
        for entry in data.get("counterweights", []):
            bad = set(entry) - {"leg", "location", "mass", "d"}
            if bad:
                raise ParameterError(f"unknown key(s) {sorted(bad)} in [[counterweights]]")
            leg = entry.get("leg")
            if leg not in (1, 2, 3):
                raise ParameterError(f"counterweight leg must be 1, 2 or 3, got {leg!r}")
            if cw[leg - 1] is not None:
                raise ParameterError(f"leg {leg} has two counterweights")
            cw[leg - 1] = Counterweight(entry.get("location"), entry.get("mass"), entry.get("d", 0.0))
        params = cls(**kwargs, counterweights=(cw[0], cw[1], cw[2]))
        for key, value in derived.items():
            expected = getattr(params, key)
            _check_finite(key, value)
            if abs(value - expected) > 1e-12 * max(1.0, abs(expected)):
                rule = "l_B8 = l_B3" if key == "l_B8" else "l_B7 = l_B4/k"
                raise ParameterError(
                    f"{key} = {value} m contradicts the pantograph ({rule} = {expected} m): "
                    f"the parallelogram 8-9-4-7 would not close"
                )
        return params

    @classmethod
    def from_toml(cls, path: str | Path) -> PaminsaParameters:
        """Read a TOML file written by :meth:`to_toml` (or by hand, same layout)."""
        return cls.from_dict(read_toml(path, "parameter file"))

    def to_toml_string(self) -> str:
        """The TOML text of these parameters (floats written with full precision)."""
        d = self.to_dict()
        lines = ["# PAMINSA parameters (SI units: m, kg, kg*m^2, m/s^2)"]
        for section in ("geometry", "masses", "inertias", "gravity"):
            lines.append(f"\n[{section}]")
            lines += [f"{key} = {float(value)!r}" for key, value in d[section].items()]
        for c in d.get("counterweights", []):
            lines.append("\n[[counterweights]]")
            lines.append(f"leg = {c['leg']}")
            lines.append(f'location = "{c["location"]}"')
            lines.append(f"mass = {float(c['mass'])!r}")
            lines.append(f"d = {float(c['d'])!r}")
        return "\n".join(lines) + "\n"

    def to_toml(self, path: str | Path) -> None:
        """Write these parameters as TOML."""
        Path(path).write_text(self.to_toml_string())
