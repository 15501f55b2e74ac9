"""Tests of paminsa_pin.parameters: the paper's set, TOML round trips, validation errors."""

from __future__ import annotations

import math

import pytest

from paminsa_pin.exceptions import PaminsaError, ParameterError
from paminsa_pin.parameters import INERTIAS, LENGTHS, MASSES, Counterweight, PaminsaParameters

PAPER = {
    "k": 3.0, "R_b": 0.35, "R_pl": 0.1, "l_B1": 0.308, "l_B2": 0.442, "l_B3": 0.42, "l_B4": 0.63,
    "l_B5": 0.0275, "l_B10": 0.3635,
    "m2": 0.214, "m3": 0.338, "m4": 0.262, "m5": 0.233, "m7": 0.28, "m8": 0.305, "m9": 0.259,
    "m_pl": 2.301, "m_B1": 1.221, "m_B2": 0.921, "m_B3": 0.406, "m_B4": 0.672, "m_B7": 0.107,
    "m_B8": 0.403, "m_B10": 0.436,
    "I_B3_XX": 0.0038, "I_B3_YY": 0.02, "I_B4_XX": 0.0012, "I_B4_YY": 0.048, "I_B7_XX": 8e-4,
    "I_B7_YY": 0.003, "I_B8_XX": 0.0024, "I_B8_YY": 0.02, "I_B2": 0.003, "I_B10": 0.02,
    "I_pl": 0.015, "g": 9.81,
}  # fmt: skip

BALANCED = (Counterweight("joint7", 2.783), Counterweight("B3", 2.0506, 0.05), Counterweight("B8", 3.8962, 0.1))


# ---------------------------------------------------------------------- the paper's set
def test_paper_values():
    p = PaminsaParameters.paper()
    for name, value in PAPER.items():
        assert getattr(p, name) == value, name
    assert p.counterweights == (None, None, None)
    assert p.counterweight_mass == 0.0


def test_derived_lengths():
    p = PaminsaParameters.paper()
    assert p.l_B8 == 0.42
    assert p.l_B7 == pytest.approx(0.21, abs=1e-15)
    assert p.rho_range == pytest.approx((0.21, 1.05), abs=1e-15)
    q = p.replace(l_B3=0.5, l_B4=0.8, k=4.0)
    assert q.l_B8 == 0.5 and q.l_B7 == 0.2
    assert q.rho_range == pytest.approx((0.3, 1.3), abs=1e-15)


def test_immutable_and_replace():
    p = PaminsaParameters.paper()
    with pytest.raises(AttributeError):
        p.k = 4.0  # type: ignore[misc]
    q = p.replace(m_pl=3.0)
    assert q.m_pl == 3.0 and p.m_pl == 2.301
    assert q != p and p == PaminsaParameters()
    with pytest.raises(ParameterError, match="mass m_pl must be > 0"):
        p.replace(m_pl=0.0)


def test_counterweight_mass():
    total = PaminsaParameters(counterweights=BALANCED).counterweight_mass
    assert total == pytest.approx(2.783 + 2.0506 + 3.8962, abs=1e-12)
    assert PaminsaParameters(counterweights=(BALANCED[0], None, None)).counterweight_mass == 2.783


# ---------------------------------------------------------------------- TOML
def test_toml_round_trip_paper(tmp_path):
    p = PaminsaParameters.paper()
    path = tmp_path / "paper.toml"
    p.to_toml(path)
    q = PaminsaParameters.from_toml(path)
    assert q == p
    assert "[counterweights]" not in path.read_text()


def test_toml_round_trip_counterweights_and_odd_floats(tmp_path):
    p = PaminsaParameters(
        k=2.5, R_b=0.4, l_B4=0.1 + 0.2, m_pl=1 / 3, I_B2=0.0, g=0.0,
        counterweights=(BALANCED[1], None, BALANCED[2]),
    )  # fmt: skip
    path = tmp_path / "p.toml"
    p.to_toml(path)
    q = PaminsaParameters.from_toml(path)
    assert q == p
    assert q.counterweights[0] == Counterweight("B3", 2.0506, 0.05)
    assert q.counterweights[1] is None
    assert q.counterweights[2] == Counterweight("B8", 3.8962, 0.1)
    assert q.l_B4 == 0.1 + 0.2 and q.m_pl == 1 / 3  # full precision
    assert q.to_toml_string() == p.to_toml_string()


