"""The documentation: every relative link of README.md and docs/ resolves (files and heading
anchors), the API page lists every public module, and the facts the pages state that no other
test pins (the parameter table, the closed-form type-II determinant, the direct model's second
mode, the balancing table, the paper as printed) agree with the code. The Sphinx build itself
(``sphinx-build -W``) runs in ``.ci/run``."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import H0, S

import paminsa_pin as pp
from paminsa_pin import geometry
from paminsa_pin.paper import PaperModel
from paminsa_pin.parameters import PaminsaParameters

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]

_FENCE = re.compile(r"^(```|~~~)")
_LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_CODE_SPAN = re.compile(r"`[^`]*`")
_INCLUDE = re.compile(r"^```\{include\}\s+(\S+)")


# ---------------------------------------------------------------------------- the link checker
def _prose_lines(text: str):
    """(line number, line) outside fenced code blocks, inline code spans blanked."""
    fenced = False
    for n, line in enumerate(text.splitlines(), start=1):
        if _FENCE.match(line.strip()):
            fenced = not fenced
            continue
        if not fenced:
            yield n, _CODE_SPAN.sub("``", line)


def slug(heading: str) -> str:
    """The anchor GitHub (and MyST's ``myst_heading_anchors``) gives a heading."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links → their text
    text = text.replace("`", "").replace("*", "").strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """The heading anchors of a Markdown file (duplicates numbered -1, -2, … as GitHub does)."""
    seen: dict[str, int] = {}
    out = set()
    fenced = False
    for line in path.read_text().splitlines():
        if _FENCE.match(line.strip()):
            fenced = not fenced
            continue
        m = None if fenced else re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(1))
            out.add(s if s not in seen else f"{s}-{seen[s]}")
            seen[s] = seen.get(s, 0) + 1
    return out


def broken_links(path: Path) -> list[str]:
    """Every relative link or image of a Markdown file whose target file or anchor is missing."""
    text = path.read_text()
    problems = []
    for n, line in _prose_lines(text):
        for target in _LINK.findall(line):
            if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target):  # http:, https:, mailto:, …
                continue
            file_part, _, anchor = target.partition("#")
            dest = (path.parent / file_part).resolve() if file_part else path
            if not dest.exists():
                problems.append(f"{path.name}:{n}: {target} (no file {dest})")
            elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
                problems.append(f"{path.name}:{n}: {target} (no heading #{anchor} in {dest.name})")
    for n, line in enumerate(text.splitlines(), start=1):
        m = _INCLUDE.match(line)
        if m and not (path.parent / m.group(1)).exists():
            problems.append(f"{path.name}:{n}: include {m.group(1)} (no such file)")
    return problems


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page):
    assert broken_links(page) == []


def test_docs_exist_and_are_linked_from_the_readme():
    readme = (ROOT / "README.md").read_text()
    assert "paminsa-model" not in readme
    for page in DOCS.glob("*.md"):
        if page.name not in ("readme.md", "index.md", "api.md"):
            assert f"(docs/{page.name}" in readme, f"README does not link docs/{page.name}"


def test_the_link_checker_finds_broken_links(tmp_path):
    (tmp_path / "there.md").write_text("# A heading\n\n## Second `one`: here\n")
    (tmp_path / "img.png").write_bytes(b"")
    page = tmp_path / "page.md"
    page.write_text(
        "[ok](there.md) [ok](there.md#a-heading) [ok](there.md#second-one-here) ![ok](img.png)\n"
        "[ok](https://example.org/missing.md) `[not a link](missing.md)` [ok](#top)\n"
        "# Top\n"
        "```\n[in code](missing.md)\n```\n"
        "[bad](missing.md) ![bad](gone.png) [bad](there.md#no-such-heading) [bad](#nowhere)\n"
    )
    problems = broken_links(page)
    assert [p.split(": ")[1].split(" ")[0] for p in problems] == [
        "missing.md", "gone.png", "there.md#no-such-heading", "#nowhere",
    ]


def test_slugs_like_github():
    assert slug("The paper's typos") == "the-papers-typos"
    assert slug("Direct geometric model (q_a → pose)") == "direct-geometric-model-q_a--pose"
    assert slug("The actuation Jacobian J_a") == "the-actuation-jacobian-j_a"


# ---------------------------------------------------------------------------- the API page
def test_api_page_lists_every_public_module():
    listed = set(re.findall(r"^\s+(paminsa_pin(?:\.\w+)+)\s*$", (DOCS / "api.md").read_text(), re.MULTILINE))
    package = ROOT / "paminsa_pin"
    modules = {
        "paminsa_pin." + ".".join(p.relative_to(package).with_suffix("").parts).removesuffix(".__init__")
        for p in package.rglob("*.py")
        if not any(part.startswith("_") for part in p.relative_to(package).parts[:-1])
        and not (p.name.startswith("_") and p.name != "__init__.py")
    } - {"paminsa_pin.__init__"}
    assert listed == modules


