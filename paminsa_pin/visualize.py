"""A meshcat viewer of the PAMINSA: poses, animated trajectories and actuator efforts.

:class:`Viewer` wraps :class:`pinocchio.visualize.MeshcatVisualizer` (meshcat 0.3.2) around a
:class:`~paminsa_pin.model.Paminsa`::

    from paminsa_pin.robot import Paminsa
    from paminsa_pin.trajectory import paper_like
    from paminsa_pin.visualize import Viewer

    robot = Paminsa()
    with Viewer(robot) as v:                 # starts a meshcat server, prints its URL
        v.display([0.0, 0.0, 0.0, -0.3])     # pose (x, y, θ, z), m and rad
        v.play(paper_like(robot.params), efforts=True)
        v.save_html("paminsa.html")          # self-contained page, animation included

Units: lengths in metres, angles in radians, times in seconds, efforts in N·m (M1, M2, M3)
and N (M4), as everywhere in the package.

Facts of meshcat 0.3.2 this module works around (all checked with headless Chromium):

* ``MeshcatVisualizer.setCamera*`` raise, and the browser's camera always **aims at and orbits
  about the viewer's origin** (its OrbitControls target is fixed at (0, 0, 0); translating
  ``/Cameras/default`` moves the eye, not the aim point). :meth:`Viewer.look_at` therefore
  translates the displayed scene (robot, grid, axes) by −target and puts the camera at
  eye − target in ``/Cameras/default/rotated/<object>``: the picture is exactly the view from
  ``eye`` towards ``target`` and the mouse orbits about ``target``.
* ``Visualizer.close()`` raises: :meth:`Viewer.close` stops the server it started.
* meshcat's own server serves its web page on every interface (tornado's ``listen`` without an
  address) and outlives a process that ends without closing it: :class:`Viewer` starts
  :mod:`paminsa_pin.meshcat_server` instead (the page on ``host``, 127.0.0.1 by default; the
  server ends with its owner, however the owner ends).
* Colour **can** be animated: a ``"material.color"`` track of type ``"color"`` (three.js binding
  ``.material.color``), but on the mesh itself, which meshcat keeps at ``<node>/<object>``
  under the node whose transform is set (on ``<node>`` the binding fails: a Group has no
  material). :meth:`Viewer.play` animates the B10 colours that way; transforms and scales are
  animated on the nodes.
* The server stores ``set_animation`` at the root of its scene tree, so ``static_html()`` and a
  browser that connects later receive the animation *before* the objects it animates: tracks on
  ``<object>`` meshes then bind to placeholders that ``set_object`` replaces (the colours never
  change). :meth:`Viewer.play` sends the animation under a top-level node created after the
  objects (the browser ignores that path for animations), and :meth:`Viewer.save_html` also
  replays the page's commands strictly in order.
"""

from __future__ import annotations

import base64
import contextlib
import io
import math
import re
from pathlib import Path

import meshcat
import meshcat.animation
import meshcat.commands
import meshcat.geometry as mg
import meshcat.transformations as tf
import numpy as np
import pinocchio as pin
import umsgpack
import zmq
from numpy.typing import NDArray
from pinocchio.visualize import MeshcatVisualizer

from ._arrays import as_batch, as_single
from .geometry import NOMINAL_POSE
from .meshcat_server import LOOPBACK, MeshcatServer, start_server
from .robot import Paminsa
from .trajectory import sample_times

__all__ = [
    "DEFAULT_EYE",
    "DEFAULT_TARGET",
    "PLATFORM_RGBA",
    "ROOT",
    "Viewer",
    "effort_colors",
]

#: default camera: the nominal platform centre seen from the front right, above the guides (m)
DEFAULT_TARGET = (0.0, 0.0, -0.3)
DEFAULT_EYE = (0.85, -1.05, 0.05)
#: meshcat node (under ``/meshcat``) of the robot geometry; markers go under ``ROOT + "_markers"``
ROOT = "paminsa"
#: the URDF's platform material (magenta), rgba
PLATFORM_RGBA = (0.85, 0.1, 0.45, 1.0)

