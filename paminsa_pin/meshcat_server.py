"""A meshcat server that serves one host (the loopback by default) and ends with its owner.

meshcat-python's own server (``meshcat.servers.zmqserver``) binds its ZeroMQ socket to the host
it is given but starts its web application with tornado's ``app.listen(port)``, without an
address: the page, the scene and the websocket that streams it are served on every interface of
the machine (meshcat-python issue #14). This module runs meshcat's bridge
(:class:`~meshcat.servers.zmqserver.ZMQWebSocketBridge`, subclassed) with the web application
listening on one chosen host, and the ZeroMQ socket (which takes drawing commands) on
127.0.0.1 always::

    from paminsa_pin.meshcat_server import start_server
    server = start_server()                  # web on 127.0.0.1:7000 (or the next free port)
    server.web_url, server.zmq_url           # 'http://127.0.0.1:7000/static/', 'tcp://127.0.0.1:6000'
    server.stop()

``host="0.0.0.0"`` (``paminsa view --host 0.0.0.0``) exposes the web server on purpose: anyone
who can reach that port can open the scene and follow it live through its websocket (they see
the machine and its motion; they cannot send drawing commands, which only the loopback takes).

The server is a child process that never outlives the process that started it (its *owner*),
however the owner ends (SIGKILL included): on Linux the child asks the kernel for SIGTERM when
its parent dies (``prctl(PR_SET_PDEATHSIG)``, set first thing at its start, then it checks that
its parent is still the owner), and a watchdog thread ends it within half a second of its
parent changing (the fallback elsewhere, and when the server was started from a thread other
than the main one: the kernel's death signal follows the starting *thread*). SIGTERM, SIGHUP and
SIGINT stop it cleanly. It runs in a session of its own, so a terminal's Ctrl-C or hang-up goes
to its owner, which stops it.

Run by hand: ``python -m paminsa_pin.meshcat_server [--host H] [--port P]`` prints ``zmq_url=``
and ``web_url=`` lines like ``meshcat-server`` and serves until stopped.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import ctypes
import os
import select
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import tornado.httpserver
import tornado.netutil
import zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge

__all__ = ["DEFAULT_PORT", "DEFAULT_ZMQ_PORT", "LOOPBACK", "MeshcatServer", "ServedBridge", "start_server"]

#: the default host: this machine only
LOOPBACK = "127.0.0.1"
#: meshcat's default ports: the first free one from these is taken when no port is given
DEFAULT_PORT, DEFAULT_ZMQ_PORT = 7000, 6000
_WILDCARDS = {"0.0.0.0": LOOPBACK, "::": "[::1]"}  # all interfaces: the URL that works on this machine
_PR_SET_PDEATHSIG = 1  # linux/prctl.h
_WATCH_PERIOD = 0.5  # s


class ServedBridge(ZMQWebSocketBridge):
    """meshcat's ZMQ–websocket bridge with its web application listening on ``host`` only.

    Parameters
    ----------
    host : str
        Address the web server listens on (``"127.0.0.1"``; ``"0.0.0.0"`` for every IPv4
        interface). The ZeroMQ socket is on 127.0.0.1 whatever ``host`` is.
    port : int or None
        Web server port: ``None`` the first free one from 7000, ``0`` one the system picks.
    zmq_port : int or None
        ZeroMQ port: ``None`` the first free one from 6000, ``0`` one the system picks.
    """

    def __init__(self, host: str = LOOPBACK, port: int | None = None, zmq_port: int | None = None):
        self.web_host = host
        self._bound: list[int] = []
        zmq_url = None if zmq_port is None else f"tcp://{LOOPBACK}:{zmq_port or '*'}"
        super().__init__(zmq_url=zmq_url, host=LOOPBACK, port=port)
        self.fileserver_port = self._bound[-1]
        url_host = _WILDCARDS.get(host, f"[{host}]" if ":" in host else host)
        self.web_url = f"http://{url_host}:{self.fileserver_port}/static/"

    def make_app(self):
        app = super().make_app()

        def listen(port: int, **kwargs):  # the bridge calls app.listen(port): here with our address
            sockets = tornado.netutil.bind_sockets(port, address=self.web_host)
            server = tornado.httpserver.HTTPServer(app, **kwargs)
            server.add_sockets(sockets)
            self._bound.append(sockets[0].getsockname()[1])
            return server

        app.listen = listen
        return app

    def setup_zmq(self, url):
        zmq_socket, zmq_stream, _ = super().setup_zmq(url)
        return zmq_socket, zmq_stream, zmq_socket.getsockopt_string(zmq.LAST_ENDPOINT)  # the port bound to


# ---------------------------------------------------------------------------------- the owner's side
@dataclass
class MeshcatServer:
    """A running server process started by :func:`start_server`."""

    proc: subprocess.Popen
    zmq_url: str
    web_url: str
    host: str

    @property
    def pid(self) -> int:
        return self.proc.pid

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the server (SIGTERM, then SIGKILL after ``timeout`` s) and wait for it. Idempotent."""
        proc = self.proc
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                proc.terminate()
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    proc.kill()
                proc.wait(timeout=timeout)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                with contextlib.suppress(Exception):
                    stream.close()