# ---------------------------------------------------------------------------- facts the pages state
def test_parameter_table_matches_the_paper_set():
    """docs/parameters.md has one row per PaminsaParameters field, with the paper's value."""
    table = (DOCS / "parameters.md").read_text()
    rows = dict(re.findall(r"^\| `(\w+)` \|[^|]*\|[^|]*\| ([^|]+?) \|$", table, re.MULTILINE))
    paper = PaminsaParameters.paper()
    for field in dataclasses.fields(PaminsaParameters):
        value = getattr(paper, field.name)
        assert field.name in rows, f"docs/parameters.md has no row for {field.name}"
        if field.name == "counterweights":
            assert rows[field.name] == "(None, None, None)" and value == (None, None, None)
        else:
            assert float(rows[field.name]) == value, field.name
    assert paper.l_B8 == 0.42 and paper.l_B7 == pytest.approx(0.21, abs=1e-15)
    assert paper.rho_range == pytest.approx((0.21, 1.05), abs=1e-15)


def _det_closed_form(params, poses):
    """docs/working-modes.md: det ∂(θ1,θ2,θ3)/∂(x,y,θ) in closed form, rad²/m²."""
    Rb, Rpl = params.R_b, params.R_pl
    x, y, th = poses[:, 0], poses[:, 1], poses[:, 2]
    X1sq = ((geometry.platform_points(params, poses)[..., :2] - geometry.axis_points(params)[None]) ** 2).sum(-1)
    r_II_sq = Rb**2 + Rpl**2 - 2 * Rb * Rpl * np.cos(th)
    return 1.5 * np.sqrt(3) * Rpl * (Rb * np.cos(th) - Rpl) * (x**2 + y**2 - r_II_sq) / X1sq.prod(axis=1)


@pytest.mark.parametrize("R_b, R_pl, k", [(0.35, 0.1, 3.0), (0.4, 0.15, 2.5), (0.5, 0.05, 4.0)])
def test_type_II_determinant_closed_form(R_b, R_pl, k):
    params = PaminsaParameters.paper().replace(R_b=R_b, R_pl=R_pl, k=k)
    rng = np.random.default_rng(7)
    n = 3000
    poses = np.column_stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n),
                             rng.uniform(-np.pi, np.pi, n), rng.uniform(-0.7, -0.2, n)])
    poses = poses[geometry.regular_mask(params, poses, np.inf)]
    assert len(poses) > 500
    det = np.linalg.det(geometry.actuation_jacobian(params, poses)[:, :3, :3])
    assert np.abs(det / _det_closed_form(params, poses) - 1).max() <= 1e-10  # measured ~1e-12


def test_working_mode_figures(params):
    dets = np.linalg.det(geometry.actuation_jacobian(params, np.array([H0, S, [0.315, 0, np.pi / 3, -0.3]]))[:, :3, :3])
    assert np.round(dets, 2).tolist() == [-16.63, -2.0, 0.01]
    assert round(dets[2], 4) == 0.0101
    r_II = np.sqrt(params.R_b**2 + params.R_pl**2 - 2 * params.R_b * params.R_pl * np.cos(np.radians([0, 30, 45, 60])))
    assert np.round(r_II, 3).tolist() == [0.25, 0.268, 0.288, 0.312]
    assert round(np.degrees(np.arccos(params.R_pl / params.R_b)), 2) == 73.40
    # the circle is where det vanishes and changes sign (θ = 60°, any direction, any height)
    for direction in np.radians([0, 100, 230]):
        for z in (-0.25, -0.5):
            r = r_II[3] + np.array([-1e-4, 1e-4])
            pair = np.column_stack([r * np.cos(direction), r * np.sin(direction), [np.pi / 3] * 2, [z] * 2])
            d = np.linalg.det(geometry.actuation_jacobian(params, pair)[:, :3, :3])
            assert d[0] < 0 < d[1]
    # every pose of the regular test region is in the nominal mode (r ≤ 0.212 m < r_II(0))
    poses = geometry.regular_region_poses(params, 500, seed=5)
    assert (np.linalg.det(geometry.actuation_jacobian(params, poses)[:, :3, :3]) < 0).all()


def test_direct_model_second_modes(params):
    """docs/closed-forms.md: the two modes of H0's and S's q_a, on opposite sides of type II."""
    qa = geometry.inverse_geometry(params, np.array([H0, S]))
    modes = geometry.direct_geometry(params, qa)
    assert np.abs(modes[0, 0] - [0, 0, np.pi, -0.3]).max() <= 1e-12
    assert np.abs(modes[1, 0] - [0.057692, -0.034615, 1.532325, -0.3]).max() <= 5e-7
    assert np.abs(modes[:, 1] - [H0, S]).max() <= 1e-12
    dets = np.linalg.det(geometry.actuation_jacobian(params, modes.reshape(4, 4))[:, :3, :3])
    assert np.round(dets, 2).tolist() == [2.85, -16.63, 1.3, -2.0]
    # opposite signs for every q_a of the regular region
    poses = geometry.regular_region_poses(params, 2000, seed=3)
    both = geometry.direct_geometry(params, geometry.inverse_geometry(params, poses))
    d = [np.linalg.det(geometry.actuation_jacobian(params, both[:, m])[:, :3, :3]) for m in (0, 1)]
    assert (np.sign(d[0]) != np.sign(d[1])).all()


