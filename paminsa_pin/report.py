"""The main job: the whole analysis of one design as an engineering note — ``report.md``, a
self-contained ``report.html``, the figures, the animation and ``report.json`` (the numbers).

The folder is written atomically: everything goes into a hidden sibling folder that replaces
``out`` only once the report is complete; an error or Ctrl-C leaves ``out`` as it was.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import secrets
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from . import simulation, trajectory
from .balancing import balance
from .document import Document, Figure, Heading, Page, Paragraph, Table, to_html, to_markdown
from .exceptions import ParameterError
from .geometry import REGULAR_REGION, regular_region_poses
from .maps import TorqueMap, static_torque_map
from .model import NOMINAL_POSE, Paminsa
from .paper import PaperModel
from .parameters import INERTIAS, LENGTHS, MASSES, PaminsaParameters
from .plots import ACTUATORS, default_vmax, efforts_figure, map_extrema, torque_map_figure
from .visualize import Viewer

#: the specification's second reference pose S (x, y, θ, z), m and rad
REFERENCE_POSE = np.array([0.05, -0.03, np.pi / 3, -0.3])
BALANCING_OPTIONS = (("joint7", None), ("B3", 0.05), ("B3", 0.10), ("B8", 0.10))
#: the name of the paper's parameter set in the report
PAPER_SET = "the paper's Appendix-4 set (typos corrected; PaminsaParameters.paper())"
#: static M1–M3 torques below this are round-off (the bound of the balancing tests), N·m
ROUND_OFF_NM = 1e-9
#: the random poses of the regular region used for the statics and balancing checks
CHECK_POSES, CHECK_SEED = 500, 1
#: the Fig.-3 slice (rad, m) and the half-width of its central square, m
MAP_THETA, MAP_Z, MAP_SQUARE = np.pi / 3, -0.3, 0.15
REPLAY_DURATION, REPLAY_DT = 2.0, 1e-3  # s
UNITS = ("N·m", "N·m", "N·m", "N")


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest |a − b| per actuator relative to the actuator's peak |b|, (4,)."""
    return np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0)


def _fmt(v, digits: int = 6) -> str:
    """A number for the tables; round-off below 1e-12 (efforts, angles at symmetric poses) is 0."""
    return "0" if abs(v) < 1e-12 else f"{v:.{digits}g}"


def _pct(ratio: float) -> str:
    """A ratio as a percentage (3 significant digits; tiny ones in scientific notation)."""
    return f"{100 * ratio:.3g} %" if ratio >= 1e-4 else f"{100 * ratio:.1e} %"


def _degrees(rad: float) -> str:
    return f"{np.degrees(rad):.4g}°"


def _pose(p) -> str:
    return f"x = {_fmt(p[0], 4)} m, y = {_fmt(p[1], 4)} m, θ = {_degrees(p[2])}, z = {_fmt(p[3], 4)} m"


REGION_TEXT = (
    f"|x|, |y| ≤ {REGULAR_REGION[0][1]:g} m, |θ| ≤ {_degrees(REGULAR_REGION[2][1])}, "
    f"z ∈ [{REGULAR_REGION[3][0]:g}, {REGULAR_REGION[3][1]:g}] m"
)


# ---------------------------------------------------------------------------- optional engines
@dataclass
class EngineSection:
    """What an optional engine adds to the report: its numbers (``report.json``), the blocks of
    its section, and curves drawn into the efforts figure (label → (t [s], (K, 4) array))."""

    summary: dict
    blocks: list
    efforts: dict = field(default_factory=dict)
    errors: dict = field(default_factory=dict)


def _mujoco_section(robot: Paminsa, traj, folder: Path) -> EngineSection:
    from .validate import comparison_figure, run_validation

    results = run_validation(robot, traj, with_pd=False)
    mj = results.summary()
    comparison_figure(results, folder / "mujoco_validation.png")
    idr, rep = results.inverse_dynamics, results.replay
    rows = [
        ((f"MuJoCo `mj_inverse`, projected with its own constraint Jacobian, vs ours "
         f"({mj['inverse_dynamics_samples']} samples): largest |Δτ| / peak |τ|"),
         *(_pct(x) for x in mj["inverse_dynamics_relative_error"])),
        ((f"MuJoCo replay driven by our efforts ({'open loop' if mj['replay_feedback'] == 'none' else 'PD'}, RK4, "
         f"h = {mj['replay_timestep_s']:g} s, {rep.t[-1]:g} s): max |q_a − q_a,ref| [rad, rad, rad, m]"),
         *(f"{x:.1e}" for x in mj["replay_max_error"])),
    ]  # fmt: skip
    blocks = [
        Paragraph("MuJoCo plays the role ADAMS plays in the paper: an independent engine reading the same machine "
                  "(exported as MJCF, `paminsa mjcf`), whose loops are closed by equality constraints."),
        Table(("comparison", *ACTUATORS), rows, caption="MuJoCo against paminsa-pin along the paper-like trajectory."),
        Paragraph(f"The MJCF model read back by Pinocchio: mass matrix max |ΔM| = "
                  f"{mj['mass_matrix_max_abs_difference']:.1e} (kg·m², kg; largest entry {mj['mass_matrix_scale']:.3g}); closure "
                  f"violation during the replay ≤ {mj['replay_closure_violation_m']:.1e} m."),
        Figure("mujoco_validation.png", "Top: efforts of M1–M4 along the paper-like trajectory, paminsa-pin (lines) "
               "and MuJoCo's projected inverse dynamics (markers), N·m for M1–M3 and N for M4. Bottom: the "
               "error of MuJoCo's open-loop replay driven by our efforts, rad (θ1–θ3) and m (Z), log scale.",
               alt="MuJoCo validation"),
    ]  # fmt: skip
    return EngineSection(mj, blocks, efforts={"MuJoCo mj_inverse (projected)": (idr.t, idr.mujoco)},
                         errors={f"MuJoCo replay (RK4, h = {rep.timestep:g} s)": (rep.t, rep.error)})