def _check_host(host) -> str:
    if not isinstance(host, str) or not host:
        raise ValueError(f"host must be an address like '127.0.0.1' (or '0.0.0.0' to serve every interface), "
                         f"got {host!r}")
    try:
        socket.getaddrinfo(host, None)
    except (socket.gaierror, UnicodeError) as exc:
        raise ValueError(f"host {host!r} is not an address of this machine's network: {exc}") from None
    return host


def _check_port(port, name: str) -> int | None:
    if port is None:
        return None
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"{name} must be an integer in [0, 65535] (0: any free port) or None, got {port!r}")
    return port


def start_server(host: str = LOOPBACK, port: int | None = None, *, zmq_port: int | None = None,
                 timeout: float = 30.0) -> MeshcatServer:
    """Start a meshcat server process owned by this one; returns once it listens.

    The server stops with :meth:`MeshcatServer.stop`, at this interpreter's exit, and in any
    case when this process ends, however (module docstring).

    Parameters
    ----------
    host : str
        Address its web server listens on: ``"127.0.0.1"`` (default, this machine only);
        ``"0.0.0.0"`` exposes the scene and its websocket to anyone who can reach the port.
        The ZeroMQ socket (drawing commands) is on 127.0.0.1 in every case.
    port, zmq_port : int or None
        ``None``: the first free port from 7000 (web) and 6000 (ZeroMQ), meshcat's defaults;
        ``0``: a free port the system picks; else that port (an OSError if it is taken).
    timeout : float
        Seconds to wait for the server to listen.
    """
    host = _check_host(host)
    port, zmq_port = _check_port(port, "port"), _check_port(zmq_port, "zmq_port")
    args = [sys.executable, "-u", "-m", __name__, "--host", host, "--owner", str(os.getpid())]
    if port is not None:
        args += ["--port", str(port)]
    if zmq_port is not None:
        args += ["--zmq-port", str(zmq_port)]
    if threading.current_thread() is threading.main_thread():  # the kernel's death signal follows this thread
        args.append("--parent-death-signal")
    package_root = str(Path(__file__).resolve().parents[1])  # importable by the child as it is by us
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (package_root, os.environ.get("PYTHONPATH"))
                                                       if p)}
    proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, start_new_session=True)
    try:
        zmq_url, web_url = _announced(proc, timeout)
    except BaseException:
        MeshcatServer(proc, "", "", host).stop()
        raise
    server = MeshcatServer(proc, zmq_url, web_url, host)
    atexit.register(server.stop)
    return server


def _announced(proc: subprocess.Popen, timeout: float) -> tuple[str, str]:
    """The ``zmq_url=`` and ``web_url=`` lines the server prints once it listens."""
    assert proc.stdout is not None and proc.stderr is not None
    found: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    while len(found) < 2:
        left = deadline - time.monotonic()
        if left <= 0 or not select.select([proc.stdout], [], [], left)[0]:
            raise TimeoutError(f"the meshcat server did not start listening within {timeout:g} s")
        line = proc.stdout.readline().decode("utf-8", "replace").strip()
        if not line:  # it ended
            proc.wait()
            error = proc.stderr.read().decode("utf-8", "replace").strip().splitlines()
            raise OSError(f"the meshcat server could not start (exit status {proc.returncode}): "
                          f"{error[-1] if error else 'no message'}")
        key, _, value = line.partition("=")
        if key in ("zmq_url", "web_url"):
            found[key] = value
    return found["zmq_url"], found["web_url"]


# ---------------------------------------------------------------------------------- the server's side
def _bind_to_owner(owner: int, death_signal: bool) -> None:
    """End this process with its owner: the kernel's death signal, then a watchdog thread."""
    if death_signal and sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != owner:  # it ended before the signal was asked for
        os._exit(0)

    def watch() -> None:
        while os.getppid() == owner:
            time.sleep(_WATCH_PERIOD)
        os._exit(0)

    threading.Thread(target=watch, name="owner-watchdog", daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    """``python -m paminsa_pin.meshcat_server``: serve until SIGTERM, SIGHUP or SIGINT."""
    parser = argparse.ArgumentParser(prog="python -m paminsa_pin.meshcat_server",
                                     description="A meshcat server whose web application listens on one host.")
    parser.add_argument("--host", default=LOOPBACK, help="web server address (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=None, help="web server port (default: first free from 7000)")
    parser.add_argument("--zmq-port", type=int, default=None, help="ZeroMQ port (default: first free from 6000)")
    parser.add_argument("--owner", type=int, default=None, help="end when the process of this pid ends")
    parser.add_argument("--parent-death-signal", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.owner is not None:
        _bind_to_owner(args.owner, args.parent_death_signal)
    bridge = ServedBridge(args.host, args.port, args.zmq_port)

    def stop(signum, frame) -> None:
        bridge.ioloop.add_callback(bridge.ioloop.stop)  # thread-safe: wakes the loop up

    for signum in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT):
        signal.signal(signum, stop)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    if args.owner is not None:  # the owner reads no further: a full pipe must never block the server
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
    bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
