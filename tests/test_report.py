"""``paminsa report`` (the main job) into a temporary folder: every promised file exists and is
non-empty, the PNGs decode, the report's numbers equal the API's, the note states its parameter
set and the region of every maximum, ``report.html`` renders in headless Chromium, a balanced
parameter file is reported as balanced, and the folder is written atomically."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import paminsa_pin as pp
from paminsa_pin import report as report_module
from paminsa_pin.geometry import regular_region_poses
from paminsa_pin.paper import PaperModel
from paminsa_pin.parameters import INERTIAS, LENGTHS, MASSES
from paminsa_pin.plots import default_vmax, efforts_figure, map_extrema, torque_map_figure


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    proc = subprocess.run([sys.executable, "-m", "paminsa_pin", "report", "--out", str(out)], check=False,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "report.json").read_text())


def _has(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


def _engines() -> int:
    """How many optional engines (each with one figure) the report includes here."""
    return _has("mujoco") + _has("exudyn")


def test_files(report):
    out, numbers = report
    promised = ["report.md", "report.html", "report.json", "fig3_as_given.png", "fig3_balanced.png",
                "fig6_7_dynamics.png", "cycle_efforts.png", "shaking.png", "dexterity_map.png", "animation.html"]
    for engine in ("mujoco", "exudyn"):
        if _has(engine):
            promised.append(f"{engine}_validation.png")
        else:
            assert engine in numbers["engines_skipped"]
    for name in promised:
        assert (out / name).stat().st_size > 0, name
        if name.endswith(".png"):
            with Image.open(out / name) as im:
                im.load()
                assert im.size[0] > 200 and im.size[1] > 200
    md = (out / "report.md").read_text()
    for name in promised[3:]:
        assert name in md
    assert sorted(p.name for p in out.iterdir()) == sorted(promised)  # nothing else, no leftovers
    assert not [p for p in out.parent.iterdir() if ".partial-" in p.name]


def test_numbers_equal_the_api(report, robot):
    _, n = report
    assert n["model"] == robot.summary()
    S = np.array(n["inverse_geometry"]["S"]["pose"])
    assert np.allclose(n["inverse_geometry"]["S"]["q_a"], robot.inverse_geometry(S), rtol=0, atol=1e-15)
    assert np.allclose(n["statics"]["S"]["pinocchio"], robot.static_torques(S), rtol=1e-14)
    assert np.allclose(n["statics"]["S"]["paper"], PaperModel(robot.params).static_torques(S), rtol=1e-14)
    b = pp.balance(robot.params, "joint7")
    assert n["balancing"]["joint7"]["mass_per_leg_kg"] == pytest.approx(b.counterweights[0].mass, rel=1e-15)
    assert n["balancing"]["joint7"]["M4_force_range_N"][0] == pytest.approx(308.618, abs=5e-4)
    traj = pp.trajectory.paper_like(robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    assert np.allclose(n["dynamics"]["peak_abs_effort"], np.abs(tau).max(0), rtol=1e-12)
    assert n["dynamics"]["rel_diff_paper_corrected"] < 1e-8
    assert n["replay"]["max_abs_q_a_error"] < 1e-6
    assert n["replay"]["max_abs_q_a_error_until_arrival"] < 1e-9  # the jump comes after arrival


def _table_rows(md: str, first_cell: str) -> list[list[str]]:
    """The cells of the Markdown table rows whose first cell starts with ``first_cell``."""
    rows = []
    for line in md.splitlines():
        if line.startswith("| "):
            cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if cells[0].startswith(first_cell):
                rows.append(cells)
    return rows


def test_states_parameter_set_definitions_and_units(report, params):
    out, n = report
    md = (out / "report.md").read_text()
    assert n["params_source"] == report_module.PAPER_SET
    assert "Parameter set: **the paper's Appendix-4 set" in md
    for term in ("**H0**", "**S**", "**τ_st**", "**M1, M2, M3**", "**M4**", "**Regular test region**",
                 "**M4 spread**"):
        assert term in md, term
    assert "actuator 1" not in md and "actuator 4" not in md  # M1–M4 throughout
    units = {**dict.fromkeys(LENGTHS, "m"), **dict.fromkeys(MASSES, "kg"), **dict.fromkeys(INERTIAS, "kg·m²")}
    for name, unit in {**units, "g": "m/s²", "k": "–"}.items():
        (row,) = _table_rows(md, f"`{name}`")
        assert float(row[1]) == pytest.approx(getattr(params, name), rel=1e-6) and row[2] == unit, name
    # ratios are percentages: the paper model as printed differs by 59 % of the peak (M1, M3)
    (row,) = _table_rows(md, "paper's model as printed vs Pinocchio")
    assert row[1:] == [f"{100 * x:.3g} %" for x in n["dynamics"]["rel_diff_paper_printed_per_actuator"]]
    assert row[1] == "59.1 %" and row[3] == "59.2 %"
    assert not re.search(r"as printed \d\.\d+e-0\d", md)


def test_every_maximum_states_its_region(report, robot):
    out, n = report
    md = (out / "report.md").read_text()
    assert "|x|, |y| ≤ 0.15 m, |θ| ≤ 60°, z ∈ [-0.7, -0.2] m" in md  # geometry.REGULAR_REGION
    check = robot.static_torques(regular_region_poses(robot.params, 500, seed=1))
    (row,) = _table_rows(md, "as given: 500 random poses of the regular test region")
    assert row[1:] == [f"{x:.4g}" for x in np.abs(check[:, :3]).max(0)]
    assert row[3] == "21.66"  # the statement the README quotes
    tmap = pp.static_torque_map(np.pi / 3, -0.3, resolution=200, robot=robot, progress=False)
    (row,) = _table_rows(md, "the machine as given: map, whole workspace inside the boundary")
    assert row[1:] == [f"{tmap.max_abs(j):.4g}" for j in range(3)] and row[1] == "3311"
    X, Y = np.meshgrid(tmap.x, tmap.y)
    square = (np.abs(X) <= 0.15) & (np.abs(Y) <= 0.15)
    (row,) = _table_rows(md, "the machine as given: map, part with |x|, |y| ≤ 0.15 m")
    assert row[1:] == [f"{np.abs(tmap.tau[..., j][square]).max():.4g}" for j in range(3)]
    m = n["maps"]["as_given"]
    assert m["colour_bound_Nm"] == pytest.approx(default_vmax(tmap), rel=1e-12)  # 46.9 N·m, clipped:
    assert max(m["max_abs_tau_Nm"]) > m["colour_bound_Nm"]
    bound = m["colour_bound_Nm"]
    assert f"Colour scale ±{bound:.3g} N·m (the 90th percentile of |τ_st| over the map), clipped" in md
    assert "min, max of M1: " + ", ".join(f"{x:.4g}" for x in map_extrema(tmap)[0]) + " N·m" in md


def test_machine_at_work_equals_the_api(report, robot, params):
    """The section's shaking peaks and dexterity numbers are the API's, and the note prints them."""
    out, n = report
    md = (out / "report.md").read_text()
    assert "## The machine at work" in md
    w = n["machine_at_work"]["shaking"]
    assert set(w) == {"as_given", "balanced"}
    for label, p in (("as_given", params), ("balanced", pp.balance(params, "joint7"))):
        machine = pp.Paminsa(p)
        peaks = pp.wrench.peak_shaking(machine, pp.trajectory.paper_like(p))
        s = w[label]
        assert s["peak_horizontal_force_N"] == peaks.horizontal_force
        assert s["peak_vertical_force_N"] == peaks.vertical_force
        assert s["peak_moment_Nm"] == peaks.moment and s["peak_vertical_moment_Nm"] == peaks.vertical_moment
        assert s["peak_horizontal_component_N"] == peaks.component_peaks[:2].max()
        assert s["moving_mass_kg"] == machine.total_mass
        title = report_module.MAP_TITLES[label]
        (row,) = [r for r in _table_rows(md, title) if r[0] == title and len(r) == 7]  # the shaking table
        assert row[2:] == [f"{x:.3g}" for x in (peaks.horizontal_force, peaks.component_peaks[:2].max(),
                                                  peaks.vertical_force, peaks.moment, peaks.vertical_moment)]
    # the probe: 1.95 N and 0.78 N (the larger horizontal component)
    assert round(w["as_given"]["peak_horizontal_component_N"], 2) == 1.95
    assert round(w["balanced"]["peak_horizontal_component_N"], 2) == 0.78
    dx = n["machine_at_work"]["dexterity"]
    gci = pp.dexterity.global_conditioning_index(robot, dx["gci_samples"], dx["gci_seed"])
    assert dx["gci"] == gci.value and dx["gci_standard_error"] == gci.standard_error
    assert f"**{gci.value:.4f}** ± {gci.standard_error:.1g}" in md
    assert dx["length_m"] == robot.params.R_pl
    assert dx["isotropic_length_m"] == pp.dexterity.isotropic_length(robot)[0]
    res = dx["map_resolution"]
    for m in dx["maps"]:
        dmap = pp.dexterity_map(m["theta_rad"], m["z_m"], resolution=res, robot=robot)
        assert (m["min"], m["max"]) == dmap.extrema()
        assert f"min {m['min']:.3g}, max {m['max']:.3g}" in md


def test_cycle_times_equal_the_api(report, params):
    """The Adept cycle table: both timings of the set and of its balanced version, the API's."""
    out, n = report
    md = (out / "report.md").read_text()
    c = n["machine_at_work"]["cycle"]
    assert c["limits"] == pp.ActuatorLimits.default().to_dict()
    assert "ActuatorLimits.default()" in c["limits_source"]
    for label, p in (("as_given", params), ("balanced", pp.balance(params, "joint7"))):
        machine = pp.Paminsa(p)
        title = report_module.MAP_TITLES[label]
        rows = {r[1]: r for r in _table_rows(md, title) if r[0] == title and len(r) == 6}
        for method, name in (("time_optimal", "time-optimal (TOPP-RA)"), ("scaled", "scaled smooth law")):
            result = pp.cycle.adept_cycle_time(machine, pp.ActuatorLimits.default(), method=method)
            assert c["results"][label][method] == result.summary()
            actuator, kind = result.binding
            assert rows[name][2:] == [f"{result.duration:.4f}", f"{result.picks_per_minute:.1f}",
                                      f"{result.move_duration:.4f}", f"{kind} of {actuator}"]
        assert c["results"][label]["scaled"]["duration"] >= c["results"][label]["time_optimal"]["duration"]
    assert n["files"]["cycle_efforts"] == "cycle_efforts.png" and "cycle_efforts.png" in md


