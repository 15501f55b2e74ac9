"""The ``paminsa`` command: a thin layer over the API.

Every argument is checked while parsing, before any work starts. Exit status: 0 success (and
the end of ``view``'s serving by Ctrl-C); 2 usage error (bad arguments, unparsable pose, a bare
angle above 2π, a file that cannot be read, an output folder that does not exist); 1 domain error
(pose out of the workspace, singular configuration or other working mode, invalid parameters);
130 interrupted (Ctrl-C). Errors print one line on stderr.

``--json`` (where accepted) prints one object whose ``units`` entry maps each output key to its
SI unit, or to a list of units for a vector; dimensionless ratios have the unit ``"1"``.

A subcommand is one function ``add_<name>(subparsers)`` listed in :data:`SUBCOMMANDS`: it takes
the shared options from :func:`params_option` and :func:`json_option`, checks its values with the
argument types (:func:`input_file`, :func:`output_file`, :func:`output_folder`, :func:`positive`,
...) and sets ``func``, the command run once every argument has been read.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import re
import sys

from ._interrupts import INTERRUPTED as INTERRUPTED  # the exit status of an interrupt, re-exported
from ._interrupts import from_interrupt, interrupts_not_lost, report_interrupt
from .cli_types import (
    UsageError,
    finite,
    grid_points,
    host_address,
    input_file,
    nonnegative,
    output_file,
    output_folder,
    parse_pose,
    port_number,
    positive,
)
from .exceptions import PaminsaError, WorkingModeError
from .parameters import COUNTERWEIGHT_LOCATIONS, PaminsaParameters
from .study.cli import add_parser as add_study
from .study.optimize_cli import add_optimize

# Only the parser's pieces are imported above (the standard library, the argument types, the
# parameters): ``paminsa --help`` and ``--version`` load no numpy, Pinocchio, numba or scipy, and
# each command imports what it uses when it runs (a one-pose ``statics`` skips scipy.ndimage,
# scipy.interpolate, matplotlib, Dask and meshcat). A new subcommand keeps it so: its ``add_``
# function is cheap, and its ``func`` imports the work (:func:`lazy_command`).

#: units of a pose (x, y, θ, z), of the actuated joints (θ1, θ2, θ3, Z) and of the efforts (M1..M4)
POSE_UNITS = ["m", "m", "rad", "m"]
Q_A_UNITS = ["rad", "rad", "rad", "m"]
EFFORT_UNITS = ["N·m", "N·m", "N·m", "N"]


def _zmq_url(text: str) -> str:
    if not text.startswith(("tcp://", "ipc://")):
        raise argparse.ArgumentTypeError(f"must be the zmq url of a running meshcat server "
                                         f"(like tcp://127.0.0.1:6000), got {text!r}")
    return text


class _PoseAction(argparse.Action):
    """Four values ``x y theta z`` parsed into a pose (m, rad) while the arguments are read."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, parse_pose(values))


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit status 2
        raise UsageError(message)