_TRIAD_LENGTH = 0.18  # m, longer than the platform radius (0.115 m) so that x, y stick out
_TRIAD_WIDTH = 0.008  # m
_CUT_RADIUS = 0.016  # m
_M4_BAR_LENGTH = 0.3  # m, length of the M4 effort bar at max |τ4|
_M4_BAR_WIDTH = 0.02  # m
_MIN_SCALE = 1e-3  # a zero scale makes three.js matrices singular
_ANIMATION_NODE = "/zz_paminsa_animation"  # a top-level node created after every object


def effort_colors(u) -> np.ndarray:
    """Colormap from blue (u = 0) through light grey (0.5) to red (u = 1), RGB in [0, 1].

    A diverging map ("coolwarm" end points) rather than a straight blue → red line, whose middle
    would be the purple of the platform. ``u`` is clipped to [0, 1]; returns shape ``u.shape + (3,)``.
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    stops = np.array([[0.23, 0.30, 0.75], [0.87, 0.87, 0.87], [0.80, 0.0, 0.0]])
    x = np.array([0.0, 0.5, 1.0])
    return np.stack([np.interp(u, x, stops[:, c]) for c in range(3)], axis=-1)


def _pack_set_animation(anim, path: str, play: bool, repetitions: int) -> bytes:
    """The msgpack of meshcat's ``SetAnimation`` command with ``path`` as its path."""
    message = meshcat.commands.SetAnimation(anim, play=play, repetitions=repetitions).lower()
    message["path"] = path
    return umsgpack.packb(message)


