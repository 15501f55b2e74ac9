"""The main job: the whole analysis of one design as an engineering note — ``report.md``, a
self-contained ``report.html``, the figures, the animation and ``report.json`` (the numbers).

The folder is written atomically: everything goes into a hidden sibling folder that replaces
``out`` only once the report is complete; an error or Ctrl-C leaves ``out`` as it was.

Optional engines (MuJoCo today) are entries of :data:`ENGINES`: a function
``(robot, trajectory, folder) -> EngineSection`` that writes its figure into ``folder`` and returns
its numbers, the blocks of its section and any curves for the efforts figure. An engine runs when
its module is installed; otherwise its section says it was skipped and why. Adding another
(e.g. ``paminsa_pin.exudyn_engine``) is one function and one entry.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import secrets
import shutil
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from . import cycle, dexterity, simulation, trajectory, wrench
from ._interrupts import deferred_interrupts
from .balancing import balance
from .document import Block, Figure, Paragraph, Table, to_html, to_markdown
from .exceptions import InfeasibleTaskError, ParameterError
from .geometry import NOMINAL_POSE, REGULAR_REGION, regular_region_poses
from .limits import ActuatorLimits
from .maps import TorqueMap, dexterity_map, static_torque_map
from .paper import PaperModel
from .parameters import PaminsaParameters
from .plots import (
    ACTUATORS,
    default_vmax,
    dexterity_map_figure,
    efforts_figure,
    map_extrema,
    plot_cycle_efforts,
    shaking_figure,
    torque_map_figure,
)
from .report_note import MAP_TITLES, EngineSection, build_document, pct
from .robot import Paminsa
from .visualize import Viewer

#: the specification's second reference pose S (x, y, θ, z), m and rad
REFERENCE_POSE = np.array([0.05, -0.03, np.pi / 3, -0.3])
BALANCING_OPTIONS = (("joint7", None), ("B3", 0.05), ("B3", 0.10), ("B8", 0.10))
#: the name of the paper's parameter set in the report
PAPER_SET = "the paper's Appendix-4 set, typos corrected (PaminsaParameters.paper())"
#: static M1–M3 torques below this are round-off (the bound of the balancing tests), N·m
ROUND_OFF_NM = 1e-9
#: the random poses of the regular region used for the statics and balancing checks
CHECK_POSES, CHECK_SEED = 500, 1
#: the Fig.-3 slice (rad, m) and the half-width of its central square, m
MAP_THETA, MAP_Z, MAP_SQUARE = np.pi / 3, -0.3, 0.15
REPLAY_DURATION, REPLAY_DT = 2.0, 1e-3  # s
#: the dexterity maps' slices (θ rad, z m), their largest resolution, and the GCI's draws and seed
DEXTERITY_SLICES = ((0.0, MAP_Z), (MAP_THETA, MAP_Z))
DEXTERITY_RESOLUTION, GCI_SAMPLES, GCI_SEED = 100, 10000, 0


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest |a − b| per actuator relative to the actuator's peak |b|, (4,)."""
    return np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0)


