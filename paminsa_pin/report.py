"""The main job: the whole analysis of one design, as figures, a JSON of numbers and report.md."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from . import simulation, trajectory
from .balancing import balance
from .geometry import regular_region_poses
from .maps import static_torque_map
from .geometry import NOMINAL_POSE
from .robot import Paminsa
from .paper import PaperModel
from .parameters import PaminsaParameters
from .plots import default_vmax, efforts_figure, torque_map_figure
from .validate import comparison_figure, run_validation
from .visualize import Viewer

#: the specification's second reference pose S (x, y, θ, z), m and rad
REFERENCE_POSE = np.array([0.05, -0.03, np.pi / 3, -0.3])
BALANCING_OPTIONS = (("joint7", None), ("B3", 0.05), ("B3", 0.10), ("B8", 0.10))


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a − b| per actuator relative to the actuator's peak |b|, over all actuators."""
    return float(np.max(np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0)))


def run_report(params: PaminsaParameters | None = None, out: str | Path = "report", *,
               map_resolution: int = 200, progress: bool = True, with_mujoco: bool | None = None) -> dict:
    """Run every analysis and write its files into ``out``; return the numbers (SI units).

    Files: ``report.md``, ``report.json``, ``fig3_unbalanced.png``, ``fig3_balanced.png``,
    ``fig6_7_dynamics.png``, ``animation.html`` and, with MuJoCo installed,
    ``mujoco_validation.png``.
    """
    params = params or PaminsaParameters.paper()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    steps = ["model", "statics", "balancing", "maps", "dynamics", "replay", "animation", "mujoco"]
    bar = tqdm(steps, desc="paminsa report", disable=not progress)
    numbers: dict = {"parameters": params.to_dict()}
    files: dict[str, str] = {}

    bar.set_postfix_str("model"); robot = Paminsa(params)  # noqa: E702
    numbers["model"] = robot.summary()
    numbers["inverse_geometry"] = {
        "H0": {"pose": NOMINAL_POSE.tolist(), "q_a": robot.inverse_geometry(NOMINAL_POSE).tolist()},
        "S": {"pose": REFERENCE_POSE.tolist(), "q_a": robot.inverse_geometry(REFERENCE_POSE).tolist()},
    }
    bar.update()

    bar.set_postfix_str("statics")
    paper = PaperModel(params)
    poses = np.vstack([NOMINAL_POSE, REFERENCE_POSE])
    tau_pin, tau_paper = robot.static_torques(poses), paper.static_torques(poses)
    numbers["statics"] = {
        name: {"pinocchio": tau_pin[i].tolist(), "paper": tau_paper[i].tolist()} for i, name in enumerate(("H0", "S"))
    }
    bar.update()

    bar.set_postfix_str("balancing")
    check = regular_region_poses(params, 500, seed=1)
    balanced = {}  # key -> the balanced machine
    for option, d in BALANCING_OPTIONS:
        bp = balance(params, option, d)
        key = option if d is None else f"{option}@{d:g}"
        balanced[key] = Paminsa(bp)
        tau = balanced[key].static_torques(check)
        numbers.setdefault("balancing", {})[key] = {
            "option": option, "d_m": d, "mass_per_leg_kg": bp.counterweights[0].mass,
            "added_mass_kg": bp.counterweight_mass, "max_abs_tau_M1_M3_Nm": float(np.abs(tau[:, :3]).max()),
            "M4_force_N": float(tau[:, 3].mean()), "M4_force_spread_N": float(np.ptp(tau[:, 3])),
        }  # fmt: skip
    tau = robot.static_torques(check)
    numbers["unbalanced"] = {
        "max_abs_tau_M1_M3_Nm": float(np.abs(tau[:, :3]).max()),
        "M4_force_range_N": [float(tau[:, 3].min()), float(tau[:, 3].max())],
    }
    bar.update()

    bar.set_postfix_str("maps")
    maps = {}
    for label, machine in (("unbalanced", robot), ("balanced", balanced["joint7"])):
        maps[label] = static_torque_map(np.pi / 3, -0.3, resolution=map_resolution, robot=machine, progress=False)
    vmax = default_vmax(maps["unbalanced"])  # one colour scale for both maps
    for label, tmap in maps.items():
        path = out / f"fig3_{label}.png"
        torque_map_figure(tmap, f"Static input torques ({label}), θ = 60°, z = −0.3 m", vmax=vmax, path=path)
        files[f"fig3_{label}"] = path.name
        numbers.setdefault("maps", {})[label] = {
            "max_abs_tau_Nm": [tmap.max_abs(j) for j in range(3)], "valid_fraction": float(tmap.valid.mean()),
        }  # fmt: skip
    bar.update()

    bar.set_postfix_str("dynamics")
    traj = trajectory.paper_like(params)
    tau_id = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau_pc = paper.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    tau_pp = PaperModel(params, corrected=False).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    numbers["dynamics"] = {
        "duration_s": traj.duration, "samples": len(traj), "peak_linear_acceleration_mps2": traj.peak_linear_acceleration,
        "peak_abs_effort": np.abs(tau_id).max(axis=0).tolist(),
        "rel_diff_paper_corrected": _rel(tau_pc, tau_id), "rel_diff_paper_printed": _rel(tau_pp, tau_id),
    }  # fmt: skip
    bar.update()

    bar.set_postfix_str("replay")
    q0, v0, _ = robot.state(traj.pose[0])
    efforts = simulation.trajectory_efforts(robot, traj, 2.0, 1e-3)  # exact, at every RK4 stage
    sim = simulation.simulate(robot, efforts, (q0, v0), 2.0, 1e-3)
    ref = robot.inverse_geometry(traj.at(sim.t)[0])
    err = sim.q_a - ref
    numbers["replay"] = {
        "duration_s": 2.0, "dt_s": 1e-3, "max_abs_q_a_error": float(np.abs(err).max()),
        "max_closure_residual_m": float(sim.closure_residual.max()),
        "max_abs_energy_error_J": float(np.abs(sim.energy_error).max()),
    }  # fmt: skip
    path = out / "fig6_7_dynamics.png"
    efforts_figure(
        traj.t, {"Pinocchio (RNEA, closed loop)": tau_id, "paper, corrected": tau_pc, "paper, as printed": tau_pp},
        error=err, error_t=sim.t, title="Efforts along the paper-like trajectory (1 m/s² peak), replay error below",
        path=path,
    )
    files["fig6_7_dynamics"] = path.name
    bar.update()

    bar.set_postfix_str("animation")
    with Viewer(robot) as viewer:
        viewer.play(traj, efforts=tau_id)
        files["animation"] = viewer.save_html(out / "animation.html").name
    bar.update()

    bar.set_postfix_str("mujoco")
    if with_mujoco is None:
        try:
            import mujoco  # noqa: F401

            with_mujoco = True
        except ImportError:
            with_mujoco = False
    if with_mujoco:
        results = run_validation(robot, traj, with_pd=False)
        numbers["mujoco"] = results.summary()
        files["mujoco_validation"] = comparison_figure(results, out / "mujoco_validation.png").name
    bar.update()
    bar.close()

    numbers["files"] = files
    (out / "report.json").write_text(json.dumps(numbers, indent=2))
    (out / "report.md").write_text(_markdown(numbers))
    return numbers


