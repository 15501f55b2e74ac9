"""The ``paminsa`` command: a thin layer over the API.

Exit status: 0 success; 2 usage error (bad arguments, unparsable pose); 1 domain error (pose out
of the workspace, singular configuration, invalid parameters). Errors print one line.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np

from . import trajectory
from .balancing import balance
from .description import build_description
from .exceptions import PaminsaError
from .export import to_mjcf
from .geometry import regular_region_poses
from .geometry import NOMINAL_POSE
from .robot import Paminsa
from .paper import PaperModel
from .parameters import COUNTERWEIGHT_LOCATIONS, PaminsaParameters
from .statics import Payload

_UNITS = {
    "length": {"": 1.0, "m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "angle": {"": 1.0, "rad": 1.0, "deg": np.pi / 180, "°": np.pi / 180},
}
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-z°]*)\s*$")


class UsageError(Exception):
    """A command-line usage error (exit status 2)."""


def parse_quantity(text: str, kind: str) -> float:
    """A number with an optional unit: lengths m/cm/mm, angles rad/deg/°; returns SI (m, rad)."""
    match = _QUANTITY.match(text)
    if not match or match.group(2) not in _UNITS[kind]:
        units = ", ".join(u for u in _UNITS[kind] if u)
        raise UsageError(f"cannot read {text.strip()!r} as a {kind} (a number, optionally with {units})")
    return float(match.group(1)) * _UNITS[kind][match.group(2)]


def parse_pose(values: list[str]) -> np.ndarray:
    """``x y theta z`` (m, m, rad, m; units accepted where written: 60deg, -300mm)."""
    if len(values) != 4:
        raise UsageError(f"a pose is 4 values 'x y theta z', got {len(values)}")
    kinds = ("length", "length", "angle", "length")
    return np.array([parse_quantity(v, k) for v, k in zip(values, kinds)])


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2
        raise UsageError(message)


def _robot(args):

    return Paminsa(_params(args))


def _params(args):

    return PaminsaParameters.from_toml(args.params) if args.params else PaminsaParameters.paper()


def _emit(args, data: dict, text: str) -> None:
    print(json.dumps(data, indent=2) if args.json else text)


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"


def cmd_ik(args):
    robot, pose = _robot(args), parse_pose(args.pose)
    qa = robot.inverse_geometry(pose)
    _emit(args, {"pose": pose.tolist(), "q_a": qa.tolist(), "units": {"q_a": ["rad", "rad", "rad", "m"]}},
          f"pose (x, y, θ, z) = {_vec(pose)} [m, m, rad, m]\nq_a (θ1, θ2, θ3, Z) = {_vec(qa)} [rad, rad, rad, m]")


def cmd_statics(args):

    robot, pose = _robot(args), parse_pose(args.pose)
    payload = Payload(mass=args.payload_mass, offset=tuple(args.payload_offset)) if args.payload_mass else None
    tau = robot.static_torques(pose, payload=payload)
    data = {"pose": pose.tolist(), "static_torques": tau.tolist(), "units": ["N·m", "N·m", "N·m", "N"]}
    text = f"static efforts (M1, M2, M3 [N·m], M4 [N]) = {_vec(tau)}"
    if payload is None:
        paper = PaperModel(robot.params).static_torques(pose)
        data["paper_static_torques"] = paper.tolist()
        text += f"\npaper's static model            = {_vec(paper)}"
    _emit(args, data, text)


def cmd_balance(args):

    params = _params(args)
    balanced = balance(params, args.option, args.d)
    tau = Paminsa(balanced).static_torques(regular_region_poses(params, 200, seed=3))
    cw = balanced.counterweights[0]
    data = {"option": args.option, "d": args.d, "mass_per_leg": cw.mass, "added_mass": balanced.counterweight_mass,
            "max_abs_tau_M1_M3": float(np.abs(tau[:, :3]).max()), "M4_force": float(tau[:, 3].mean())}
    if args.out:
        balanced.to_toml(args.out)
        data["written"] = str(args.out)
    _emit(args, data, f"counterweight {args.option}{'' if args.d is None else f' at d = {args.d} m'}: "
          f"{cw.mass:.6g} kg per leg ({balanced.counterweight_mass:.6g} kg added)\n"
          f"over 200 random poses: max |τ1..3| = {data['max_abs_tau_M1_M3']:.2e} N·m, "
          f"M4 force = {data['M4_force']:.6g} N" + (f"\nwritten {args.out}" if args.out else ""))


def _trajectory(args, params):

    return trajectory.load_waypoints(args.trajectory, params) if args.trajectory else trajectory.paper_like(params)


def cmd_dynamics(args):

    robot = _robot(args)
    traj = _trajectory(args, robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    paper = PaperModel(robot.params).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    rel = float(np.max(np.abs(paper - tau).max(0) / np.maximum(np.abs(tau).max(0), 1e-300)))
    data = {"duration": traj.duration, "samples": len(traj), "peak_abs_effort": np.abs(tau).max(0).tolist(),
            "paper_rel_diff": rel}
    if args.out:
        header = "t,x,y,theta,z,tau1,tau2,tau3,f4"
        np.savetxt(args.out, np.column_stack([traj.t, traj.pose, tau]), delimiter=",", header=header, comments="")
        data["written"] = str(args.out)
    _emit(args, data, f"trajectory: {traj.duration:.4g} s, {len(traj)} samples\n"
          f"peak |effort| (M1, M2, M3 [N·m], M4 [N]) = {_vec(data['peak_abs_effort'])}\n"
          f"paper model vs Pinocchio: {rel:.2e} of the peak")


def cmd_view(args):
    from .visualize import Viewer

    robot = _robot(args)
    with Viewer(robot, url=args.url) as viewer:
        if args.trajectory:
            viewer.play(_trajectory(args, robot.params), efforts=True)
        else:
            viewer.display(parse_pose(args.pose) if args.pose else NOMINAL_POSE)
        if args.html:
            print(f"written {viewer.save_html(args.html)}")
        if args.seconds:
            import time

            time.sleep(args.seconds)


def cmd_urdf(args):

    desc = build_description(_params(args))
    if args.out:
        urdf, sidecar = desc.write(args.out)
        print(f"written {urdf} and {sidecar}")
    else:
        sys.stdout.write(desc.urdf)


def cmd_mjcf(args):

    text = to_mjcf(_params(args))
    if args.out:
        Path(args.out).write_text(text)
        print(f"written {args.out}")
    else:
        sys.stdout.write(text)


def cmd_report(args):
    from .report import run_report

    numbers = run_report(_params(args), args.out, params_source=args.params, map_resolution=args.resolution,
                         progress=not args.json)
    files = [str(Path(args.out) / f) for f in numbers["files"].values()]
    _emit(args, numbers, "written:\n  " + "\n  ".join(files))


def build_parser() -> argparse.ArgumentParser:
    common = _Parser(add_help=False)
    common.add_argument("--params", metavar="FILE.toml", help="machine parameters (default: the paper's set)")
    common.add_argument("--json", action="store_true", help="machine-readable output, SI units")
    parser = _Parser(prog="paminsa", description="Statics and dynamics of the PAMINSA parallel manipulator.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pose_help = "platform pose x y theta z (m, m, rad, m; units accepted: 60deg, -300mm)"

    p = sub.add_parser("report", parents=[common], help="the main job: the whole analysis into a folder")
    p.add_argument("--out", default="report", help="output folder (default: report)")
    p.add_argument("--resolution", type=int, default=200, help="torque-map grid points per axis")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("ik", parents=[common], help="inverse geometric model")
    p.add_argument("pose", nargs=4, help=pose_help)
    p.set_defaults(func=cmd_ik)
    p = sub.add_parser("statics", parents=[common], help="static efforts at a pose")
    p.add_argument("pose", nargs=4, help=pose_help)
    p.add_argument("--payload-mass", type=float, default=0.0, help="payload point mass, kg")
    p.add_argument("--payload-offset", type=float, nargs=3, default=(0.0, 0.0, 0.0), help="its offset, m")
    p.set_defaults(func=cmd_statics)
    p = sub.add_parser("balance", parents=[common], help="counterweights that cancel the M1-M3 static torques")
    p.add_argument("--option", choices=COUNTERWEIGHT_LOCATIONS, default="joint7")
    p.add_argument("--d", type=float, default=None, help="distance beyond the joint, m (B3, B8)")
    p.add_argument("--out", help="write the balanced parameters as TOML")
    p.set_defaults(func=cmd_balance)
    p = sub.add_parser("dynamics", parents=[common], help="efforts along a trajectory")
    p.add_argument("--trajectory", help="waypoints file (CSV x,y,theta,z[,dwell] or TOML)")
    p.add_argument("--out", help="write the samples and efforts as CSV")
    p.set_defaults(func=cmd_dynamics)
    p = sub.add_parser("view", parents=[common], help="meshcat viewer")
    p.add_argument("--pose", nargs=4, help=pose_help)
    p.add_argument("--trajectory", help="waypoints file to animate")
    p.add_argument("--html", help="save a self-contained page of the scene")
    p.add_argument("--url", help="attach to a running meshcat server (its zmq url, tcp://127.0.0.1:6000)")
    p.add_argument("--seconds", type=float, default=0.0, help="keep the server this long before closing")
    p.set_defaults(func=cmd_view)
    p = sub.add_parser("urdf", parents=[common], help="the URDF and closure sidecar for the parameters")
    p.add_argument("--out", help="folder to write paminsa.urdf and paminsa.yaml (default: URDF to stdout)")
    p.set_defaults(func=cmd_urdf)
    p = sub.add_parser("mjcf", parents=[common], help="the MuJoCo model (MJCF) for the parameters")
    p.add_argument("--out", help="file to write (default: stdout)")
    p.set_defaults(func=cmd_mjcf)
    return parser


def _protect_negative(argv: list[str]) -> list[str]:
    """Let '-300mm' or '-0.3' be values, not options (argparse only knows plain numbers)."""
    return [" " + a if re.match(r"^-(\d|\.\d)", a) else a for a in argv]


def main(argv: list[str] | None = None) -> int:
    argv = _protect_negative(sys.argv[1:] if argv is None else list(argv))
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        args.func(args)  # values keep _protect_negative's leading space: parse_quantity allows it
    except UsageError as exc:
        print(f"paminsa: usage error: {exc}", file=sys.stderr)
        return 2
    except PaminsaError as exc:
        print(f"paminsa: error: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:  # NaN or malformed values reaching the API
        print(f"paminsa: usage error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file to read that is not there, a folder that cannot be written
        print(f"paminsa: usage error: cannot access {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