def test_map_figure_marks_its_overflow(robot):
    tmap = pp.static_torque_map(np.pi / 3, -0.3, resolution=60, robot=robot, progress=False)
    ext = map_extrema(tmap)
    assert np.array_equal(ext, [[tmap.tau[..., j].min(), tmap.tau[..., j].max()] for j in range(3)])
    fig = torque_map_figure(tmap)
    panels = [ax for ax in fig.axes if ax.images]
    assert len(panels) == 3
    assert panels[-1].images[0].colorbar.extend == "both"  # beyond ±vmax on both sides
    for j, ax in enumerate(panels):
        label = ax.get_xlabel()
        assert f"min {ext[j, 0]:.4g} N·m, max {ext[j, 1]:.4g} N·m" in label
        assert ax.get_title().startswith(f"M{j + 1} ")
    unclipped = torque_map_figure(tmap, vmax=1.01 * np.abs(ext).max())
    assert [ax for ax in unclipped.axes if ax.images][-1].images[0].colorbar.extend == "neither"


def test_efforts_figure_one_time_axis_units_and_extra_curves():
    t = np.linspace(0.0, 1.78, 179)
    tau = np.column_stack([np.sin(t), np.cos(t), t, 200 + t])
    te = np.linspace(0.0, 2.0, 201)
    err = np.full((te.size, 4), 1e-9)
    fig = efforts_figure(t, {"ours": tau, "other engine": (t[::10], tau[::10])},
                         error={"replay": (te, err), "other replay": (te, 2 * err)}, arrival=1.78)
    axes = fig.axes
    assert len(axes) == 8
    for ax in axes:
        assert ax.get_xlim() == (0.0, 2.0)  # both rows on 0–2 s
        assert re.search(r"\[(N·m|N|rad|m)\]", ax.get_ylabel()), ax.get_ylabel()
        assert any(np.allclose(line.get_xdata(), 1.78) for line in ax.lines)  # the arrival line
    assert [ax.get_title() for ax in axes[:4]] == [f"M{j}: effort" for j in range(1, 5)]
    assert len(axes[0].lines) == 3 and len(axes[4].lines) == 3  # 2 curves / 2 errors + the arrival line