class _VersionAction(argparse.Action):
    """``--version``: the installed distribution's version, read only when asked for."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from ._version import __version__

        print(f"{parser.prog} {__version__}")
        parser.exit()


def lazy_command(module: str, name: str):
    """A subcommand's ``func`` that imports ``name`` from ``module`` (relative to the package, like
    ``".report"``) when the command runs, so that the parser stays cheap to build::

        p.set_defaults(func=lazy_command(".cycle", "cmd_cycle"))
    """

    def run(args):
        return getattr(importlib.import_module(module, __package__), name)(args)

    run.__name__ = run.__qualname__ = name
    return run


# ---------------------------------------------------------------------------------- commands
def _params(args) -> PaminsaParameters:
    return PaminsaParameters.from_toml(args.params) if args.params else PaminsaParameters.paper()


def _robot(args):
    from .robot import Paminsa

    return Paminsa(_params(args))


def _emit(args, data: dict, units: dict, text: str) -> None:
    print(json.dumps({**data, "units": units}, indent=2) if args.json else text)


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"


def cmd_ik(args):
    robot, pose = _robot(args), args.pose
    qa = robot.inverse_geometry(pose, working_mode=args.working_mode)
    _emit(args, {"pose": pose.tolist(), "q_a": qa.tolist()}, {"pose": POSE_UNITS, "q_a": Q_A_UNITS},
          f"pose (x, y, θ, z) = {_vec(pose)} [m, m, rad, m]\n"
          f"q_a (θ1, θ2, θ3, Z) = {_vec(qa)} [rad, rad, rad, m]")


def cmd_statics(args):
    from .paper import PaperModel
    from .statics import Payload

    payload = None
    if args.payload_mass:
        payload = Payload(mass=args.payload_mass, offset=tuple(args.payload_offset))
    robot, pose = _robot(args), args.pose
    tau = robot.static_torques(pose, payload=payload, working_mode=args.working_mode)
    data = {"pose": pose.tolist(), "static_torques": tau.tolist()}
    units = {"pose": POSE_UNITS, "static_torques": EFFORT_UNITS}
    text = f"static efforts (M1, M2, M3 [N·m], M4 [N]) = {_vec(tau)}"
    if payload is None:
        paper = PaperModel(robot.params).static_torques(pose)
        data["paper_static_torques"], units["paper_static_torques"] = paper.tolist(), EFFORT_UNITS
        text += f"\npaper's static model            = {_vec(paper)}"
    _emit(args, data, units, text)


def cmd_balance(args):
    needs_d = args.option in ("B3", "B8")
    if needs_d and args.d is None:
        raise UsageError(f"--option {args.option} needs --d, "
                         f"the counterweight's distance beyond the joint (m)")
    if not needs_d and args.d is not None:
        raise UsageError(f"--d applies to --option B3 or B8 only, not {args.option}")
    params = _params(args)
    import numpy as np

    from .balancing import balance
    from .geometry import regular_region_poses
    from .robot import Paminsa

    balanced = balance(params, args.option, args.d)
    tau = Paminsa(balanced).static_torques(regular_region_poses(params, 200, seed=3))
    cw = balanced.counterweights[0]
    assert cw is not None  # balance() puts one on every leg
    data = {"option": args.option, "d": args.d, "mass_per_leg": cw.mass,
            "added_mass": balanced.counterweight_mass, "max_abs_tau_M1_M3": float(np.abs(tau[:, :3]).max()),
            "M4_force": float(tau[:, 3].mean())}
    units = {"d": "m", "mass_per_leg": "kg", "added_mass": "kg", "max_abs_tau_M1_M3": "N·m", "M4_force": "N"}
    if args.out:
        balanced.to_toml(args.out)
        data["written"] = str(args.out)
    _emit(args, data, units, f"counterweight {args.option}{'' if args.d is None else f' at d = {args.d} m'}: "
          f"{cw.mass:.6g} kg per leg ({balanced.counterweight_mass:.6g} kg added)\n"
          f"over 200 random poses: max |τ1..3| = {data['max_abs_tau_M1_M3']:.2e} N·m, "
          f"M4 force = {data['M4_force']:.6g} N" + (f"\nwritten {args.out}" if args.out else ""))


def _trajectory(args, params):
    from . import trajectory

    mode = getattr(args, "working_mode", "nominal")
    if args.trajectory:
        return trajectory.load_waypoints(args.trajectory, params, working_mode=mode)
    return trajectory.paper_like(params, working_mode=mode)


#: the efforts CSV: one row per sample, these columns
EFFORTS_CSV_HEADER = "t [s],x [m],y [m],theta [rad],z [m],tau1 [N·m],tau2 [N·m],tau3 [N·m],f4 [N]"


def cmd_dynamics(args):
    import numpy as np

    from .paper import PaperModel

    robot = _robot(args)
    traj = _trajectory(args, robot.params)
    tau = robot.inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot, working_mode=args.working_mode)
    paper = PaperModel(robot.params).inverse_dynamics(traj.pose, traj.pose_dot, traj.pose_ddot)
    rel = float(np.max(np.abs(paper - tau).max(0) / np.maximum(np.abs(tau).max(0), 1e-300)))
    data = {"duration": traj.duration, "samples": len(traj), "peak_abs_effort": np.abs(tau).max(0).tolist(),
            "paper_rel_diff": rel}
    units = {"duration": "s", "peak_abs_effort": EFFORT_UNITS, "paper_rel_diff": "1"}
    if args.out:
        np.savetxt(args.out, np.column_stack([traj.t, traj.pose, tau]), fmt="%.9g", delimiter=",",
                   header=EFFORTS_CSV_HEADER, comments="", encoding="utf-8")
        data["written"] = str(args.out)
    _emit(args, data, units, f"trajectory: {traj.duration:.4g} s, {len(traj)} samples\n"
          f"peak |effort| (M1, M2, M3 [N·m], M4 [N]) = {_vec(data['peak_abs_effort'])}\n"
          f"paper model vs Pinocchio: {rel:.2e} of the peak")


@contextlib.contextmanager
def _ended_like_ctrl_c(*signums):
    """SIGTERM and SIGHUP (a closed terminal) raise KeyboardInterrupt here, as Ctrl-C does, so that
    ``view`` stops its server and ends as after Ctrl-C (in the main thread; elsewhere unchanged). A
    signal this process was told to ignore stays ignored (``nohup paminsa view``)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in signums}
    for s, handler in previous.items():
        if handler is not signal.SIG_IGN:
            signal.signal(s, signal.default_int_handler)
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)