# ---------------------------------------------------------------------------- optional engines
def _mujoco_section(robot: Paminsa, traj, folder: Path) -> EngineSection:
    from .validate import comparison_figure, run_validation

    results = run_validation(robot, traj, with_pd=False)
    mj = results.summary()
    comparison_figure(results, folder / "mujoco_validation.png")
    idr, rep = results.inverse_dynamics, results.replay
    rows = [
        ((f"MuJoCo `mj_inverse`, projected with its own constraint Jacobian, vs ours "
         f"({mj['inverse_dynamics_samples']} samples): largest |Δτ| / peak |τ|"),
         *(pct(x) for x in mj["inverse_dynamics_relative_error"])),
        ((f"MuJoCo replay driven by our efforts ({'open loop' if mj['replay_feedback'] == 'none' else 'PD'}, "
          "RK4, "
         f"h = {mj['replay_timestep_s']:g} s, {rep.t[-1]:g} s): max |q_a − q_a,ref| [rad, rad, rad, m]"),
         *(f"{x:.1e}" for x in mj["replay_max_error"])),
    ]  # fmt: skip
    blocks: list[Block] = [
        Paragraph("MuJoCo plays the role ADAMS plays in the paper: an independent engine reading the same "
                  "machine (exported as MJCF, `paminsa mjcf`), whose loops are closed by equality "
                  "constraints."),
        Table(("comparison", *ACTUATORS), rows,
              caption="MuJoCo against paminsa-pin along the paper-like trajectory."),
        Paragraph("The MJCF model read back by Pinocchio: mass matrix max |ΔM| = "
                  f"{mj['mass_matrix_max_abs_difference']:.1e} (kg·m², kg; largest entry "
                  f"{mj['mass_matrix_scale']:.3g}); closure violation during the replay ≤ "
                  f"{mj['replay_closure_violation_m']:.1e} m."),
        Figure("mujoco_validation.png", "Top: efforts of M1–M4 along the paper-like trajectory, paminsa-pin "
               "(lines) and MuJoCo's projected inverse dynamics (markers), N·m for M1–M3 and N for M4. "
               "Bottom: the error of MuJoCo's open-loop replay driven by our efforts, rad (θ1–θ3) and m (Z), "
               "log scale.",
               alt="MuJoCo validation"),
    ]  # fmt: skip
    return EngineSection(mj, blocks, efforts={"MuJoCo mj_inverse (projected)": (idr.t, idr.mujoco)},
                         errors={f"MuJoCo replay (RK4, h = {rep.timestep:g} s)": (rep.t, rep.error)})


def _exudyn_section(robot: Paminsa, traj, folder: Path) -> EngineSection:
    from . import exudyn_engine

    results = exudyn_engine.validation_runs(robot, traj)  # 1 ms and 0.5 ms
    ex = exudyn_engine.summary(results)
    exudyn_engine.validation_figure(results, folder / "exudyn_validation.png")
    rows = [
        ((f"dt = {r['dt_s'] * 1e3:g} ms: largest |Δτ| / peak |τ| outside the {ex['window_s'] * 1e3:g}-ms windows "
          "after each departure and arrival"), *(pct(x) for x in r["relative_error_outside_windows"]))
        for r in ex["runs"]
    ] + [
        (f"dt = {r['dt_s'] * 1e3:g} ms: the same inside those windows (the quintic's jerk jumps there)",
         *(pct(x) for x in r["relative_error_in_windows"]))
        for r in ex["runs"]
    ]  # fmt: skip
    blocks: list[Block] = [
        Paragraph(f"{ex['engine']} redoes the paper's own validation the ADAMS way: absolute coordinates, hard "
                  "constraints (the " f"{ex['closure_rows']} independent closure rows), an index-3 DAE solved by "
                  f"generalized-α (ρ∞ = {ex['spectral_radius']:g}, Newton tolerance {ex['newton_tolerance']:g}); "
                  "motion drivers impose q_a(t) of the trajectory on M1–M4 and their reactions are the efforts."),
        Table(("comparison", *ACTUATORS), rows,
              caption="EXUDYN's imposed-motion efforts against paminsa-pin's inverse dynamics along the "
                      "paper-like trajectory (error relative to each actuator's peak effort)."),
        Figure("exudyn_validation.png", "Top: efforts of M1–M4 along the paper-like trajectory, paminsa-pin "
               "(lines) and EXUDYN's motion-driver reactions at dt = 1 ms (markers), N·m for M1–M3 and N for M4. "
               "Bottom: their difference relative to each actuator's peak at dt = 1 ms and 0.5 ms (log scale); "
               "shaded, the 5 ms after each departure and arrival, where the quintic's jerk jumps.",
               alt="EXUDYN validation"),
    ]  # fmt: skip
    a0 = results.agreements[0]
    return EngineSection(ex, blocks,
                         efforts={f"EXUDYN motion drivers (dt = {a0.run.settings.dt * 1e3:g} ms)": (a0.run.t,
                                                                                                    a0.run.tau)})


#: the optional engines: key → (section title, the module it needs, the pip extra, the function).
#: Each runs when its module imports (or when named in ``run_report(engines=...)``); otherwise its
#: section says it was skipped and why.
ENGINES = {
    "mujoco": ("MuJoCo cross-validation (the role of ADAMS in the paper)", "mujoco", "mujoco",
               _mujoco_section),
    "exudyn": ("EXUDYN: the paper's ADAMS check redone with motion drivers", "exudyn", "exudyn",
               _exudyn_section),
}


def _installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