def test_balancing_table(params):
    """docs/balancing.md: counterweight per leg and the constant M4 force once balanced."""
    table = [("joint7", None, 2.783, 308.618), ("B3", 0.05, 2.0506, 287.064), ("B3", 0.10, 1.6234, 274.491)]
    for option, d, mass, m4 in table:
        balanced = pp.balance(params, option, d)
        assert round(balanced.counterweights[0].mass, 4) == mass
        tau = pp.Paminsa(balanced).static_torques(np.array([H0, S]))
        assert np.abs(tau[:, :3]).max() <= 1e-12
        assert np.round(tau[:, 3], 3).tolist() == [m4, m4]
    b8 = pp.balance(params, "B8", 0.1)
    assert round(b8.counterweights[0].mass * 0.1, 5) == 0.38962 and round(b8.counterweights[0].mass, 4) == 3.8962
    assert round(float(pp.Paminsa(b8).static_torques(S)[3]), 3) == 226.714
    assert round(pp.balance(params, "joint7").counterweight_mass, 3) == 8.349


def test_paper_as_printed_and_payload(robot, params):
    """docs/typos.md and docs/balancing.md: the printed coefficients, the printed statics at S,
    a payload's share (only M4, by m·g·k) and the machine's moving mass."""
    printed = PaperModel(params, corrected=False)
    assert round(float(printed.coefficients["M_p2"]), 3) == 14.373
    assert round(float(printed.coefficients["M_c4"]), 6) == 0.195208
    assert round(float(PaperModel(params).coefficients["M_c4"]), 6) == 0.202986
    tau = printed.static_torques(S)
    assert np.round(tau[:3], 4).tolist() == [8.6439, 10.2480, 13.5387] and round(tau[3], 3) == 218.111
    load = pp.Payload(mass=5.0, offset=(0.02, 0.0, -0.05))
    share = robot.static_torques(S, payload=load) - robot.static_torques(S)
    assert np.abs(share[:3]).max() <= 1e-12 and share[3] == pytest.approx(5.0 * params.g * params.k, abs=1e-9)
    assert round(robot.total_mass, 3) == 20.472


@pytest.mark.parametrize("page", ["reference-poses.md", "balancing.md", "paper-model.md"])
def test_python_snippets_run(page, tmp_path, monkeypatch):
    """The Python blocks of a page, run in order in one namespace."""
    text = (DOCS / page).read_text()
    snippets = [block.split("```")[0] for block in text.split("```python")[1:]]
    assert snippets
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for code in snippets:
        exec(compile(code, page, "exec"), namespace)


def test_figures_script_draws_both_figures(tmp_path):
    """docs/figures.py (which drew docs/figures/*.png) still runs on the current geometry API."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_figures", DOCS / "figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(["--out", str(tmp_path)])
    for name in ("top_view.png", "leg_plane.png"):
        assert (tmp_path / name).stat().st_size > 10_000
        assert (DOCS / "figures" / name).exists()


def test_sphinx_docstring_hook_escapes_absolute_values_only():
    """docs/conf.py escapes |x| (read as substitutions by reST) outside literals, nothing else."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("docs_conf", DOCS / "conf.py")
    conf = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(conf)
    lines = [
        "Distance |P8P5| in m, ``|kept|`` literal.",
        "",
        "A block::",
        "",
        "    |inside| stays",
        "",
        "After |it|.",
        ">>> abs(-1) | 0",
    ]
    conf.escape_absolute_values(None, "function", "f", None, {}, lines)
    assert lines == [
        r"Distance \|P8P5\| in m, ``|kept|`` literal.",
        "",
        "A block::",
        "",
        "    |inside| stays",
        "",
        r"After \|it\|.",
        ">>> abs(-1) | 0",
    ]


def test_the_pose_beyond_the_singular_plane_has_the_nominal_sign(params):
    """docs/working-modes.md: past θ = 73.40° and outside the circle the sign is H0's again."""
    pose = np.array([[0.2, -0.3, np.radians(75), -0.35]])
    r_II = np.sqrt(params.R_b**2 + params.R_pl**2 - 2 * params.R_b * params.R_pl * np.cos(pose[0, 2]))
    assert round(float(np.hypot(*pose[0, :2])), 3) == 0.361 and round(float(r_II), 3) == 0.338
    assert geometry.regular_mask(params, pose, 1e4, working_mode="any")[0]
    assert round(float(geometry.actuation_condition(params, pose)[0]), -2) == 7000
    assert round(float(np.linalg.det(geometry.actuation_jacobian(params, pose)[0, :3, :3])), 3) == -0.073