def test_plots_leaves_the_backend_alone():
    code = ("import matplotlib; import paminsa_pin.plots, paminsa_pin.report, sys; "
            "print(matplotlib.get_backend(), 'matplotlib.pyplot' in sys.modules)")
    env = {**os.environ, "MPLBACKEND": "svg"}
    proc = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["svg", "False"]


_PROBE = """<script>
window.__errors = [];
window.__frames = [];  // iframes that fired "load" (watched from the moment the parser inserts them)
new MutationObserver(function (records) { records.forEach(function (r) { r.addedNodes.forEach(function (n) {
  if (n.tagName === "IFRAME") {
    n.addEventListener("load", function () { window.__frames.push(n.getAttribute("src")); });
  }
}); }); }).observe(document.documentElement, {childList: true, subtree: true});
window.addEventListener("error", function (e) { window.__errors.push(String(e.message || e.type)); }, true);
window.addEventListener("load", function () {
  var bad = new Image(); bad.src = "data:image/png;base64,AAAA";  // a control that must fail
  bad.onerror = bad.onload = function () {
    var imgs = Array.from(document.images).map(function (i) { return [i.complete, i.naturalWidth]; });
    var frames = window.__frames;
    var pre = document.createElement("pre"); pre.id = "probe";
    pre.textContent = JSON.stringify({imgs: imgs, control: bad.naturalWidth, frames: frames,
                                      errors: window.__errors, h1: document.querySelector("h1").textContent});
    document.body.appendChild(pre);
  };
});
</script>"""