def test_toml_layout():
    d = PaminsaParameters(counterweights=BALANCED).to_dict()
    assert set(d) == {"geometry", "masses", "inertias", "gravity", "counterweights"}
    assert set(d["geometry"]) == {"k", *LENGTHS}
    assert set(d["masses"]) == set(MASSES)
    assert set(d["inertias"]) == set(INERTIAS)
    assert [c["leg"] for c in d["counterweights"]] == [1, 2, 3]
    assert d["counterweights"][0] == {"leg": 1, "location": "joint7", "mass": 2.783, "d": 0.0}


def test_toml_partial_file_uses_defaults(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text('[geometry]\nk = 2.5\nl_B7 = 0.252\nl_B8 = 0.42\n[masses]\nm_pl = 5.0\n'
                    '[[counterweights]]\nleg = 2\nlocation = "joint7"\nmass = 1.5\n')
    p = PaminsaParameters.from_toml(path)
    assert p == PaminsaParameters(k=2.5, m_pl=5.0, counterweights=(None, Counterweight("joint7", 1.5), None))


def _write(tmp_path, text):
    path = tmp_path / "p.toml"
    path.write_text(text)
    return path


def test_toml_unknown_key(tmp_path):
    with pytest.raises(ParameterError, match=r"unknown key\(s\) \['l_B6'\] in \[geometry\]"):
        PaminsaParameters.from_toml(_write(tmp_path, "[geometry]\nl_B6 = 0.1\n"))
    with pytest.raises(ParameterError, match=r"unknown key\(s\) \['m6'\] in \[masses\]"):
        PaminsaParameters.from_toml(_write(tmp_path, "[masses]\nm6 = 0.1\n"))
    with pytest.raises(ParameterError, match=r"unknown key\(s\) \['side'\] in \[\[counterweights\]\]"):
        PaminsaParameters.from_toml(
            _write(tmp_path, '[[counterweights]]\nleg = 1\nlocation = "joint7"\nmass = 1.0\nside = 1\n')
        )


def test_toml_unknown_section(tmp_path):
    with pytest.raises(ParameterError, match=r"unknown TOML section\(s\) \['payload'\]"):
        PaminsaParameters.from_toml(_write(tmp_path, "[payload]\nmass = 1.0\n"))


def test_toml_not_toml_and_missing(tmp_path):
    with pytest.raises(ParameterError, match="not valid TOML"):
        PaminsaParameters.from_toml(_write(tmp_path, "[geometry\nk = 3\n"))
    with pytest.raises(ParameterError, match="cannot read parameter file"):
        PaminsaParameters.from_toml(tmp_path / "missing.toml")


def test_toml_bad_counterweight_entries(tmp_path):
    entry = '[[counterweights]]\nleg = {leg}\nlocation = "joint7"\nmass = 1.0\n'
    with pytest.raises(ParameterError, match="counterweight leg must be 1, 2 or 3, got 4"):
        PaminsaParameters.from_toml(_write(tmp_path, entry.format(leg=4)))
    with pytest.raises(ParameterError, match="leg 2 has two counterweights"):
        PaminsaParameters.from_toml(_write(tmp_path, entry.format(leg=2) + entry.format(leg=2)))


@pytest.mark.parametrize(
    "key, value, rule",
    [("l_B8", 0.43, r"l_B8 = l_B3 = 0.42 m"), ("l_B7", 0.2, r"l_B7 = l_B4/k = 0.21")],
)
def test_toml_derived_length_contradicting_pantograph(tmp_path, key, value, rule):
    with pytest.raises(ParameterError, match=rf"{key} = {value} m contradicts the pantograph \({rule}"):
        PaminsaParameters.from_toml(_write(tmp_path, f"[geometry]\n{key} = {value}\n"))
    # consistent derived lengths are accepted
    ok = PaminsaParameters.paper()
    assert PaminsaParameters.from_toml(_write(tmp_path, f"[geometry]\n{key} = {getattr(ok, key)!r}\n")) == ok


def test_toml_derived_length_follows_other_keys(tmp_path):
    # l_B7 must match l_B4/k of the same file, not of the paper
    text = "[geometry]\nk = 4.0\nl_B4 = 0.8\nl_B7 = 0.21\n"
    with pytest.raises(ParameterError, match=r"l_B7 = 0.21 m contradicts the pantograph \(l_B7 = l_B4/k = 0.2 m"):
        PaminsaParameters.from_toml(_write(tmp_path, text))


# ---------------------------------------------------------------------- validation
@pytest.mark.parametrize("name", LENGTHS)
@pytest.mark.parametrize("value", [0.0, -0.1])
def test_non_positive_length(name, value):
    kwargs = {name: value}
    if name == "R_b":
        kwargs["R_pl"] = -1.0 if value < 0 else 0.05  # keep the R_pl < R_b check out of the way
    with pytest.raises(ParameterError, match=r"length \w+ must be > 0 m"):
        PaminsaParameters(**kwargs)
    if name != "R_b":
        with pytest.raises(ParameterError, match=rf"length {name} must be > 0 m, got {value}"):
            PaminsaParameters(**kwargs)


@pytest.mark.parametrize("name", MASSES)
def test_non_positive_mass(name):
    for value in (0.0, -1.0):
        with pytest.raises(ParameterError, match=rf"mass {name} must be > 0 kg, got {value}"):
            PaminsaParameters(**{name: value})


@pytest.mark.parametrize("name", INERTIAS)
def test_negative_inertia(name):
    with pytest.raises(ParameterError, match=rf"inertia {name} must be >= 0 kg·m², got -0.001"):
        PaminsaParameters(**{name: -0.001})
    assert getattr(PaminsaParameters(**{name: 0.0}), name) == 0.0  # zero is allowed


@pytest.mark.parametrize("k", [1.0, 0.5, 0.0, -3.0])
def test_magnification_not_above_one(k):
    with pytest.raises(ParameterError, match=rf"magnification k must be > 1, got k = {k}"):
        PaminsaParameters(k=k)
    assert PaminsaParameters(k=1.0 + 1e-9).k > 1


@pytest.mark.parametrize("name", ["k", "R_b", "l_B4", "m9", "I_pl", "g"])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite(name, value):
    with pytest.raises(ParameterError, match=rf"{name} must be finite, got {value}"):
        PaminsaParameters(**{name: value})


@pytest.mark.parametrize("value", ["0.3", None, True, [0.3]])
def test_non_numeric(value):
    with pytest.raises(ParameterError, match="R_pl must be a number"):
        PaminsaParameters(R_pl=value)


def test_negative_gravity():
    with pytest.raises(ParameterError, match=r"gravity g must be >= 0 m/s², got -9\.81"):
        PaminsaParameters(g=-9.81)


@pytest.mark.parametrize("R_pl", [0.35, 0.5])
def test_platform_radius_not_below_base_radius(R_pl):
    with pytest.raises(
        ParameterError, match=rf"platform radius R_pl = {R_pl} m must be smaller than base radius R_b = 0.35 m"
    ):
        PaminsaParameters(R_pl=R_pl)
    assert PaminsaParameters(R_pl=0.3499).R_pl == 0.3499


def test_parameter_error_is_value_error_and_paminsa_error():
    with pytest.raises(ValueError):
        PaminsaParameters(k=1.0)
    with pytest.raises(PaminsaError):
        PaminsaParameters(k=1.0)


# ---------------------------------------------------------------------- counterweights
def test_counterweight_valid():
    c = Counterweight("B8", 1.0, 0.38962)
    assert (c.location, c.mass, c.d) == ("B8", 1.0, 0.38962)
    assert Counterweight("joint7", 2.783).d == 0.0


def test_counterweight_bad_location():
    with pytest.raises(ParameterError, match="counterweight location must be 'joint7', 'B3' or 'B8', got 'B4'"):
        Counterweight("B4", 1.0, 0.1)  # type: ignore[arg-type]


@pytest.mark.parametrize("mass", [0.0, -2.0])
def test_counterweight_non_positive_mass(mass):
    with pytest.raises(ParameterError, match=rf"counterweight mass must be > 0 kg, got {mass}"):
        Counterweight("joint7", mass)


def test_counterweight_non_finite():
    with pytest.raises(ParameterError, match="counterweight mass must be finite, got nan"):
        Counterweight("joint7", math.nan)
    with pytest.raises(ParameterError, match="counterweight d must be finite, got inf"):
        Counterweight("B3", 1.0, math.inf)


def test_counterweight_d_rules():
    with pytest.raises(ParameterError, match=r"a joint-7 counterweight sits at the joint: d must be 0, got 0\.05"):
        Counterweight("joint7", 1.0, 0.05)
    for location in ("B3", "B8"):
        for d in (0.0, -0.05):
            with pytest.raises(ParameterError, match=rf"a counterweight on {location} extended needs d > 0 m, got {d}"):
                Counterweight(location, 1.0, d)


def test_counterweights_tuple_rules():
    with pytest.raises(ParameterError, match="counterweights must be 3 entries"):
        PaminsaParameters(counterweights=(None, None))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="counterweights must be 3 entries"):
        PaminsaParameters(counterweights=(None, None, 2.783))  # type: ignore[arg-type]
    p = PaminsaParameters(counterweights=[None, BALANCED[0], None])  # type: ignore[arg-type]
    assert p.counterweights == (None, BALANCED[0], None)  # normalised to a tuple
    hash(p)
