"""The meshcat server the toolkit starts: where it listens, and that it ends with its owner.

The listening sockets of a process are read from Linux's ``/proc`` (its descriptors' socket
inodes matched against ``/proc/net/tcp`` and ``/proc/net/tcp6``), for a ``Viewer()`` in this
process, for ``paminsa view`` and for another Python process holding a ``Viewer()``; every test
server takes free ports (``port=0``, ``--port 0``) so that these tests run beside others. Only
binding is checked, never a connection from outside the machine."""

from __future__ import annotations

import ipaddress
import json
import os
import re
import select
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from paminsa_pin import meshcat_server
from paminsa_pin.meshcat_server import start_server
from paminsa_pin.visualize import Viewer

pytestmark = pytest.mark.skipif(not Path("/proc/net/tcp").exists() or not sys.platform.startswith("linux"),
                                reason="reads sockets and processes from Linux's /proc")

ROOT = Path(__file__).resolve().parents[1]
LISTEN = "0A"  # TCP_LISTEN in /proc/net/tcp


# ---------------------------------------------------------------------------------- /proc readers
def _address(hex_ip: str) -> str:
    raw = bytes.fromhex(hex_ip)
    if len(raw) == 4:
        return str(ipaddress.IPv4Address(raw[::-1]))
    words = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))  # four host-order 32-bit words
    return str(ipaddress.IPv6Address(words))


def listening_sockets() -> dict[int, tuple[str, int]]:
    """Every listening TCP socket of the machine: inode → (address, port)."""
    out = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as fh:
            next(fh)
            for line in fh:
                fields = line.split()
                if fields[3] == LISTEN:
                    ip, port = fields[1].split(":")
                    out[int(fields[9])] = (_address(ip), int(port, 16))
    return out


def socket_inodes(pid: int) -> set[int]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with_link = re.fullmatch(r"socket:\[(\d+)\]", os.readlink(fd)) if fd.is_symlink() else None
        if with_link:
            inodes.add(int(with_link.group(1)))
    return inodes