# ---------------------------------------------------------------------------- the atomic folder
def _check_out(out: Path) -> None:
    """Refuse an ``out`` that the report would wrongly replace (before any work)."""
    cwd = Path.cwd().resolve()
    if out.resolve() == cwd or out.resolve() in cwd.parents:
        raise IsADirectoryError(21, "is the current folder or contains it, and the report replaces its folder "
                                    "as a whole: choose another folder", str(out))
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(20, "exists and is not a folder", str(out))
    if out.is_dir() and any(out.iterdir()) and not (out / "report.json").exists():
        raise FileExistsError(17, "exists, is not empty and is not a paminsa report folder (no report.json); "
                                  "it would be replaced: choose another folder", str(out))


@contextlib.contextmanager
def _atomic_folder(out: Path):
    """A hidden sibling folder of ``out`` to write into, renamed onto ``out`` when the block ends
    and removed if it raises. Ctrl-C is held while the folder is made, renamed or removed, so an
    interrupt at any instant leaves the old folder or the new one, and no temporary folder."""
    tmp = out.with_name(f".{out.name}.partial-{secrets.token_hex(4)}")
    made = False
    try:
        with deferred_interrupts():
            tmp.mkdir()
            made = True
        yield tmp
        with deferred_interrupts():
            _replace(tmp, out)
    except BaseException:
        if made:
            with deferred_interrupts():
                shutil.rmtree(tmp, ignore_errors=True)
        raise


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
               engines: tuple[str, ...] | None = None, limits: ActuatorLimits | None = None,
               limits_source: str | None = None) -> dict:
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
    limits : ActuatorLimits, optional
        The motors' effort and speed limits of the Adept cycle; default: the assumed motors,
        ``ActuatorLimits.default()`` (docs/cycle-time.md).
    limits_source : str, optional
        Where the limits come from, named in the report; default: the assumed motors, or
        "given in Python" for other limits.

    Notes
    -----
    Files: ``report.md``, ``report.html`` (self-contained), ``report.json``, ``fig3_*.png``,
    ``fig6_7_dynamics.png``, ``cycle_efforts.png``, ``shaking.png``, ``dexterity_map.png``,
    ``animation.html`` and each engine's figure.
    """
    params = params or PaminsaParameters.paper()
    if params_source is None:
        params_source = PAPER_SET if params == PaminsaParameters.paper() else "a set given in Python"
    if isinstance(map_resolution, bool) or not isinstance(map_resolution, (int, np.integer)) \
            or map_resolution < 2:
        raise ValueError(f"map_resolution must be an integer ≥ 2, got {map_resolution!r}")
    if limits is not None and not isinstance(limits, ActuatorLimits):
        raise TypeError(f"limits must be a paminsa_pin.ActuatorLimits, got {type(limits).__name__}")
    if limits_source is None:
        limits_source = ("the assumed motors, ActuatorLimits.default() (docs/cycle-time.md)"
                         if limits is None or limits == ActuatorLimits.default() else "given in Python")
    limits = ActuatorLimits.default() if limits is None else limits
    unknown = set(engines or ()) - set(ENGINES)
    if unknown:
        raise ValueError(f"unknown engine(s) {sorted(unknown)}; known: {sorted(ENGINES)}")
    out = Path(out).resolve()
    _check_out(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with _atomic_folder(out) as tmp:
        return _write(params, params_source, tmp, map_resolution, progress, engines, limits, limits_source)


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


def _shaking_numbers(peaks: wrench.ShakingPeaks, mass: float) -> dict:
    return {
        "moving_mass_kg": mass,
        "peak_horizontal_force_N": peaks.horizontal_force,
        "peak_horizontal_component_N": float(peaks.component_peaks[:2].max()),
        "peak_vertical_force_N": peaks.vertical_force,
        "peak_moment_Nm": peaks.moment,
        "peak_vertical_moment_Nm": peaks.vertical_moment,
        "peak_components": peaks.component_peaks.tolist(),
        "peak_times_s": dict(peaks.times),
    }


def _cycle_numbers(machines: dict, limits: ActuatorLimits, limits_source: str, folder: Path) -> tuple[dict, dict]:
    """The Adept cycle of every machine by both timings, no payload, no dwell, and the figure of
    the first machine's time-optimal efforts against the limits: ``(numbers, files)``."""
    out: dict = {"limits": limits.to_dict(), "limits_source": limits_source, "results": {}}
    files: dict = {}
    for label, machine in machines.items():
        out["results"][label] = {}
        for method in cycle.METHODS:
            try:
                result = cycle.adept_cycle_time(machine, limits, method=method)
            except InfeasibleTaskError as exc:
                out["results"][label][method] = {"error": str(exc)}
                continue
            out["results"][label][method] = result.summary()
            if not files and method == "time_optimal":
                files["cycle_efforts"] = "cycle_efforts.png"
                plot_cycle_efforts(result, folder / files["cycle_efforts"])
    out["files"] = dict(files)
    return out, files