def _vec3(value, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be 3 numbers (m), got {value!r}") from exc
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 3 finite numbers (m), got {value!r}")
    return v


def _probe_server(zmq_url: str, timeout: float) -> str:
    """Ask a meshcat server at ``zmq_url`` for its web URL; ConnectionError if none answers."""
    ctx: zmq.Context[zmq.Socket[bytes]] = zmq.Context.instance()
    sock = ctx.socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
    sock.setsockopt(zmq.SNDTIMEO, int(timeout * 1000))
    try:
        sock.connect(zmq_url)
        sock.send(b"url")
        return sock.recv().decode("utf-8")
    except zmq.error.Again:
        raise ConnectionError(f"no meshcat server answers at {zmq_url} (waited {timeout:g} s)") from None
    except zmq.error.ZMQError as exc:
        raise ConnectionError(f"cannot reach a meshcat server at {zmq_url}: {exc}") from exc
    finally:
        sock.close(linger=0)


class Viewer:
    """A meshcat viewer of a :class:`~paminsa_pin.model.Paminsa`.

    Parameters
    ----------
    robot : Paminsa
        The machine to draw (its ``visual_model`` of URDF boxes, cylinders and spheres).
    url : str, optional
        ``None`` (default): start a meshcat server of our own
        (:func:`paminsa_pin.meshcat_server.start_server`) on ``host``, print
        ``meshcat viewer: <web url>`` and stop it in :meth:`close`; it never outlives this
        process, however the process ends. Otherwise the **ZMQ URL** of a running server, e.g.
        ``"tcp://127.0.0.1:6000"`` (the ``zmq_url`` that ``meshcat-server`` prints, or
        :attr:`zmq_url` of another Viewer); the server is attached to and never stopped. The
        scene is shared: attaching (re)loads the robot under the same paths, sets the default
        view and draws the nominal pose. A web URL (``http://…/static/``) is refused with a
        ValueError (the ZMQ port cannot be derived from it); a server that does not answer
        within ``timeout`` gives a ConnectionError.
    host : str
        Address our server's web page listens on: ``"127.0.0.1"`` (default), this machine only.
        ``"0.0.0.0"`` (every IPv4 interface) or one interface's address exposes it on purpose:
        anyone who can reach the port can open the scene and follow it through its websocket.
        The server's ZeroMQ socket (the drawing commands) stays on 127.0.0.1 whatever the host.
    port : int, optional
        Our server's web port: ``None`` (default) the first free one from 7000 (its ZeroMQ
        port the first free one from 6000), ``0`` free ports the system picks, else that port
        (an OSError if it is taken; the ZeroMQ port is then picked by the system).
    show_cut_frames : bool
        Also draw a small yellow sphere (radius 16 mm) at every closure frame ``closedloopN_A``.
    open_browser : bool
        Open the web URL in the system browser.
    timeout : float
        Seconds to wait for an existing server to answer when ``url`` is given.

    Attributes
    ----------
    vis : meshcat.Visualizer
        The meshcat handle (path ``/meshcat``); ``viewer[path]`` is ``vis[path]``.
    viz : pinocchio.visualize.MeshcatVisualizer
        Pinocchio's visualizer; the robot is under ``/meshcat/paminsa/visuals``.
    url, zmq_url : str
        Web URL (open it in a browser) and ZMQ URL (give it to another Viewer) of the server.
    server : paminsa_pin.meshcat_server.MeshcatServer or None
        The server this viewer started (None when attached); ``server_proc`` is its process.
    animation : meshcat.animation.Animation or None
        The last animation sent by :meth:`play`.
    """

    def __init__(self, robot: Paminsa, url: str | None = None, *, host: str = LOOPBACK, port: int | None = None,
                 show_cut_frames: bool = False, open_browser: bool = False, timeout: float = 5.0):
        self._closed = True  # until the server is up, for __del__
        self.server: MeshcatServer | None = None
        self.server_proc = None
        self.robot = robot
        self.animation: meshcat.animation.Animation | None = None
        self.animation_times: NDArray[np.float64] | None = None
        self._efforts_shown = False
        if isinstance(timeout, bool) or not (isinstance(timeout, (int, float)) and timeout > 0):
            raise ValueError(f"timeout must be a number > 0 (s), got {timeout!r}")
        if url is not None:
            if not isinstance(url, str) or not url.startswith(("tcp://", "ipc://")):
                raise ValueError(
                    f"url must be the ZMQ url of a running meshcat server, like 'tcp://127.0.0.1:6000' "
                    f"(meshcat-server prints it as zmq_url), got {url!r}"
                )
            if host != LOOPBACK or port is not None:
                raise ValueError("host and port apply to a server this viewer starts, not to one attached by url "
                                 f"(got host={host!r}, port={port!r} with url={url!r})")
            _probe_server(url, timeout)
        else:
            self.server = start_server(host, port, zmq_port=None if port is None else 0)
            self.server_proc = self.server.proc
            url = self.server.zmq_url
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints two lines of its own
                self.vis = meshcat.Visualizer(zmq_url=url)  # attaches (our server is already up)
        except BaseException:
            if self.server is not None:
                self.server.stop()
            raise
        self._closed = False
        self.zmq_url = self.vis.window.zmq_url
        self.url = self.vis.url()
        print(f"meshcat viewer: {self.url}")
        try:
            self._build(robot, show_cut_frames)
        except BaseException:
            self.close()
            raise
        if open_browser:
            self.vis.open()

    def _build(self, robot: Paminsa, show_cut_frames: bool) -> None:
        """Load the robot and the markers, set the default view, draw the nominal pose."""
        self.viz = MeshcatVisualizer(robot.model, robot.collision_model, robot.visual_model)
        self.viz.initViewer(viewer=self.vis)
        self.viz.loadViewerModel(rootNodeName=ROOT)
        self._visual_nodes = [self.viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
                              for g in robot.visual_model.geometryObjects]
        frames = robot.model.frames
        self._b10 = {k: [i for i, g in enumerate(robot.visual_model.geometryObjects)
                         if frames[g.parentFrame].name == f"leg{k}_B10"] for k in (1, 2, 3)}
        self._carriage_frame = robot.model.getFrameId("carriage")
        self._scales = {node: np.asarray(g.meshScale, dtype=float)
                        for node, g in zip(self._visual_nodes, robot.visual_model.geometryObjects)
                        if not np.allclose(g.meshScale, 1.0)}
        self._markers = f"{ROOT}_markers"
        self._draw_triad()
        self.show_cut_frames = bool(show_cut_frames)
        self._cut_frames = []
        if self.show_cut_frames:
            self._cut_frames = [(a, robot.model.getFrameId(a)) for a, _ in robot.closure_frames]
            for name, _ in self._cut_frames:
                self.vis[f"{self._markers}/cut_frames/{name}"].set_object(
                    mg.Sphere(_CUT_RADIUS), mg.MeshLambertMaterial(color=0xFFCC00))
        self.pose = None
        self.look_at()
        self.display(NOMINAL_POSE)

    # ------------------------------------------------------------------ scene pieces
    def _draw_triad(self) -> None:
        """Platform frame: three boxes along its x (red), y (green), z (blue) axes, 0.18 m long."""
        L, w = _TRIAD_LENGTH, _TRIAD_WIDTH
        for axis, color in ((0, 0xFF0000), (1, 0x00C000), (2, 0x0000FF)):
            size = [w, w, w]
            size[axis] = L
            offset = np.zeros(3)
            offset[axis] = L / 2
            node = self.vis[f"{self._markers}/platform_frame/{'xyz'[axis]}"]
            node.set_object(mg.Box(size), mg.MeshLambertMaterial(color=color))
            node.set_transform(tf.translation_matrix(offset))

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("this Viewer is closed")

    def __getitem__(self, path: str):
        """The meshcat node at ``path`` (absolute like ``"/Cameras/default"`` or under /meshcat)."""
        self._check_open()
        return self.vis[path]

    # ------------------------------------------------------------------ camera
    def look_at(self, eye=DEFAULT_EYE, target=DEFAULT_TARGET, *, zoom: float = 1.0) -> None:
        """Place the camera at ``eye`` looking at ``target`` (world points, m).

        meshcat 0.3.2 aims the camera at the viewer origin and nowhere else, so the displayed
        scene (``/meshcat``, ``/Grid``, ``/Axes``) is translated by −target and the camera put at
        eye − target (``/Cameras/default`` stays at the identity; the position goes to
        ``/Cameras/default/rotated/<object>``, in three.js y-up axes). ``zoom`` (> 0) is the
        three.js camera zoom (1: 75° vertical field of view). The default frames the whole
        robot at its nominal pose with the platform near the image centre.
        """
        self._check_open()
        eye, target = _vec3(eye, "eye"), _vec3(target, "target")
        d = eye - target
        if np.linalg.norm(d) < 1e-6:
            raise ValueError(f"eye and target must differ, both are {eye.tolist()}")
        if not (isinstance(zoom, (int, float)) and math.isfinite(zoom) and zoom > 0):
            raise ValueError(f"zoom must be a finite number > 0, got {zoom!r}")
        shift = tf.translation_matrix(-target)
        for node in ("/meshcat", "/Grid", "/Axes"):
            self.vis[node].set_transform(shift)
        cam = self.vis["/Cameras/default"]
        cam.set_transform(np.eye(4))
        obj = cam["rotated/<object>"]
        obj.set_property("position", [float(d[0]), float(d[2]), float(-d[1])])  # z-up → y-up
        obj.set_property("zoom", float(zoom))
        self.eye, self.target, self.zoom = eye, target, float(zoom)

    # ------------------------------------------------------------------ drawing
    def _placements(self, q: np.ndarray):
        """World placements (pin.SE3) of the visual nodes, platform triad and cut frames, and the carriage."""
        m, d = self.viz.model, self.viz.data
        pin.forwardKinematics(m, d, q)
        pin.updateFramePlacements(m, d)
        pin.updateGeometryPlacements(m, d, self.viz.visual_model, self.viz.visual_data)
        out = {node: M.copy() for node, M in zip(self._visual_nodes, self.viz.visual_data.oMg)}
        out[f"{self._markers}/platform_frame"] = d.oMf[self.robot.platform_frame].copy()
        for name, fid in self._cut_frames:
            out[f"{self._markers}/cut_frames/{name}"] = d.oMf[fid].copy()
        return out, d.oMf[self._carriage_frame].copy()

    def _homogeneous(self, node: str, M: pin.SE3) -> np.ndarray:
        T = M.homogeneous.copy()
        scale = self._scales.get(node)
        if scale is not None:
            T[:3, :3] = T[:3, :3] * scale[None, :]
        return T

    def display(self, pose) -> np.ndarray:
        """Draw the machine at platform pose (x, y, θ, z) (m, m, rad, m); returns the tree q (24,).

        Raises ValueError for a malformed pose (shape other than (4,), NaN/inf) and
        :class:`~paminsa_pin.exceptions.WorkspaceError` for an unreachable one.
        """
        self._check_open()
        pose = as_single(pose, "pose")
        q = np.asarray(self.robot.configuration(pose))
        placements, _ = self._placements(q)
        for node, M in placements.items():
            self.vis[node].set_transform(self._homogeneous(node, M))
        self.pose = pose.copy()
        return q

    # ------------------------------------------------------------------ animation
    def play(self, trajectory, efforts=None, *, fps: float | None = None, repetitions: int = 1):
        """Send the trajectory to meshcat as an animation (it plays in every connected browser).

        Parameters
        ----------
        trajectory : Trajectory
            Anything with ``t`` (N,) in s (increasing, ≥ 0) and ``pose`` (N, 4) in m and rad;
            ``rate`` (Hz) is used when present, ``pose_dot``/``pose_ddot`` for ``efforts=True``.
        efforts : None, True or array_like (N, 4)
            Actuator efforts (M1, M2, M3 in N·m, M4 in N) at the samples; True computes them
            with :func:`paminsa_pin.dynamics.inverse_dynamics`. Shown as animated properties:
            the B10 bar of leg k takes the colour :func:`effort_colors` of |τ_k| / max_t |τ_k|
            (blue: 0, grey: half, red: the peak; a ``material.color`` track), and a vertical bar
            on the M4 carriage has the length 0.3 m · τ4 / max_t |τ4| (a ``scale`` track; up for
            an upward force) and the colour of |τ4| / max_t |τ4|. Without efforts the B10 bars
            get their URDF colour back and the M4 bar is removed.
        fps : float, optional
            Frame rate of the animation, Hz. Default: min(rate, 30). At the trajectory's own
            rate the samples are used as they are; otherwise poses (and efforts) are linearly
            interpolated at 0, 1/fps, 2/fps, … and at the final time.
        repetitions : int
            How many times the browser plays it.

        Returns
        -------
        meshcat.animation.Animation
            Its ``default_framerate`` (and every clip's fps) is ``fps`` and the key frame
            numbers are t·fps, so the browser's key times (frame / fps) are the times t in
            seconds: the animation starts at t[0] and lasts until t[-1] = ``trajectory.duration``
            (:attr:`animation_duration`; :attr:`animation_times` holds the key times).
        """
        self._check_open()
        t, poses, fps = _timing(trajectory, fps, repetitions)
        tau = self._efforts(trajectory, poses, efforts)
        times, frame_poses, frame_tau = _frames(t, poses, tau, fps, getattr(trajectory, "rate", None))
        anim = meshcat.animation.Animation(default_framerate=fps)
        track = _track_writer(self.vis, anim, times * fps, fps)
        carriage = self._pose_tracks(track, self.robot.configuration(frame_poses).reshape(-1, self.robot.nq))
        self._effort_tracks(track, tau, frame_tau, carriage)
        self._send(anim, repetitions)
        self.animation = anim
        self.animation_times = np.asarray(times, dtype=float)
        return anim

    def _efforts(self, trajectory, poses: np.ndarray, efforts) -> np.ndarray | None:
        """The efforts (N, 4) to show (N·m, N): given, computed by inverse dynamics (True), or none."""
        n = poses.shape[0]
        if efforts is True:
            tau = self.robot.inverse_dynamics(poses, getattr(trajectory, "pose_dot", None),
                                              getattr(trajectory, "pose_ddot", None))
            return np.asarray(tau).reshape(n, 4)
        if efforts is None or efforts is False:
            return None
        tau, _ = as_batch(efforts, "efforts")
        if tau.shape[0] != n:
            raise ValueError(f"efforts must have shape ({n}, 4) like the trajectory, got {np.shape(efforts)}")
        return tau

    def _pose_tracks(self, track, q: np.ndarray) -> np.ndarray:
        """Position and orientation tracks of every animated node at tree configurations q (F, nq);
        returns the carriage's placements (F, 4, 4) (the M4 bar rides on it)."""
        nf = q.shape[0]
        position, quaternion, carriage = {}, {}, np.empty((nf, 4, 4))
        for i, qi in enumerate(q):
            placements, c = self._placements(qi)
            carriage[i] = c.homogeneous
            for node, M in placements.items():
                if node not in position:
                    position[node], quaternion[node] = np.empty((nf, 3)), np.empty((nf, 4))
                position[node][i] = M.translation
                quaternion[node][i] = pin.Quaternion(M.rotation).coeffs()  # x, y, z, w as three.js
        for node in position:
            track(node, "position", "vector3", position[node])
            track(node, "quaternion", "quaternion", quaternion[node])
        return carriage

    def _effort_tracks(self, track, tau, frame_tau, carriage: np.ndarray) -> None:
        """Colour tracks of the B10 bars and the M4 bar's scale and colour (see :meth:`play`);
        without efforts, the URDF colours back and no M4 bar."""
        m4 = f"{self._markers}/m4_effort"
        if frame_tau is not None:
            nf = frame_tau.shape[0]
            peak = np.abs(tau).max(axis=0)
            u = np.divide(np.abs(frame_tau), peak, out=np.zeros_like(frame_tau), where=peak > 0)
            colors = effort_colors(u)
            for k in (1, 2, 3):
                for g in self._b10[k]:
                    track(f"{self._visual_nodes[g]}/<object>", "material.color", "color", colors[:, k - 1])
            s4 = np.divide(frame_tau[:, 3], peak[3], out=np.zeros(nf), where=peak[3] > 0)
            s4 = np.where(np.abs(s4) < _MIN_SCALE, _MIN_SCALE, s4)
            bar = self.vis[f"{m4}/bar/shape"]
            bar.set_object(mg.Box([_M4_BAR_WIDTH, _M4_BAR_WIDTH, _M4_BAR_LENGTH]),
                           mg.MeshLambertMaterial(color=0xCC3311))
            bar.set_transform(tf.translation_matrix([0.0, 0.0, _M4_BAR_LENGTH / 2]))
            top = carriage[:, :3, 3] + carriage[:, :3, 2] * 0.01  # on the carriage plate (20 mm thick)
            track(m4, "position", "vector3", top)
            track(f"{m4}/bar", "scale", "vector3", np.stack([np.ones(nf), np.ones(nf), s4], axis=1))
            track(f"{m4}/bar/shape/<object>", "material.color", "color", colors[:, 3])
        elif self._efforts_shown:
            self.vis[m4].delete()
            for k in (1, 2, 3):
                for i in self._b10[k]:
                    rgba = [float(c) for c in self.robot.visual_model.geometryObjects[i].meshColor]
                    self.vis[self._visual_nodes[i]].set_property("color", rgba)
        self._efforts_shown = frame_tau is not None

    def _send(self, anim, repetitions: int) -> None:
        """Send the animation, stored under a top-level node created after the objects (module docstring)."""
        win = self.vis.window
        win.zmq_socket.send_multipart([b"set_animation", _ANIMATION_NODE.encode("utf-8"),
                                       _pack_set_animation(anim, _ANIMATION_NODE, True, repetitions)])
        win.zmq_socket.recv()

    @property
    def animation_duration(self) -> float:
        """Duration of the last animation, s: the largest key time (frame / fps) of its tracks."""
        if self.animation is None:
            return 0.0
        return max((trk.frames[-1] / clip.fps for clip in self.animation.clips.values()
                    for trk in clip.tracks.values() if trk.frames), default=0.0)

    # ------------------------------------------------------------------ files
    def save_html(self, path) -> Path:
        """Write the scene (animation included) as a self-contained HTML page; returns its Path.

        The page is meshcat's ``static_html()`` whose drawing commands are replayed strictly
        in order (objects, transforms, properties, then the animation). Open it with any
        browser, no server needed.
        """
        self._check_open()
        html = _sequential_commands(self.vis.static_html())
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(html, encoding="utf-8")
        return p

    # ------------------------------------------------------------------ life cycle
    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return self._closed

    def close(self) -> None:
        """Disconnect; stop the server if this viewer started it. Idempotent."""
        if self._closed:
            return
        self._closed = True
        vis = getattr(self, "vis", None)
        if vis is not None:
            with contextlib.suppress(Exception):
                vis.window.zmq_socket.close(linger=0)
        if self.server is not None:
            self.server.stop()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        with contextlib.suppress(Exception):
            self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else ("own server" if self.server_proc is not None else "attached")
        return f"Viewer({getattr(self, 'url', None)!r}, {state})"


_FETCH = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)\s*'
                    r"\.then\(res => res\.arrayBuffer\(\)\)\s*"
                    r"\.then\(buffer => viewer\.handle_command_bytearray\(new Uint8Array\(buffer\)\)\);")