def listening_of(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every socket process ``pid`` listens on."""
    table = listening_sockets()
    return {table[i] for i in socket_inodes(pid) if i in table}


def listeners_on(ports) -> set[tuple[str, int]]:
    """Every listening socket of the machine on one of ``ports``."""
    return {a for a in listening_sockets().values() if a[1] in set(ports)}


def children(pid: int) -> set[int]:
    kids = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids |= {int(p) for p in (task / "children").read_text().split()}
    return kids


def running(pid: int) -> bool:
    """Whether ``pid`` is a running process (a zombie, ended but not yet reaped, is not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def gone(pid: int, ports, timeout: float = 10.0) -> bool:
    """Wait until process ``pid`` has ended and nothing listens on ``ports``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not running(pid) and not listeners_on(ports):
            return True
        time.sleep(0.05)
    return False


def ports_of(*urls: str) -> set[int]:
    return {int(re.search(r":(\d+)(/|$)", u).group(1)) for u in urls}


def _default_signals() -> None:  # a terminal's defaults, even if pytest runs with some ignored
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)


def spawn(args: list[str]) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                            bufsize=0, env=env, preexec_fn=_default_signals)


def read_line(proc: subprocess.Popen, pattern: str, timeout: float = 300) -> re.Match:
    """The first stdout line of ``proc`` matching ``pattern``."""
    lines, deadline = [], time.monotonic() + timeout
    while (left := deadline - time.monotonic()) > 0 and select.select([proc.stdout], [], [], left)[0]:
        line = proc.stdout.readline().decode()
        if not line:
            break
        lines.append(line)
        if match := re.search(pattern, line):
            return match
    proc.kill()
    raise AssertionError(f"no line matching {pattern!r} in {lines}; stderr: {proc.stderr.read().decode()[-2000:]}")


def finish(proc: subprocess.Popen) -> tuple[str, str]:
    try:
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return out.decode(), err.decode()


HOLDER = """
import json, sys, time
from paminsa_pin.robot import Paminsa
from paminsa_pin.visualize import Viewer
viewer = Viewer(Paminsa(), port=0)
print(json.dumps({"url": viewer.url, "zmq_url": viewer.zmq_url, "server": viewer.server_proc.pid}), flush=True)
time.sleep(600)
"""


# ---------------------------------------------------------------------------------- where it listens
def test_viewer_listens_on_the_loopback_only(robot):
    with Viewer(robot, port=0) as v:
        server = v.server_proc.pid
        sockets = listening_of(server)
        ports = ports_of(v.url, v.zmq_url)
        assert {port for _, port in sockets} == ports  # the web page and the ZeroMQ socket, nothing else
        assert {address for address, _ in sockets} == {"127.0.0.1"}, sockets
        assert listeners_on(ports) == sockets  # no other socket of the machine on those ports (no [::])
        assert listening_of(os.getpid()) & sockets == set()  # the viewer's own process only connects
        assert v.url.startswith("http://127.0.0.1:")
    assert gone(server, ports)


def test_host_exposes_the_web_page_only(robot):
    """host="0.0.0.0": the web page on every IPv4 interface, the drawing commands still on the loopback."""
    with Viewer(robot, host="0.0.0.0", port=0) as v:
        sockets = listening_of(v.server_proc.pid)
        (web,), (zmq,) = ports_of(v.url), ports_of(v.zmq_url)
        assert sockets == {("0.0.0.0", web), ("127.0.0.1", zmq)}
        assert v.url == f"http://127.0.0.1:{web}/static/"  # the address that works on this machine


def test_port_and_host_are_checked(robot):
    for bad in (-1, 65536, 1.5, True, "7000"):
        with pytest.raises(ValueError, match="port must be an integer in"):
            Viewer(robot, port=bad)
    with pytest.raises(ValueError, match="not an address"):
        Viewer(robot, host="no-such-host.invalid")
    with pytest.raises(ValueError, match="host and port apply to a server this viewer starts"):
        Viewer(robot, url="tcp://127.0.0.1:6000", port=0)


def test_a_taken_port_is_an_error():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        with pytest.raises(OSError, match="could not start"):
            start_server(port=taken.getsockname()[1])


def test_paminsa_view_listens_on_the_loopback_only():
    proc = spawn([sys.executable, "-m", "paminsa_pin", "view", "--port", "0"])
    try:
        url = read_line(proc, r"serving (http://\S+) until Ctrl-C").group(1)
        (server,) = children(proc.pid)
        sockets = listening_of(server)
        assert {a for a, _ in sockets} == {"127.0.0.1"} and len(sockets) == 2, sockets
        assert listening_of(proc.pid) == set()
        assert url.startswith("http://127.0.0.1:")
        ports = {p for _, p in sockets}
        proc.send_signal(signal.SIGINT)
        out, err = finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert (proc.returncode, out, err) == (0, "stopped\n", "")
    assert gone(server, ports)


def test_paminsa_view_host_option():
    proc = spawn([sys.executable, "-m", "paminsa_pin", "view", "--host", "0.0.0.0", "--port", "0"])
    try:
        read_line(proc, r"serving http://\S+ until Ctrl-C")
        (server,) = children(proc.pid)
        sockets = listening_of(server)
        assert sorted(a for a, _ in sockets) == ["0.0.0.0", "127.0.0.1"], sockets
        proc.send_signal(signal.SIGTERM)
        out, err = finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert (proc.returncode, out, err) == (0, "stopped\n", "")
    assert gone(server, {p for _, p in sockets})


# ---------------------------------------------------------------------------------- gone with its owner
SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGKILL]


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: signal.Signals(s).name)
def test_paminsa_view_ends_with_its_server(signum):
    """SIGINT, SIGTERM and SIGHUP end ``paminsa view`` as Ctrl-C does (status 0, "stopped", the
    server stopped); after SIGKILL the server ends by itself."""
    proc = spawn([sys.executable, "-m", "paminsa_pin", "view", "--port", "0"])
    try:
        url = read_line(proc, r"serving (http://\S+) until Ctrl-C").group(1)
        (server,) = children(proc.pid)
        ports = {p for _, p in listening_of(server)}
        assert ports_of(url) <= ports and len(ports) == 2
        proc.send_signal(signum)
        out, err = finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    if signum == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
    else:
        assert (proc.returncode, out, err) == (0, "stopped\n", "")
    assert gone(server, ports), f"meshcat server {server} or its ports {ports} still there"


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: signal.Signals(s).name)
def test_a_viewer_server_ends_with_its_python_process(signum):
    """A Python process holding a ``Viewer()`` that ends by a signal, any of them (the script does
    not handle one), takes its meshcat server with it."""
    proc = spawn([sys.executable, "-c", HOLDER])
    try:
        info = json.loads(read_line(proc, r"^\{.*\}$").group(0))
        server = info["server"]
        assert children(proc.pid) == {server} and running(server)
        ports = ports_of(info["url"], info["zmq_url"])
        assert {p for _, p in listening_of(server)} == ports
        proc.send_signal(signum)
        finish(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0
    assert gone(server, ports), f"meshcat server {server} or its ports {ports} still there"


def test_the_watchdog_ends_a_server_whose_owner_is_gone():
    """Without the kernel's death signal (a server started from another thread, or not Linux),
    the watchdog ends the server once its parent has changed."""
    code = ("import os, sys, subprocess; "
            "p = subprocess.Popen([sys.executable, '-m', 'paminsa_pin.meshcat_server', '--port', '0', '--zmq-port', "
            "'0', '--owner', str(os.getpid())], stdout=subprocess.PIPE, start_new_session=True); "
            "print(p.pid, p.stdout.readline().decode().strip(), p.stdout.readline().decode().strip(), flush=True); "
            "os._exit(0)")
    proc = spawn([sys.executable, "-c", code])
    match = read_line(proc, r"^(\d+) zmq_url=(\S+) web_url=(\S+)$")
    finish(proc)
    server, ports = int(match.group(1)), ports_of(match.group(2), match.group(3))
    assert gone(server, ports, timeout=2 + 4 * meshcat_server._WATCH_PERIOD)