def _machine_at_work(machines: dict, folder: Path, map_resolution: int, limits: ActuatorLimits,
                     limits_source: str) -> tuple[dict, dict]:
    """The Adept cycle times, the shaking wrench of every machine along its paper-like
    trajectory, the dexterity maps and the GCI of the first: ``(numbers, files)``."""
    out: dict = {"shaking": {}}
    out["cycle"], files = _cycle_numbers(machines, limits, limits_source, folder)
    curves, arrival = {}, 0.0
    for label, machine in machines.items():
        traj = trajectory.paper_like(machine.params)
        peaks = wrench.peak_shaking(machine, traj)
        out["shaking"][label] = _shaking_numbers(peaks, machine.total_mass)
        curves[f"{MAP_TITLES[label]}, {machine.total_mass:.4g} kg"] = (peaks.t, peaks.wrench)
        arrival = traj.duration
    files["shaking"] = "shaking.png"
    shaking_figure(curves, "Shaking wrench on the base along the paper-like trajectory", folder / files["shaking"],
                   arrival=arrival)
    robot = next(iter(machines.values()))
    L = dexterity.characteristic_length(robot.params)
    L_iso, pose_iso = dexterity.isotropic_length(robot)
    gci = dexterity.global_conditioning_index(robot, GCI_SAMPLES, GCI_SEED)
    res = min(map_resolution, DEXTERITY_RESOLUTION)
    dmaps = [dexterity_map(theta, z, resolution=res, robot=robot) for theta, z in DEXTERITY_SLICES]
    out["dexterity"] = {
        "length_m": L, "isotropic_length_m": L_iso, "isotropic_pose": pose_iso.tolist(),
        "gci": gci.value, "gci_standard_error": gci.standard_error, "gci_samples": gci.samples,
        "gci_seed": gci.seed, "map_resolution": res,
        "maps": [{"theta_rad": m.theta, "z_m": m.z, "min": m.extrema()[0], "max": m.extrema()[1],
                  "valid_fraction": float(m.valid.mean())} for m in dmaps],
    }  # fmt: skip
    files["dexterity_map"] = "dexterity_map.png"
    dexterity_map_figure(dmaps, f"Dexterity κ⁻¹ of the actuation Jacobian, L = R_pl = {L:g} m",
                         folder / files["dexterity_map"],
                         note="κ⁻¹ does not depend on z (the horizontal block does not, the carriage's is 1/k).")
    return out, files