def _timing(trajectory, fps, repetitions) -> tuple[np.ndarray, np.ndarray, float]:
    """Checked sample times t (N,) s, poses (N, 4) and the frame rate (Hz) of :meth:`Viewer.play`."""
    t = np.asarray(getattr(trajectory, "t", None), dtype=float)
    poses, _ = as_batch(getattr(trajectory, "pose", None), "trajectory.pose")
    if t.ndim != 1 or t.shape[0] != poses.shape[0]:
        raise ValueError(f"trajectory.t must have shape ({poses.shape[0]},), got {t.shape}")
    if not np.all(np.isfinite(t)) or t[0] < 0 or (t.size > 1 and np.any(np.diff(t) <= 0)):
        raise ValueError("trajectory.t must be finite, ≥ 0 and strictly increasing (s)")
    if fps is None:
        fps = min(_rate(trajectory, t), 30.0)
    if isinstance(fps, bool) or not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a finite number > 0 (Hz), got {fps!r}")
    if not isinstance(repetitions, int) or isinstance(repetitions, bool) or repetitions < 1:
        raise ValueError(f"repetitions must be an integer ≥ 1, got {repetitions!r}")
    return t, poses, float(fps)


def _rate(trajectory, t: np.ndarray) -> float:
    """The trajectory's sampling rate, Hz (its ``rate``, or from its times)."""
    rate = getattr(trajectory, "rate", None)
    if rate is None:
        rate = (t.size - 1) / (t[-1] - t[0]) if t.size > 1 else 30.0
    return float(rate)