def test_html_renders_in_chromium(report, chromium, tmp_path):
    out, _ = report
    page = (out / "report.html").read_text()
    for ref in re.findall(r'(?:src|href)="([^"]+)"', page):  # self-contained: data URIs, files beside it
        assert ref.startswith("data:image/png;base64,") or (out / ref).is_file(), ref[:80]
    assert "http://" not in page and "https://" not in page
    probe = out / "_probe.html"  # beside the report, so that its relative iframe resolves
    probe.write_text(page.replace("<head>", "<head>" + _PROBE, 1))
    try:
        cmd = [chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader",
               "--enable-unsafe-swiftshader",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--no-first-run", "--disable-quic", f"--user-data-dir={tmp_path / 'profile'}",
               "--virtual-time-budget=5000", "--enable-logging=stderr", "--v=0", "--dump-dom",
               f"file://{probe}"]
        proc = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=120)
    finally:
        probe.unlink()
    m = re.search(r'<pre id="probe">(.*?)</pre>', proc.stdout)
    assert m, f"the page did not render (exit {proc.returncode}): {proc.stderr[-2000:]}"
    result = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert result["h1"] == "PAMINSA report"
    assert len(result["imgs"]) == page.count("<img ") == 6 + _engines()  # fig3 ×2, fig6_7, cycle, shaking, dexterity
    assert all(done and width > 200 for done, width in result["imgs"]), result["imgs"]
    assert result["control"] == 0  # a broken image is detected
    assert result["frames"] == ["animation.html"] and result["errors"] == []
    console = [line for line in proc.stderr.splitlines() if ":CONSOLE" in line]
    assert console == [], console


def _existing_report(folder):
    folder.mkdir()
    (folder / "report.json").write_text('{"old": true}')
    (folder / "stale.txt").write_text("from an earlier run")
    return {p.name: p.read_text() for p in folder.iterdir()}