def cmd_view(args):
    import signal
    import time

    if args.url and (args.host is not None or args.port is not None):
        raise UsageError("--host and --port apply to the server view starts, not to one given by --url")
    with _ended_like_ctrl_c(signal.SIGTERM, signal.SIGHUP):
        from .geometry import NOMINAL_POSE
        from .meshcat_server import LOOPBACK
        from .visualize import Viewer

        robot = _robot(args)
        motion = _trajectory(args, robot.params) if args.trajectory else None  # read before the server starts
        host = LOOPBACK if args.host is None else args.host
        with Viewer(robot, url=args.url, host=host, port=args.port) as viewer:
            if motion is not None:
                viewer.play(motion, efforts=True)
            else:
                viewer.display(NOMINAL_POSE if args.pose is None else args.pose)
            if args.html:
                print(f"written {viewer.save_html(args.html)}", flush=True)
            if args.seconds is not None:
                print(f"serving {viewer.url} for {args.seconds:g} s", flush=True)
                time.sleep(args.seconds)
            elif args.url:
                print(f"scene sent to {viewer.url} (that server keeps it)", flush=True)
            elif not args.html:
                print(f"serving {viewer.url} until Ctrl-C", flush=True)
                try:
                    while True:
                        time.sleep(3600)
                except KeyboardInterrupt:  # the normal end of serving until Ctrl-C (or SIGTERM, SIGHUP): status 0
                    print("stopped", flush=True)


def cmd_urdf(args):
    from .description import build_description

    desc = build_description(_params(args))
    if args.out:
        urdf, sidecar = desc.write(args.out)
        print(f"written {urdf} and {sidecar}")
    else:
        sys.stdout.write(desc.urdf)


def cmd_mjcf(args):
    from .export import to_mjcf

    text = to_mjcf(_params(args))
    if args.out:
        args.out.write_text(text)
        print(f"written {args.out}")
    else:
        sys.stdout.write(text)