def _fmt(v, digits: int = 6) -> str:
    """A number for the tables; round-off below 1e-12 (efforts, angles at symmetric poses) is 0."""
    return "0" if abs(v) < 1e-12 else f"{v:.{digits}g}"


def _markdown(n: dict) -> str:
    m, st, dy, rp = n["model"], n["statics"], n["dynamics"], n["replay"]
    lines = [
        "# PAMINSA report",
        "",
        "Arakelian, Guégan, Briot, DETC2005-84679, computed with paminsa-pin (SI units).",
        "",
        "## Model",
        "",
        "| bodies | joints | nq | nv | closures | closure rows | independent rows | mobility | total mass [kg] |",
        "|---|---|---|---|---|---|---|---|---|",
        f"| {m['bodies']} | {m['joints']} | {m['nq']} | {m['nv']} | {m['closures']} | {m['closure_rows']} | "
        f"{m['independent_rows']} | {m['mobility']} | {_fmt(m['total_mass_kg'])} |",
        "",
        "## Inverse geometry and static efforts",
        "",
        "| pose | q_a (θ1, θ2, θ3 [rad], Z [m]) | τ_st Pinocchio [N·m ×3, N] | τ_st paper [N·m ×3, N] |",
        "|---|---|---|---|",
    ]
    for name in ("H0", "S"):
        ig = n["inverse_geometry"][name]
        lines.append(
            f"| {name} {tuple(round(x, 4) for x in ig['pose'])} | {', '.join(_fmt(x) for x in ig['q_a'])} | "
            f"{', '.join(_fmt(x) for x in st[name]['pinocchio'])} | {', '.join(_fmt(x) for x in st[name]['paper'])} |"
        )
    u = n["unbalanced"]
    lines += [
        "",
        "## Balancing (paper eqs. (7)–(8)), 500 random poses",
        "",
        f"Unbalanced: max |τ1..3| = {_fmt(u['max_abs_tau_M1_M3_Nm'])} N·m, "
        f"M4 force from {_fmt(u['M4_force_range_N'][0])} to {_fmt(u['M4_force_range_N'][1])} N.",
        "",
        "| option | d [m] | mass per leg [kg] | max abs τ1..3 [N·m] | M4 force [N] | M4 spread [N] |",
        "|---|---|---|---|---|---|",
    ]
    for key, b in n["balancing"].items():
        lines.append(
            f"| {b['option']} | {b['d_m'] if b['d_m'] is not None else '—'} | {_fmt(b['mass_per_leg_kg'], 5)} | "
            f"{b['max_abs_tau_M1_M3_Nm']:.2e} | {_fmt(b['M4_force_N'])} | {b['M4_force_spread_N']:.1e} |"
        )
    lines += [
        "",
        "## Torque maps (paper Fig. 3, θ = 60°, z = −0.3 m)",
        "",
        "![unbalanced](fig3_unbalanced.png)",
        "",
        "![balanced](fig3_balanced.png)",
        "",
        "## Dynamics along the paper-like trajectory (paper Figs. 6–7)",
        "",
        f"Duration {_fmt(dy['duration_s'], 4)} s, {dy['samples']} samples, peak linear acceleration "
        f"{_fmt(dy['peak_linear_acceleration_mps2'], 10)} m/s².",
        "",
        "| | M1 [N·m] | M2 [N·m] | M3 [N·m] | M4 [N] |",
        "|---|---|---|---|---|",
        "| peak abs effort | " + " | ".join(_fmt(x, 5) for x in dy["peak_abs_effort"]) + " |",
        "",
        f"Paper model vs Pinocchio (largest error relative to each actuator's peak): corrected "
        f"{dy['rel_diff_paper_corrected']:.2e}, as printed {dy['rel_diff_paper_printed']:.2e}.",
        "",
        f"Forward replay (RK4, dt = 1 ms, 2 s, exact efforts at every stage): max |q_a error| "
        f"{rp['max_abs_q_a_error']:.2e}, closure residual ≤ {rp['max_closure_residual_m']:.1e} m, "
        f"energy balance error ≤ {rp['max_abs_energy_error_J']:.1e} J.",
        "",
        "![dynamics](fig6_7_dynamics.png)",
        "",
        "The animation: [animation.html](animation.html) (self-contained, opens without a server).",
    ]
    if "mujoco" in n:
        mj = n["mujoco"]
        lines += ["", "## MuJoCo cross-validation (the role ADAMS plays in the paper)", ""]
        rel = ", ".join(f"{x:.1e}" for x in mj["inverse_dynamics_relative_error"])
        err = ", ".join(f"{x:.1e}" for x in mj["replay_max_error"])
        lines += [
            "| comparison | M1 | M2 | M3 | M4 |",
            "|---|---|---|---|---|",
            f"| MuJoCo mj_inverse projected vs ours, relative ({mj['inverse_dynamics_samples']} samples) | "
            + rel.replace(", ", " | ") + " |",
            f"| MuJoCo replay ({mj['replay_feedback']} feedback, h = {mj['replay_timestep_s']:g} s), "
            "max abs q_a error [rad, m] | " + err.replace(", ", " | ") + " |",
            "",
            f"MJCF read back by Pinocchio: mass matrix max abs difference "
            f"{mj['mass_matrix_max_abs_difference']:.1e} (scale {mj['mass_matrix_scale']:.3g}); closure "
            f"violation during the replay ≤ {mj['replay_closure_violation_m']:.1e} m.",
        ]
        lines += ["", "![mujoco](mujoco_validation.png)"]
    return "\n".join(lines) + "\n"