def _frames(t, poses, tau, fps: float, rate):
    """Frame times (F,) s, poses (F, 4) and efforts (F, 4) or None: the samples themselves at the
    trajectory's own rate, else linear interpolation at 0, 1/fps, 2/fps, … and the final time."""
    if fps == (float(rate) if rate is not None else _rate(None, t)):
        return t, poses, tau
    times = sample_times(t[-1] - t[0], fps) + t[0]

    def resample(x):
        return np.stack([np.interp(times, t, x[:, c]) for c in range(4)], axis=1)

    return times, resample(poses), None if tau is None else resample(tau)


def _track_writer(vis, anim, frames: np.ndarray, fps: float):
    """``track(node, property, js_type, values)``: add one animated property of a node to ``anim``."""

    def track(node: str, prop: str, jstype: str, values: np.ndarray) -> None:
        clip = anim.clips.setdefault(vis[node].path, meshcat.animation.AnimationClip(fps=fps))
        clip.tracks[prop] = meshcat.animation.AnimationTrack(prop, jstype, frames.tolist(), values.tolist())

    return track


def _sequential_commands(html: str) -> str:
    """Replace meshcat's independent ``fetch(...)`` drawing commands by one in-order replay.

    meshcat's page starts one asynchronous fetch per command; nothing orders their handling,
    and the server lists an animation before the objects when it is stored at the root. The
    commands are decoded here: the animations are moved last and everything runs in sequence.
    """
    first = _FETCH.search(html)
    if first is None:
        return html
    blobs = _FETCH.findall(html)

    def is_animation(b64: str) -> bool:  # meshcat commands start with their "type" entry
        head = base64.b64decode(b64[:64])
        return b"\xa4type\xadset_animation" in head[:24]

    ordered = [b for b in blobs if not is_animation(b)] + [b for b in blobs if is_animation(b)]
    replay = (
        "(async () => {\n  const blobs = [\n"
        + ",\n".join(f'    "{b}"' for b in ordered)
        + "\n  ];\n  for (const b of blobs) {\n"
        + '    const res = await fetch("data:application/octet-binary;base64," + b);\n'
        + "    viewer.handle_command_bytearray(new Uint8Array(await res.arrayBuffer()));\n"
        + "  }\n})();\n"
    )
    head, tail = html[: first.start()], _FETCH.sub("", html[first.start():])
    return head + replay + tail