def cmd_report(args):
    from .limits import ActuatorLimits
    from .report import run_report

    source = None if args.params is None else str(args.params)
    limits = ActuatorLimits.from_toml(args.params, default=ActuatorLimits.default()) if args.params else None
    limits_source = None if limits is None or limits == ActuatorLimits.default() else f"[limits] of {source}"
    with contextlib.redirect_stdout(sys.stderr if args.json else sys.stdout):  # stdout: the JSON only
        numbers = run_report(_params(args), args.out, params_source=source, map_resolution=args.resolution,
                             progress=not args.json, limits=limits, limits_source=limits_source,
                             engines=args.engines)
    files = [str(args.out / f) for f in numbers["files"].values()]
    if args.json:
        print(json.dumps(numbers, indent=2))
    else:
        print("written:\n  " + "\n  ".join(files))


# ---------------------------------------------------------------------------------- the parser
_POSE_METAVAR = ("X", "Y", "THETA", "Z")
_POSE_HELP = "platform pose x y theta z (m, m, rad, m; units accepted: 60deg, -300mm; a bare angle is ≤ 2π)"


def cmd_cycle(args):
    from .cycle import adept_cycle_time  # heavy (toppra): imported when the command runs
    from .limits import ActuatorLimits
    from .robot import Paminsa
    from .statics import Payload

    params = _params(args)
    limits = ActuatorLimits.from_toml(args.params, default=ActuatorLimits.default()) if args.params \
        else ActuatorLimits.default()
    payload = Payload(mass=args.payload_mass) if args.payload_mass else None
    result = adept_cycle_time(Paminsa(params), limits, payload, method=args.method, dwell=args.dwell)
    data = result.summary()
    actuator, kind = result.binding
    units = {"duration": "s", "move_duration": "s", "dwell": "s", "picks_per_minute": "1/min",
             "payload_mass": "kg", "peak_effort": EFFORT_UNITS, "peak_speed": ["rad/s", "rad/s", "rad/s", "m/s"],
             "limits": {"effort": EFFORT_UNITS, "speed": ["rad/s", "rad/s", "rad/s", "m/s"]}}
    _emit(args, data, units,
          f"Adept cycle ({args.method}, payload {data['payload_mass']:g} kg, dwell {args.dwell:g} s): "
          f"{result.duration:.4f} s, {result.picks_per_minute:.1f} picks/min\n"
          f"one move: {result.move_duration:.4f} s; binding limit: {kind} of {actuator}\n"
          f"peak |effort| (M1, M2, M3 [N·m], M4 [N]) = {_vec(result.peak_effort)}"
          f" of limits {_vec(limits.effort)}\n"
          f"peak |speed| (M1, M2, M3 [rad/s], M4 [m/s]) = {_vec(result.peak_speed)} of limits {_vec(limits.speed)}")


def params_option() -> argparse.ArgumentParser:
    """The parent parser of ``--params FILE.toml`` (every subcommand): ``add_parser(parents=[...])``."""
    parent = _Parser(add_help=False)
    parent.add_argument("--params", metavar="FILE.toml", type=input_file,
                        help="machine parameters (default: the paper's set)")
    return parent


def json_option() -> argparse.ArgumentParser:
    """The parent parser of ``--json``, for the subcommands whose output is data."""
    parent = _Parser(add_help=False)
    parent.add_argument("--json", action="store_true", help="one JSON object, SI units listed under 'units'")
    return parent


def working_mode_option() -> argparse.ArgumentParser:
    """The parent parser of ``--working-mode {nominal,any}``, for the subcommands that take poses."""
    parent = _Parser(add_help=False)
    parent.add_argument("--working-mode", choices=("nominal", "any"), default="nominal",
                        help="nominal (default): refuse poses beyond the type-II singularity around H0; "
                             "any: accept them")
    return parent


#: the report's optional engines (the keys of :data:`paminsa_pin.report.ENGINES`, not imported here)
REPORT_ENGINES = ("mujoco", "exudyn")


def _engine_names(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if names == ("none",):
        return ()
    unknown = [n for n in names if n not in REPORT_ENGINES]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"must be engine names among {', '.join(REPORT_ENGINES)} separated by "
                                         f"commas, or 'none', got {text!r}")
    return names