def _write(params, params_source, folder: Path, map_resolution, progress, engines, limits, limits_source) -> dict:
    steps = ["model", "statics", "balancing", "maps", "dynamics", "at work", "engines", "replay", "animation",
             "report"]
    bar = tqdm(steps, desc="paminsa report", disable=not progress)
    n: dict = {"params_source": params_source, "parameters": params.to_dict(),
               "map_resolution": map_resolution,
               "round_off_Nm": ROUND_OFF_NM, "map_square_m": MAP_SQUARE}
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
        name: {"pinocchio": tau_pin[i].tolist(), "paper": tau_paper[i].tolist()}
        for i, name in enumerate(("H0", "S"))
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
        added = bp.counterweights[0]
        if added is None:  # balance() puts the same counterweight on every leg
            raise RuntimeError(f"balance(option={option!r}, d={d}) left leg 1 without a counterweight")
        n.setdefault("balancing", {})[key] = {
            "option": option, "d_m": d, "mass_per_leg_kg": added.mass,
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
        note = (f"All |τ_st| of M1–M3 ≤ {max(n['maps'][label]['max_abs_tau_Nm']):.1e} N·m: round-off, the "
                f"machine is balanced (drawn on a {'shared' if live else 'fixed'} ±{vmax:.3g} N·m scale)."
                if n["maps"][label]["round_off"] else
                f"Colours clipped at ±{vmax:.3g} N·m (arrows on the colour bar); the true extrema inside the "
                "boundary are printed under each panel.")  # fmt: skip
        n["maps"][label]["colour_bound_Nm"] = vmax
        path = folder / f"fig3_{label}.png"
        torque_map_figure(tmap, f"Static input torques, {MAP_TITLES[label]}, θ = 60°, z = −0.3 m", vmax=vmax,
                          path=path, note=note)
        files[f"fig3_{label}"] = path.name
    bar.update()

    bar.set_postfix_str("dynamics")
    traj = trajectory.paper_like(params)
    tau_id = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau_pc = paper.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau_pp = PaperModel(params, corrected=False).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    n["dynamics"] = {
        "duration_s": traj.duration, "samples": len(traj),
        "peak_linear_acceleration_mps2": traj.peak_linear_acceleration,
        "start_pose": traj.pose[0].tolist(), "end_pose": traj.pose[-1].tolist(),
        "peak_abs_effort": np.abs(tau_id).max(axis=0).tolist(),
        "rel_diff_paper_corrected": float(_rel(tau_pc, tau_id).max()),
        "rel_diff_paper_printed": float(_rel(tau_pp, tau_id).max()),
        "rel_diff_paper_printed_per_actuator": _rel(tau_pp, tau_id).tolist(),
    }  # fmt: skip
    bar.update()

    bar.set_postfix_str("at work")
    n["machine_at_work"], at_work_files = _machine_at_work(machines, folder, map_resolution, limits, limits_source)
    files.update(at_work_files)
    bar.update()

    bar.set_postfix_str("engines")
    sections: dict[str, EngineSection | str] = {}  # key -> EngineSection, or the reason it was skipped
    for key, (_, module, extra, run) in ENGINES.items():
        if engines is not None and key not in engines:
            sections[key] = "not requested (`run_report(engines=...)`)"
        elif not _installed(module):
            sections[key] = f"the `{module}` module is not installed (`pip install paminsa-pin[{extra}]`)"
        else:
            section = run(robot, traj, folder)
            sections[key] = section
            n[key] = section.summary
    n["engines_skipped"] = {k: v for k, v in sections.items() if isinstance(v, str)}
    bar.update()

    bar.set_postfix_str("replay")
    q0, v0, _ = robot.state(traj.pose[0])
    # the exact efforts at every RK4 stage
    efforts = simulation.trajectory_efforts(robot, traj, REPLAY_DURATION, REPLAY_DT)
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
              "paper's model, as "
              "printed": PaperModel(params, corrected=False).inverse_dynamics(*state)}  # fmt: skip
    errors = {f"Pinocchio replay (RK4, dt = {REPLAY_DT * 1e3:g} ms)": (sim.t, err)}
    for s in sections.values():
        if isinstance(s, EngineSection):
            curves.update(s.efforts)
            errors.update(s.errors)
    path = folder / "fig6_7_dynamics.png"
    efforts_figure(sim.t, curves, error=errors, arrival=traj.duration, t_end=REPLAY_DURATION, path=path,
                   title="Efforts of M1–M4 along the paper-like trajectory (top); forward replay errors "
                         "(bottom)")
    files["fig6_7_dynamics"] = path.name
    bar.update()

    bar.set_postfix_str("animation")
    # quiet: the live server's URL would be dead once the report is written
    with contextlib.redirect_stdout(io.StringIO()), Viewer(robot) as viewer:
        viewer.play(traj, efforts=tau_id)
        files["animation"] = viewer.save_html(folder / "animation.html").name
    bar.update()

    bar.set_postfix_str("report")
    for s in sections.values():
        if isinstance(s, EngineSection):
            files.update({f.file.removesuffix(".png"): f.file for f in s.blocks if isinstance(f, Figure)})
    n["files"] = {**files, "report": "report.md", "html": "report.html"}
    doc = build_document(n, params, {k: (*ENGINES[k][:2], s) for k, s in sections.items()})
    (folder / "report.json").write_text(json.dumps(n, indent=2))
    (folder / "report.md").write_text(to_markdown(doc))
    (folder / "report.html").write_text(to_html(doc, folder))
    bar.update()
    bar.close()
    return n