#: the optional engines: key → (section title, the module it needs, the pip extra, the function).
#: Each runs when its module imports (or when named in ``run_report(engines=...)``); otherwise its
#: section says it was skipped and why.
ENGINES = {
    "mujoco": ("MuJoCo cross-validation (the role of ADAMS in the paper)", "mujoco", "mujoco", _mujoco_section),
}


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


# ---------------------------------------------------------------------------- the atomic folder
def _check_out(out: Path) -> None:
    """Refuse an ``out`` that the report would wrongly replace (before any work)."""
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(20, "exists and is not a folder", str(out))
    if out.is_dir() and any(out.iterdir()) and not (out / "report.json").exists():
        raise FileExistsError(17, "exists, is not empty and is not a paminsa report folder (no report.json); "
                                  "it would be replaced: choose another folder", str(out))


def _replace(tmp: Path, out: Path) -> None:
    """Rename ``tmp`` onto ``out``; an existing ``out`` is moved aside first and removed last."""
    if not out.exists():
        tmp.rename(out)
        return
    old = tmp.with_name(tmp.name + ".old")
    out.rename(old)
    try:
        tmp.rename(out)
    except BaseException:
        old.rename(out)
        raise
    shutil.rmtree(old)


def run_report(params: PaminsaParameters | None = None, out: str | Path = "report", *,
               params_source: str | None = None, map_resolution: int = 200, progress: bool = True,
               engines: tuple[str, ...] | None = None) -> dict:
    """Run every analysis and write the report folder ``out``; return the numbers (SI units).

    Parameters
    ----------
    params : PaminsaParameters, optional
        The machine (default: the paper's set). It is reported as given: a balanced set stays
        balanced, its counterweights are never balanced again.
    out : str or Path
        The report folder. It is written atomically (a hidden sibling folder renamed onto it at
        the end); an existing report folder is replaced, any other non-empty folder is refused.
    params_source : str, optional
        How the parameters were obtained, named in the report (e.g. the TOML file name; default:
        the paper's Appendix-4 set, or "given in Python").
    map_resolution : int
        Grid points per axis of the Fig.-3 maps (≥ 2).
    progress : bool
        Show a progress bar.
    engines : tuple of str, optional
        Optional engines to run (keys of :data:`ENGINES`); default: every one installed.

    Files: ``report.md``, ``report.html`` (self-contained), ``report.json``, ``fig3_*.png``,
    ``fig6_7_dynamics.png``, ``animation.html`` and each engine's figure.
    """
    params = params or PaminsaParameters.paper()
    if params_source is None:
        params_source = PAPER_SET if params == PaminsaParameters.paper() else "a parameter set given in Python"
    if isinstance(map_resolution, bool) or not isinstance(map_resolution, (int, np.integer)) or map_resolution < 2:
        raise ValueError(f"map_resolution must be an integer ≥ 2, got {map_resolution!r}")
    unknown = set(engines or ()) - set(ENGINES)
    if unknown:
        raise ValueError(f"unknown engine(s) {sorted(unknown)}; known: {sorted(ENGINES)}")
    out = Path(out)
    _check_out(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial-{secrets.token_hex(4)}")
    tmp.mkdir()
    try:
        numbers = _write(params, params_source, tmp, map_resolution, progress, engines)
        _replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return numbers


# ---------------------------------------------------------------------------- the analyses
def _statics_check(machine: Paminsa, poses: np.ndarray) -> dict:
    tau = machine.static_torques(poses)
    return {
        "max_abs_tau_Nm": np.abs(tau[:, :3]).max(axis=0).tolist(),
        "max_abs_tau_M1_M3_Nm": float(np.abs(tau[:, :3]).max()),
        "M4_force_range_N": [float(tau[:, 3].min()), float(tau[:, 3].max())],
        "M4_force_spread_N": float(np.ptp(tau[:, 3])),
    }


def _map_numbers(tmap: TorqueMap) -> dict:
    X, Y = np.meshgrid(tmap.x, tmap.y)
    square = (np.abs(X) <= MAP_SQUARE) & (np.abs(Y) <= MAP_SQUARE) & tmap.valid
    return {
        "extrema_Nm": map_extrema(tmap).tolist(),
        "max_abs_tau_Nm": [tmap.max_abs(j) for j in range(3)],
        "max_abs_tau_central_square_Nm": [float(np.abs(tmap.tau[..., j].data[square]).max()) if square.any()
                                          else float("nan") for j in range(3)],
        "valid_fraction": float(tmap.valid.mean()),
    }  # fmt: skip


def _write(params, params_source, folder: Path, map_resolution, progress, engines) -> dict:
    steps = ["model", "statics", "balancing", "maps", "dynamics", "engines", "replay", "animation", "report"]
    bar = tqdm(steps, desc="paminsa report", disable=not progress)
    n: dict = {"params_source": params_source, "parameters": params.to_dict(), "map_resolution": map_resolution}
    files: dict[str, str] = {}

    bar.set_postfix_str("model")
    robot = Paminsa(params)
    n["model"] = robot.summary()
    n["inverse_geometry"] = {
        "H0": {"pose": NOMINAL_POSE.tolist(), "q_a": robot.inverse_geometry(NOMINAL_POSE).tolist()},
        "S": {"pose": REFERENCE_POSE.tolist(), "q_a": robot.inverse_geometry(REFERENCE_POSE).tolist()},
    }
    bar.update()

    bar.set_postfix_str("statics")
    paper = PaperModel(params)
    poses = np.vstack([NOMINAL_POSE, REFERENCE_POSE])
    tau_pin, tau_paper = robot.static_torques(poses), paper.static_torques(poses)
    n["statics"] = {
        name: {"pinocchio": tau_pin[i].tolist(), "paper": tau_paper[i].tolist()} for i, name in enumerate(("H0", "S"))
    }
    bar.update()

    bar.set_postfix_str("balancing")
    check = regular_region_poses(params, CHECK_POSES, seed=CHECK_SEED)
    n["check_poses"] = {"region": [list(r) for r in REGULAR_REGION], "count": CHECK_POSES, "seed": CHECK_SEED}
    n["as_given"] = {**_statics_check(robot, check), "counterweight_mass_kg": params.counterweight_mass}
    n["as_given"]["balanced"] = n["as_given"]["max_abs_tau_M1_M3_Nm"] <= ROUND_OFF_NM
    base = params.replace(counterweights=(None, None, None))
    has_cw = params.counterweight_mass > 0
    base_robot = Paminsa(base) if has_cw else robot
    if has_cw:
        n["without_counterweights"] = _statics_check(base_robot, check)
    balanced = {}  # key -> the balanced machine
    for option, d in BALANCING_OPTIONS:
        key = option if d is None else f"{option}@{d:g}"
        try:
            bp = balance(params, option, d)  # replaces any counterweight of params
        except ParameterError as exc:
            n.setdefault("balancing", {})[key] = {"option": option, "d_m": d, "error": str(exc)}
            continue
        balanced[key] = Paminsa(bp)
        n.setdefault("balancing", {})[key] = {
            "option": option, "d_m": d, "mass_per_leg_kg": bp.counterweights[0].mass,
            "added_mass_kg": bp.counterweight_mass, **_statics_check(balanced[key], check),
        }  # fmt: skip
    bar.update()

    bar.set_postfix_str("maps")
    machines = {"as_given": robot}
    if n["as_given"]["balanced"] and has_cw:
        machines["without_counterweights"] = base_robot
    elif not n["as_given"]["balanced"] and "joint7" in balanced:
        machines["balanced"] = balanced["joint7"]
    maps = {label: static_torque_map(MAP_THETA, MAP_Z, resolution=map_resolution, robot=m, progress=False)
            for label, m in machines.items()}  # fmt: skip
    n["maps"] = {label: _map_numbers(tmap) for label, tmap in maps.items()}
    for label in maps:
        n["maps"][label]["round_off"] = max(n["maps"][label]["max_abs_tau_Nm"]) <= ROUND_OFF_NM
    live = [default_vmax(maps[k]) for k in maps if not n["maps"][k]["round_off"]]
    vmax = max(live) if live else 1.0  # one colour scale for every map; fixed when all are round-off
    for label, tmap in maps.items():
        note = (f"All |τ_st| of M1–M3 ≤ {max(n['maps'][label]['max_abs_tau_Nm']):.1e} N·m: round-off, the machine "
                f"is balanced (drawn on a {'shared' if live else 'fixed'} ±{vmax:.3g} N·m scale)."
                if n["maps"][label]["round_off"] else
                f"Colours clipped at ±{vmax:.3g} N·m (arrows on the colour bar); the true extrema inside the "
                "boundary are printed under each panel.")  # fmt: skip
        n["maps"][label]["colour_bound_Nm"] = vmax
        path = folder / f"fig3_{label}.png"
        torque_map_figure(tmap, f"Static input torques, {_MAP_TITLES[label]}, θ = 60°, z = −0.3 m", vmax=vmax,
                          path=path, note=note)
        files[f"fig3_{label}"] = path.name
    bar.update()

    bar.set_postfix_str("dynamics")
    traj = trajectory.paper_like(params)
    tau_id = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau_pc = paper.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau_pp = PaperModel(params, corrected=False).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    n["dynamics"] = {
        "duration_s": traj.duration, "samples": len(traj), "peak_linear_acceleration_mps2": traj.peak_linear_acceleration,
        "start_pose": traj.pose[0].tolist(), "end_pose": traj.pose[-1].tolist(),
        "peak_abs_effort": np.abs(tau_id).max(axis=0).tolist(),
        "rel_diff_paper_corrected": float(_rel(tau_pc, tau_id).max()),
        "rel_diff_paper_printed": float(_rel(tau_pp, tau_id).max()),
        "rel_diff_paper_printed_per_actuator": _rel(tau_pp, tau_id).tolist(),
    }  # fmt: skip
    bar.update()

    bar.set_postfix_str("engines")
    sections = {}  # key -> EngineSection, or the reason it was skipped
    for key, (_, module, extra, run) in ENGINES.items():
        if engines is not None and key not in engines:
            sections[key] = "not requested (`run_report(engines=...)`)"
        elif not _installed(module):
            sections[key] = f"the `{module}` module is not installed (`pip install paminsa-pin[{extra}]`)"
        else:
            sections[key] = run(robot, traj, folder)
            n[key] = sections[key].summary
    n["engines_skipped"] = {k: v for k, v in sections.items() if isinstance(v, str)}
    bar.update()

    bar.set_postfix_str("replay")
    q0, v0, _ = robot.state(traj.pose[0])
    efforts = simulation.trajectory_efforts(robot, traj, REPLAY_DURATION, REPLAY_DT)  # exact, at every RK4 stage
    sim = simulation.simulate(robot, efforts, (q0, v0), REPLAY_DURATION, REPLAY_DT)
    err = sim.q_a - robot.inverse_geometry(traj.at(sim.t)[0])
    moving = sim.t <= traj.duration
    n["replay"] = {
        "duration_s": REPLAY_DURATION, "dt_s": REPLAY_DT, "max_abs_q_a_error": float(np.abs(err).max()),
        "max_abs_q_a_error_until_arrival": float(np.abs(err[moving]).max()),
        "max_closure_residual_m": float(sim.closure_residual.max()),
        "max_abs_energy_error_J": float(np.abs(sim.energy_error).max()),
    }  # fmt: skip
    state = traj.at(sim.t)  # the motion, then the final pose held at rest
    curves = {"Pinocchio (closed-loop RNEA)": robot.inverse_dynamics(*state),
              "paper's model, corrected": paper.inverse_dynamics(*state),
              "paper's model, as printed": PaperModel(params, corrected=False).inverse_dynamics(*state)}  # fmt: skip
    errors = {f"Pinocchio replay (RK4, dt = {REPLAY_DT * 1e3:g} ms)": (sim.t, err)}
    for s in sections.values():
        if isinstance(s, EngineSection):
            curves.update(s.efforts)
            errors.update(s.errors)
    path = folder / "fig6_7_dynamics.png"
    efforts_figure(sim.t, curves, error=errors, arrival=traj.duration, t_end=REPLAY_DURATION, path=path,
                   title="Efforts of M1–M4 along the paper-like trajectory (top); forward replay errors (bottom)")
    files["fig6_7_dynamics"] = path.name
    bar.update()

    bar.set_postfix_str("animation")
    with contextlib.redirect_stdout(io.StringIO()), Viewer(robot) as viewer:  # no live-server URL: it dies here
        viewer.play(traj, efforts=tau_id)
        files["animation"] = viewer.save_html(folder / "animation.html").name
    bar.update()

    bar.set_postfix_str("report")
    for key, s in sections.items():
        if isinstance(s, EngineSection):
            files.update({f.file.removesuffix(".png"): f.file for f in s.blocks if isinstance(f, Figure)})
    n["files"] = {**files, "report": "report.md", "html": "report.html"}
    doc = _document(n, params, sections)
    (folder / "report.json").write_text(json.dumps(n, indent=2))
    (folder / "report.md").write_text(to_markdown(doc))
    (folder / "report.html").write_text(to_html(doc, folder))
    bar.update()
    bar.close()
    return n


_MAP_TITLES = {"as_given": "the machine as given", "balanced": "balanced with 3 × joint-7 counterweights",
               "without_counterweights": "the machine with its counterweights removed"}  # fmt: skip


# ---------------------------------------------------------------------------- the note
_PARAMETER_MEANING = {
    "k": ("–", "magnification of the pantographs"),
    "R_b": ("m", "radius of the circle of the three actuator axes (base)"),
    "R_pl": ("m", "radius of the platform's attachment points P6"),
    "l_B1": ("m", "B1, part of the M4 carriage (enters no formula)"),
    "l_B2": ("m", "B2, vertical on the actuator axis, joint 2 → joint 3"),
    "l_B3": ("m", "B3, full length 7 → 3 → 4 (l_B8 = l_B3)"),
    "l_B4": ("m", "B4, full length 9 → 4 → 5 (l_B7 = l_B4 / k)"),
    "l_B5": ("m", "B5, vertical, joint 5 → joint 6 on the platform"),
    "l_B10": ("m", "B10, the rotating link of M_k that carries the guide of slider 8"),
    "m_pl": ("kg", "platform"),
    "I_B2": ("kg·m²", "B2 about the vertical"),
    "I_B10": ("kg·m²", "B10 about the vertical"),
    "I_pl": ("kg·m²", "platform about the vertical"),
    "g": ("m/s²", "gravity, along −z"),
}


def _parameter_rows(params: PaminsaParameters) -> list[tuple[str, ...]]:
    rows = []
    for name in ("k", *LENGTHS, *MASSES, *INERTIAS, "g"):
        if name in _PARAMETER_MEANING:
            unit, meaning = _PARAMETER_MEANING[name]
        elif name.startswith("m_B"):
            unit, meaning = "kg", f"bar B{name[3:]}"
        elif name.startswith("m"):
            unit, meaning = "kg", f"point mass of joint {name[1:]}"
        else:
            bar, axis = name[2:].rsplit("_", 1)
            unit, meaning = "kg·m²", f"{bar} about its centre of mass, {'its own axis' if axis == 'XX' else 'transverse'}"
        rows.append((f"`{name}`", f"{getattr(params, name):.6g}", unit, meaning))
    rows += [("`l_B7` (derived)", f"{params.l_B7:.6g}", "m", "B7, 8 → 7, = l_B4 / k"),
             ("`l_B8` (derived)", f"{params.l_B8:.6g}", "m", "B8, 8 → 9, = l_B3")]  # fmt: skip
    return rows


def _definitions() -> list:
    return [
        Heading("Definitions"),
        Paragraph(
            "**The machine.** The PAMINSA (Arakelian, Guégan, Briot, ASME IDETC 2005, DETC2005-84679) is a 4-dof "
            "parallel manipulator: a platform hangs from three legs, each a pantograph of magnification k in a "
            "vertical plane that a rotating actuator turns about a vertical axis, and one vertical linear "
            "actuator lifts the three pantographs' inner ends together. World frame: origin at the centre of "
            "the base, z up, gravity along −z, z = 0 at the height of the joint-8 guides (the platform hangs below)."
        ),
        Paragraph(
            "**Pose** p = (x, y, θ, z): the platform centre (its centre of mass), m, and its rotation about the "
            "vertical, rad (degrees where marked °). **Actuated coordinates** q_a = (θ1, θ2, θ3, Z): θ_k the "
            "angle of rotating actuator M_k about +z (rad, 0 at H0), Z the height of the vertical actuator (m)."
        ),
        Paragraph(
            "**M1, M2, M3**: the rotating actuators of legs 1–3 (coordinates θ1, θ2, θ3; efforts are torques, "
            "N·m). **M4**: the vertical linear actuator shared by the three legs (coordinate Z; its effort is a "
            "force, N). Efforts follow M q̈ + h = τ: the torque/force the actuators apply along +q_a."
        ),
        Paragraph(
            f"**H0** = (0, 0, 0, −0.3): the nominal (home) pose, x = y = 0 m, θ = 0°, z = −0.3 m. **S** = "
            f"(0.05, −0.03, π/3, −0.3): the specification's second reference pose, {_pose(REFERENCE_POSE)}."
        ),
        Paragraph(
            "**τ_st**: the static efforts, the actuator efforts that hold the machine at rest at a pose against "
            "gravity, τ_st = ∂V/∂q_a along the closed loops (V the potential energy). They are computed here by "
            "Pinocchio (Jacobian-transpose map of the tree's gravity torques) and by the paper's own analytic model."
        ),
        Paragraph(
            f"**Regular test region**: {REGION_TEXT} (`geometry.REGULAR_REGION`); every pose of it is reachable from H0. The "
            f"{CHECK_POSES} random poses of the checks are uniform draws of it (seed {CHECK_SEED}) with the "
            "Jacobian's condition number ≤ 1e4. A maximum over random poses is a sample maximum: another sample "
            "gives another value, and the torques grow near z = −0.2 m, where a pantograph approaches folding."
        ),
        Paragraph(
            "**Balanced**: the legs load M1–M3 only through one coefficient of the potential energy (the paper's "
            "M_p2, eqs. (7)–(8)); a machine is statically balanced when M_p2 = 0, and then τ_st of M1–M3 vanishes "
            f"at every pose and the M4 force is constant. Here a machine is reported balanced when max |τ_st| of "
            f"M1–M3 over the random poses is ≤ {ROUND_OFF_NM:g} N·m (round-off)."
        ),
    ]


def _statics_blocks(n: dict) -> list:
    rows = []
    for name in ("H0", "S"):
        ig, st = n["inverse_geometry"][name], n["statics"][name]
        rows.append((name, _pose(ig["pose"]),
                     ", ".join(_fmt(x) for x in ig["q_a"][:3]) + f" rad; {_fmt(ig['q_a'][3])} m",
                     ", ".join(_fmt(x) for x in st["pinocchio"][:3]) + f" N·m; {_fmt(st['pinocchio'][3])} N",
                     ", ".join(_fmt(x) for x in st["paper"][:3]) + f" N·m; {_fmt(st['paper'][3])} N"))  # fmt: skip
    return [
        Heading("Inverse geometry and static efforts at H0 and S"),
        Table(("pose", "p = (x, y, θ, z)", "q_a = (θ1, θ2, θ3; Z)", "τ_st Pinocchio (M1, M2, M3; M4)",
               "τ_st paper's model (M1, M2, M3; M4)"), rows,
              caption="The closed-form inverse geometry and the static efforts of the machine as given, by "
                      "Pinocchio and by the paper's analytic model (eqs. (1)–(6))."),
    ]  # fmt: skip


def _balancing_blocks(n: dict, params: PaminsaParameters) -> list:
    g, region = n["as_given"], f"the {CHECK_POSES} random poses of the regular test region"
    cw = [c for c in params.counterweights if c is not None]
    cw_text = ("no counterweights" if not cw else
               "counterweights " + "; ".join(f"leg {i + 1}: {c.mass:.5g} kg at {c.location}"
                                             + (f", d = {c.d:g} m" if c.d else "")
                                             for i, c in enumerate(params.counterweights) if c is not None))
    blocks = [Heading("Static balancing (paper eqs. (7)–(8))")]
    if g["balanced"]:
        blocks.append(Paragraph(
            f"**The machine as given is balanced** ({cw_text}): over {region}, max |τ_st| of M1–M3 = "
            f"{g['max_abs_tau_M1_M3_Nm']:.1e} N·m (round-off) and the M4 force is constant, "
            f"{_fmt(g['M4_force_range_N'][0])} N (spread {g['M4_force_spread_N']:.1e} N). Nothing is re-balanced."
        ))
    else:
        blocks.append(Paragraph(
            f"**The machine as given is not balanced** ({cw_text}): over {region}, max |τ_st| of M1, M2, M3 = "
            + ", ".join(f"{x:.4g}" for x in g["max_abs_tau_Nm"]) + " N·m; the M4 force ranges from "
            f"{_fmt(g['M4_force_range_N'][0])} to {_fmt(g['M4_force_range_N'][1])} N."
        ))
    if "without_counterweights" in n:
        w = n["without_counterweights"]
        blocks.append(Paragraph(
            f"For comparison, with its counterweights removed: max |τ_st| of M1–M3 = {w['max_abs_tau_M1_M3_Nm']:.4g} "
            f"N·m, M4 force from {_fmt(w['M4_force_range_N'][0])} to {_fmt(w['M4_force_range_N'][1])} N."
        ))
    rows = []
    for b in n["balancing"].values():
        d = "—" if b["d_m"] is None else f"{b['d_m']:g}"
        if "error" in b:
            rows.append((b["option"], d, "not possible: " + b["error"], "", "", ""))
        else:
            rows.append((b["option"], d, _fmt(b["mass_per_leg_kg"], 5), f"{b['max_abs_tau_M1_M3_Nm']:.1e}",
                         _fmt(b["M4_force_range_N"][0]), f"{b['M4_force_spread_N']:.1e}"))
    base = "its counterweights replaced" if cw else "added to the machine"
    blocks += [
        Table(("option", "d [m]", "mass per leg [kg]", "max |τ_st| M1–M3 [N·m]", "M4 force [N]", "M4 spread [N]"),
              rows, caption=f"The balancing options, each one counterweight per leg ({base}; `pp.balance` never "
                            f"adds to existing counterweights), checked over {region}."),
        Paragraph("Columns: **option** where the counterweight sits — `joint7` a point mass at joint 7, `B3` on bar "
                  "B3 extended beyond joint 7 by **d**, `B8` on bar B8 extended beyond joint 8 by d; **mass per "
                  "leg** the counterweight of each leg; **max |τ_st| M1–M3** the largest static torque of M1–M3 "
                  "left (round-off when balanced); **M4 force** the static force of M4 (its minimum); **M4 "
                  "spread** the maximum minus the minimum of that force over the poses (0 to round-off: constant)."),
    ]  # fmt: skip
    return blocks


def _maps_blocks(n: dict) -> list:
    maps = n["maps"]
    vmax = next(iter(maps.values()))["colour_bound_Nm"]
    res = n.get("map_resolution")
    region_map = ("the singularity-free workspace at θ = 60°, z = −0.3 m connected to the centre: the "
                  "grid x, y ∈ [−0.32, 0.32] m" + (f" ({res} × {res} points)" if res else "")
                  + " minus the poses beyond the black boundary — a type-II (parallel) singularity curve "
                  "where the static torques grow without bound; poses with the Jacobian's condition number "
                  "above 1e4 are left out")  # fmt: skip
    blocks = [Heading("Torque maps (paper Fig. 3)"),
              Paragraph(f"Each map shows τ_st of M1, M2 and M3 over {region_map}.")]
    for label, m in maps.items():
        if m["round_off"]:
            what = (f"All values are round-off (≤ {max(m['max_abs_tau_Nm']):.1e} N·m): the machine is balanced. "
                    "Drawn on " + (f"the same ±{vmax:.3g} N·m scale as the other map." if len(maps) > 1 else
                                   f"a fixed ±{vmax:.3g} N·m scale."))
        else:
            what = (f"Colour scale ±{vmax:.3g} N·m (the 90th percentile of |τ_st| over the map), clipped: the "
                    "arrows of the colour bar mark values beyond it; the true extrema inside the boundary are "
                    "printed under each panel (min, max of M1: " + ", ".join(f"{x:.4g}" for x in m["extrema_Nm"][0])
                    + " N·m).")
        blocks.append(Figure(f"fig3_{label}.png", f"Static input torques τ_st of M1–M3, {_MAP_TITLES[label]}, at "
                             f"θ = 60°, z = −0.3 m, over the workspace inside the black boundary. {what}",
                             alt=f"torque maps, {label}"))  # fmt: skip
    rows = []
    for key, title in (("as_given", "as given"), ("without_counterweights", "counterweights removed")):
        if key in n:
            c = n[key]
            rows.append((f"{title}: {CHECK_POSES} random poses of the regular test region (all θ, z)",
                         *(f"{x:.4g}" for x in c["max_abs_tau_Nm"])))
    for label, m in maps.items():
        rows.append((f"{_MAP_TITLES[label]}: map, whole workspace inside the boundary",
                     *(f"{x:.4g}" for x in m["max_abs_tau_Nm"])))
        rows.append((f"{_MAP_TITLES[label]}: map, part with |x|, |y| ≤ {MAP_SQUARE:g} m",
                     *(f"{x:.4g}" for x in m["max_abs_tau_central_square_Nm"])))
    blocks += [
        Table(("region", "M1 [N·m]", "M2 [N·m]", "M3 [N·m]"), rows,
              caption="Largest |τ_st| of M1–M3, and the region each is taken over. The maps' maxima sit next to "
                      "the singularity curve; the regular test region stays away from it."),
    ]
    return blocks


def _dynamics_blocks(n: dict, sections: dict) -> list:
    dy, rp = n["dynamics"], n["replay"]
    extra = [label for s in sections.values() if isinstance(s, EngineSection) for label in (*s.efforts, *s.errors)]
    per = dy["rel_diff_paper_printed_per_actuator"]
    return [
        Heading("Dynamics along the paper-like trajectory (paper Figs. 6–7)"),
        Paragraph(
            f"The trajectory: rest to rest from {_pose(dy['start_pose'])} to {_pose(dy['end_pose'])}, x, y, θ and z "
            f"moving together with the quintic law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, timed so that the peak linear "
            f"acceleration is {_fmt(dy['peak_linear_acceleration_mps2'], 6)} m/s²: it lasts "
            f"{dy['duration_s']:.4g} s ({dy['samples']} samples at 1 kHz)."
        ),
        Table(("", *(f"{a} [{u}]" for a, u in zip(ACTUATORS, UNITS))),
              [("peak |effort|", *(_fmt(x, 5) for x in dy["peak_abs_effort"])),
               ("paper's model as printed vs Pinocchio", *(_pct(x) for x in per))],
              caption="Peak efforts (Pinocchio, closed-loop RNEA), and the largest difference of the paper's model "
                      "as printed from them, relative to each actuator's peak."),
        Paragraph(
            f"The paper's model corrected (specification §8) agrees with Pinocchio to "
            f"{_pct(dy['rel_diff_paper_corrected'])} of each actuator's peak; as printed it differs by up to "
            f"{_pct(dy['rel_diff_paper_printed'])} (mostly M_p2's repeated line in Appendix 2)."
        ),
        Paragraph(
            f"The forward replay (the role of ADAMS): Pinocchio's constrained forward dynamics, RK4 with dt = "
            f"{rp['dt_s'] * 1e3:g} ms over {rp['duration_s']:g} s, open loop, driven by the exact efforts at every "
            f"stage. Largest |q_a error| {rp['max_abs_q_a_error_until_arrival']:.1e} (rad, m) until arrival, "
            f"{rp['max_abs_q_a_error']:.1e} at {rp['duration_s']:g} s; closure residual ≤ "
            f"{rp['max_closure_residual_m']:.1e} m; energy balance error ≤ {rp['max_abs_energy_error_J']:.1e} J."
        ),
        Figure("fig6_7_dynamics.png", (
            "Top: efforts of M1–M3 (N·m) and M4 (N) along the trajectory: Pinocchio, the paper's model corrected "
            "(on top of it) and as printed. Bottom: |q_a − q_a,ref| of the open-loop forward replay, rad (θ1–θ3) "
            "and m (Z), log scale." + (f" Optional engines' curves: {'; '.join(extra)}." if extra else "")
            + " Both rows share "
            f"the time axis 0–{rp['duration_s']:g} s; the dotted line is the arrival ({dy['duration_s']:.3g} s), "
            "after which the reference holds the final pose at rest and the replay applies its static efforts. "
            "The replay error jumps at arrival: there the quintic's jerk drops to zero, so the efforts' rate has "
            "a kink, and the RK4 step across it loses its order and leaves a small velocity error (it shrinks "
            "5–6× when dt is halved: an integration error, not a model error; the same kink at t = 0 falls on "
            "a step boundary), which the open-loop replay "
            "then carries: the error grows linearly, and the machine is unstable about its motion in open loop "
            "(errors grow like e^{6t}). With sampled efforts use the tracking mode (`reference=traj`)."),
            alt="dynamics"),
        Page("animation.html", "The motion in the meshcat viewer, the bars coloured by the efforts (self-contained "
             "page, opens without a server).", height_px=520),
    ]  # fmt: skip


def _document(n: dict, params: PaminsaParameters, sections: dict) -> Document:
    m = n["model"]
    doc = Document("PAMINSA report")
    doc.add(
        Paragraph(f"Machine: the PAMINSA parallel manipulator (DETC2005-84679). Parameter set: **{n['params_source']}**"
                  + (" — **balanced as given**." if n["as_given"]["balanced"] else ".")
                  + " Computed with paminsa-pin (Pinocchio 4.1); SI units (m, rad, kg, N, N·m, s); angles also in °."),
        *_definitions(),
        Heading("Parameters"),
        Table(("name", "value", "unit", "meaning"), _parameter_rows(params),
              caption=f"Every parameter of the machine ({n['params_source']}); inertias about the centre of mass."),
    )  # fmt: skip
    cws = [(str(i + 1), c.location, f"{c.mass:.6g}", f"{c.d:g}") for i, c in enumerate(params.counterweights)
           if c is not None]  # fmt: skip
    doc.add(Table(("leg", "location", "mass [kg]", "d [m]"), cws, caption="Counterweights of the parameter set.")
            if cws else Paragraph("Counterweights: none."))
    doc.add(
        Heading("Model"),
        Table(("bodies", "joints", "nq", "nv", "closures", "closure rows", "independent rows", "mobility",
               "total mass [kg]"),
              [(str(m["bodies"]), str(m["joints"]), str(m["nq"]), str(m["nv"]), str(m["closures"]),
                str(m["closure_rows"]), str(m["independent_rows"]), str(m["mobility"]), _fmt(m["total_mass_kg"]))],
              caption="The Pinocchio model of the machine."),
        Paragraph("Columns: **bodies**, **joints** of the kinematic tree (URDF); **nq**, **nv** its configuration "
                  "and velocity dimensions; **closures** the point-anchor constraints that close the loops, 3 "
                  "**closure rows** each, of which **independent rows** are linearly independent; **mobility** = "
                  "nv − independent rows, the machine's degrees of freedom; **total mass** of the model's bodies."),
        *_statics_blocks(n), *_balancing_blocks(n, params), *_maps_blocks(n), *_dynamics_blocks(n, sections),
    )  # fmt: skip
    for key, s in sections.items():
        title = ENGINES[key][0]
        if isinstance(s, EngineSection):
            doc.add(Heading(title), Paragraph(f"Included because the `{ENGINES[key][1]}` module is installed."),
                    *s.blocks)
        else:
            doc.add(Heading(title), Paragraph(f"Skipped: {s}."))
    return doc