def add_report(sub):
    p = sub.add_parser("report", parents=[params_option(), json_option()],
                       help="the main job: the whole analysis into a folder")
    p.add_argument("--out", metavar="DIR", type=output_folder, default="report",
                   help="output folder (default: report)")
    p.add_argument("--resolution", metavar="N", type=grid_points, default=200,
                   help="torque-map grid points per axis (≥ 2)")
    p.add_argument("--engines", metavar="NAMES", type=_engine_names, default=None,
                   help=f"the optional engines to run, comma-separated ({', '.join(REPORT_ENGINES)}) or 'none' "
                        f"(default: every one installed)")
    p.set_defaults(func=cmd_report)


def add_ik(sub):
    p = sub.add_parser("ik", parents=[params_option(), json_option(), working_mode_option()],
                       help="inverse geometric model")
    p.add_argument("pose", nargs=4, action=_PoseAction, help=_POSE_HELP)
    p.set_defaults(func=cmd_ik)


def add_statics(sub):
    p = sub.add_parser("statics", parents=[params_option(), json_option(), working_mode_option()],
                       help="static efforts at a pose")
    p.add_argument("pose", nargs=4, action=_PoseAction, help=_POSE_HELP)
    p.add_argument("--payload-mass", metavar="KG", type=nonnegative("kg"), default=0.0,
                   help="payload point mass, kg")
    p.add_argument("--payload-offset", metavar=("DX", "DY", "DZ"), type=finite("m"), nargs=3,
                   default=(0.0, 0.0, 0.0), help="its offset from the platform centre, m")
    p.set_defaults(func=cmd_statics)


def add_balance(sub):
    p = sub.add_parser("balance", parents=[params_option(), json_option()],
                       help="counterweights that cancel the M1-M3 static torques")
    p.add_argument("--option", choices=COUNTERWEIGHT_LOCATIONS, default="joint7")
    p.add_argument("--d", type=positive("m"), default=None,
                   help="distance beyond the joint, m (B3, B8 only)")
    p.add_argument("--out", metavar="FILE.toml", type=output_file,
                   help="write the balanced parameters as TOML")
    p.set_defaults(func=cmd_balance)


def add_dynamics(sub):
    p = sub.add_parser("dynamics", parents=[params_option(), json_option(), working_mode_option()],
                       help="efforts along a trajectory")
    p.add_argument("--trajectory", metavar="FILE", type=input_file,
                   help="waypoints file (CSV x,y,theta,z[,dwell] or TOML)")
    p.add_argument("--out", metavar="FILE.csv", type=output_file,
                   help="write the samples and efforts as CSV (units in the header)")
    p.set_defaults(func=cmd_dynamics)


def add_cycle(sub):
    p = sub.add_parser("cycle", parents=[params_option(), json_option()],
                       help="Adept cycle time under the actuator limits (the file's [limits] or the default)")
    p.add_argument("--payload-mass", metavar="KG", type=nonnegative("kg"), default=0.0,
                   help="payload point mass at the platform centre, kg (carried both ways)")
    p.add_argument("--method", choices=("time_optimal", "scaled"), default="time_optimal",
                   help="time_optimal (TOPP-RA, default) or scaled (the smooth quintic law stretched)")
    p.add_argument("--dwell", metavar="S", type=nonnegative("s"), default=0.0,
                   help="rest at the pick and at the place point, s each")
    p.set_defaults(func=cmd_cycle)


def add_view(sub):
    p = sub.add_parser("view", parents=[params_option()],
                       help="meshcat viewer on 127.0.0.1: serves until Ctrl-C (or SIGTERM, SIGHUP)")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--pose", nargs=4, action=_PoseAction, metavar=_POSE_METAVAR, help=_POSE_HELP)
    what.add_argument("--trajectory", metavar="FILE", type=input_file, help="waypoints file to animate")
    p.add_argument("--html", metavar="PAGE", type=output_file,
                   help="write a self-contained page of the scene and exit")
    p.add_argument("--seconds", metavar="S", type=positive("s"), default=None,
                   help="serve S seconds, then exit")
    p.add_argument("--url", metavar="ZMQ_URL", type=_zmq_url,
                   help="draw on a running meshcat server (tcp://127.0.0.1:6000) and exit")
    p.add_argument("--host", metavar="ADDRESS", type=host_address, default=None,
                   help="address the web page listens on (default 127.0.0.1: this machine only); 0.0.0.0 "
                        "exposes the scene and its live websocket to anyone who can reach the port")
    p.add_argument("--port", metavar="PORT", type=port_number, default=None,
                   help="web port (default: the first free one from 7000; 0: any free port)")
    p.set_defaults(func=cmd_view)