def test_balanced_file_is_reported_as_balanced(tmp_path, params):
    balanced = pp.balance(params, "joint7")
    balanced.to_toml(tmp_path / "balanced.toml")
    given = pp.PaminsaParameters.from_toml(tmp_path / "balanced.toml")
    out = tmp_path / "rep"
    _existing_report(out)  # replaced as a whole: no stale file survives
    n = report_module.run_report(given, out, params_source="balanced.toml", map_resolution=40, progress=False,
                                 engines=())
    md = (out / "report.md").read_text()
    assert "Parameter set: **balanced.toml** — **balanced as given**." in md
    assert "**The machine as given is balanced**" in md and "Nothing is re-balanced" in md
    g = n["as_given"]
    assert g["balanced"] and g["max_abs_tau_M1_M3_Nm"] < 1e-9
    assert g["M4_force_range_N"][0] == pytest.approx(308.618, abs=5e-4) and g["M4_force_spread_N"] < 1e-9
    assert g["counterweight_mass_kg"] == pytest.approx(3 * 2.783, abs=3e-3)
    assert n["without_counterweights"]["max_abs_tau_M1_M3_Nm"] == pytest.approx(21.66, abs=5e-3)
    # the options replace the file's counterweights: the same masses as for the unbalanced set
    mass = balanced.counterweights[0].mass
    assert n["balancing"]["joint7"]["mass_per_leg_kg"] == pytest.approx(mass, rel=1e-15)
    assert set(n["maps"]) == {"as_given", "without_counterweights"}
    assert n["maps"]["as_given"]["round_off"] and not n["maps"]["without_counterweights"]["round_off"]
    # the round-off map is drawn on the unbalanced map's scale, not auto-scaled on its noise
    ref = pp.static_torque_map(np.pi / 3, -0.3, resolution=40, params=params, progress=False)
    assert n["maps"]["as_given"]["colour_bound_Nm"] == pytest.approx(default_vmax(ref), rel=1e-12)
    assert "All values are round-off" in md and "fig3_without_counterweights.png" in md
    assert "Skipped: not requested" in md
    assert sorted(p.name for p in tmp_path.iterdir()) == ["balanced.toml", "rep"]
    assert not (out / "stale.txt").exists() and json.loads((out / "report.json").read_text()) == n


@pytest.mark.parametrize("interrupt", [KeyboardInterrupt, RuntimeError])
def test_folder_is_written_atomically(tmp_path, monkeypatch, interrupt):
    """An exception or Ctrl-C after the figures were written (at the animation step) leaves the old
    report folder as it was, and a new one not created; no temporary folder is left behind."""

    def fail(*args, **kwargs):
        raise interrupt("stopped")

    monkeypatch.setattr(report_module, "Viewer", fail)
    old = tmp_path / "old"
    before = _existing_report(old)
    with pytest.raises(interrupt):
        report_module.run_report(out=old, map_resolution=20, progress=False, engines=())
    assert {p.name: p.read_text() for p in old.iterdir()} == before
    with pytest.raises(interrupt):
        report_module.run_report(out=tmp_path / "new", map_resolution=20, progress=False, engines=())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old"]


def _ctrl_c_after(monkeypatch, owner, name, when=lambda *args: True):
    """Ctrl-C (a real SIGINT to this process) each time ``owner.name`` has done its work on
    arguments ``when`` accepts."""
    real = getattr(owner, name)

    def then_interrupted(*args, **kwargs):
        result = real(*args, **kwargs)
        if when(*args):
            signal.raise_signal(signal.SIGINT)
        return result

    monkeypatch.setattr(owner, name, then_interrupted)


@pytest.mark.parametrize("instant", ["folder made", "folder removed", "old report moved aside"])
def test_ctrl_c_at_each_step_of_the_atomic_write(tmp_path, monkeypatch, instant):
    """A Ctrl-C at the instants between the folder operations of the atomic write (the temporary
    folder just made, its removal after a failure, the old report just moved aside for the new one)
    ends in KeyboardInterrupt and leaves the old report or the whole new one, and nothing else."""
    out = tmp_path / "rep"
    before = _existing_report(out)

    def write(params, params_source, tmp, *args):
        (tmp / "report.json").write_text('{"new": true}')
        (tmp / "report.md").write_text("# new")
        if instant == "folder removed":
            raise RuntimeError("failed after it started writing")
        return {"new": True}

    monkeypatch.setattr(report_module, "_write", write)
    if instant == "folder made":
        _ctrl_c_after(monkeypatch, Path, "mkdir", lambda path, *args: ".partial-" in path.name)
    elif instant == "folder removed":
        _ctrl_c_after(monkeypatch, os, "unlink")  # inside shutil.rmtree, after its first file
    else:
        _ctrl_c_after(monkeypatch, Path, "rename", lambda path, target: path == out)
    # Ctrl-C as a command meets it (an earlier test's import of dask_jobqueue.runner replaces it)
    handler = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            report_module.run_report(out=out, progress=False, engines=())
    finally:
        signal.signal(signal.SIGINT, handler)
    assert [p.name for p in tmp_path.iterdir()] == ["rep"]
    after = {p.name: p.read_text() for p in out.iterdir()}
    assert after == ({"report.json": '{"new": true}', "report.md": "# new"} if instant == "old report moved aside"
                     else before)


def test_refuses_to_replace_other_folders_before_any_work(tmp_path, monkeypatch):
    monkeypatch.setattr(report_module, "Paminsa", None)  # any work would fail with a TypeError
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="not a paminsa report folder"):
        report_module.run_report(out=tmp_path, progress=False)
    with pytest.raises(NotADirectoryError):
        report_module.run_report(out=tmp_path / "notes.txt", progress=False)
    with pytest.raises(ValueError, match="map_resolution"):
        report_module.run_report(out=tmp_path / "r", map_resolution=1, progress=False)
    with pytest.raises(ValueError, match="unknown engine"):
        report_module.run_report(out=tmp_path / "r", engines=("adams",), progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "report.json").write_text("{}")  # a report folder, but the current one
    monkeypatch.chdir(tmp_path / "r")
    for out in (".", tmp_path):
        with pytest.raises(IsADirectoryError, match="current folder"):
            report_module.run_report(out=out, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "r"]


def test_exudyn_section_matches_its_engine(report):
    """The EXUDYN section's numbers are the engine's agreement along the paper-like trajectory:
    ≤ 1e-4 of each peak outside the jerk windows at 1 ms, second order in the step."""
    if not _has("exudyn"):
        pytest.skip("exudyn not installed: pip install -e '.[exudyn]'")
    out, numbers = report
    ex = numbers["exudyn"]
    one, half = ex["runs"][0], ex["runs"][1]
    assert one["dt_s"] == 1e-3 and half["dt_s"] == 5e-4
    assert max(one["relative_error_outside_windows"]) <= 1e-4
    assert min(np.array(one["relative_error_outside_windows"]) / half["relative_error_outside_windows"]) >= 3
    md = (out / "report.md").read_text()
    assert "## EXUDYN" in md and "exudyn_validation.png" in md


def test_cli_report_takes_the_files_limits(tmp_path, monkeypatch, params):
    """``paminsa report --params FILE`` times the cycle with the file's [limits] table, named as such;
    without one, with the assumed limits."""
    with pytest.raises(TypeError, match=r"limits must be a paminsa_pin\.ActuatorLimits"):
        report_module.run_report(out=tmp_path / "x", limits=(1, 2), progress=False)  # type: ignore[arg-type]
    assert not (tmp_path / "x").exists()
    seen: dict = {}

    def fake(p, out, **kwargs):
        seen.clear()
        seen.update(kwargs)
        return {"files": {}}

    monkeypatch.setattr(report_module, "run_report", fake)
    from paminsa_pin import cli

    plain = tmp_path / "plain.toml"
    params.to_toml(plain)
    assert cli.main(["report", "--params", str(plain), "--out", str(tmp_path / "r")]) == 0
    assert seen["limits"] == pp.ActuatorLimits.default() and seen["limits_source"] is None
    mine = pp.ActuatorLimits(effort=(50.0, 50.0, 50.0, 800.0), speed=(8.0, 8.0, 8.0, 1.5))
    limited = tmp_path / "limited.toml"
    limited.write_text(plain.read_text() + "\n" + mine.to_toml_string())
    assert cli.main(["report", "--params", str(limited), "--out", str(tmp_path / "r")]) == 0
    assert seen["limits"] == mine and seen["limits_source"] == f"[limits] of {limited}"