def add_urdf(sub):
    p = sub.add_parser("urdf", parents=[params_option()],
                       help="the URDF and closure sidecar for the parameters")
    p.add_argument("--out", metavar="DIR", type=output_folder,
                   help="folder to write paminsa.urdf and paminsa.yaml (default: the URDF to stdout)")
    p.set_defaults(func=cmd_urdf)


def add_mjcf(sub):
    p = sub.add_parser("mjcf", parents=[params_option()],
                       help="the MuJoCo model (MJCF) for the parameters")
    p.add_argument("--out", metavar="FILE", type=output_file, help="file to write (default: stdout)")
    p.set_defaults(func=cmd_mjcf)


#: one function per subcommand, ``add(subparsers)``, in the order of ``paminsa --help``
SUBCOMMANDS = [add_report, add_ik, add_statics, add_balance, add_dynamics, add_cycle, add_view, add_urdf,
               add_mjcf, add_study, add_optimize]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="paminsa", description="Statics and dynamics of the PAMINSA parallel manipulator.",
                     epilog="exit status: 0 done, 1 domain error, 2 usage error, 130 interrupted")
    parser.add_argument("--version", action=_VersionAction, help="show the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def _protect_negative(argv: list[str]) -> list[str]:
    """Let '-300mm' or '-0.3' be values, not options (argparse only knows plain numbers)."""
    return [" " + a if re.match(r"^-(\d|\.\d)", a) else a for a in argv]


def main(argv: list[str] | None = None) -> int:
    """Run ``paminsa`` with ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    argv = _protect_negative(sys.argv[1:] if argv is None else list(argv))
    try:
        with interrupts_not_lost():
            parser = build_parser()
            try:
                args = parser.parse_args(argv)
            except SystemExit as exc:  # --help, --version
                return exc.code if isinstance(exc.code, int) else 0
            if args.command is None:
                parser.print_help(sys.stderr)
                return 2
            args.func(args)  # values keep _protect_negative's leading space: the parsers strip it
    except BaseException as exc:  # each class is either reported by _exit_status or raised again
        return _exit_status(exc)
    return 0


def _exit_status(exc: BaseException) -> int:
    """The exit status of a command that raised ``exc``, with its one line on stderr; ``exc`` is
    raised again if it is not one of the errors a command reports."""
    if from_interrupt(exc):
        return report_interrupt(exc)  # the work lets go first (a progress bar ends its line), then one line
    if isinstance(exc, UsageError):
        print(f"paminsa: usage error: {exc}", file=sys.stderr)
        return 2
    if isinstance(exc, WorkingModeError):  # the API's keyword is an option here
        message = str(exc).replace("working_mode='any'", "--working-mode any")
        print(f"paminsa: error: {message}", file=sys.stderr)
        return 1
    if isinstance(exc, PaminsaError):
        print(f"paminsa: error: {exc}", file=sys.stderr)
        return 1
    if isinstance(exc, ValueError):  # NaN or malformed values reaching the API (a malformed waypoints file)
        print(f"paminsa: usage error: {exc}", file=sys.stderr)
        return 2
    if isinstance(exc, OSError):  # a write that fails mid-way, a meshcat server that does not answer
        where = f"cannot access {exc.filename}: {exc.strerror}" if exc.filename else str(exc)
        print(f"paminsa: usage error: {where}", file=sys.stderr)
        return 2
    raise exc
