"""Ctrl-C is an interrupt wherever it lands: a real SIGINT at many instants of a command's life.

Ten instants over the start-up of ``paminsa statics`` (after the interpreter's own start-up: the
imports of numpy, Pinocchio and the package, the model's construction, the work), spread over
its shortest duration in three first runs, and more, halfway between the last interrupted one and
the command's end, while fewer than eight interrupted it (the machine's load changes); and
fourteen in a small ``paminsa report``: two in its imports, then in each of its stages, located
live by the stage names of its progress bar (so the instants follow the machine's load and a
first compilation of the kernels), the engines stage (MuJoCo, EXUDYN) included. Each
interrupted run must exit 130 with one line on stderr (``paminsa: interrupted``, after the
progress bar's own line when there is one), nothing on stdout, and leave no report folder
(finished or partial). A signal that arrives once a command has finished (its output complete)
is ignored by design: such a ``statics`` run must be a complete, successful one, and it does not
count among the interrupts.

The commands run as ``python -m paminsa_pin`` (the console script's launcher,
``paminsa_pin._launch:main``). The interpreter's own start-up (its ``site`` module and the
installation's ``.pth`` files) runs before any interrupt handling can be in place, so the instants
start after it (2 × the life of ``python -c "import paminsa_pin._launch"``, measured before each
test: the interpreter's start-up and the launcher's imports); a run that a signal still hit there
(its traceback shows only the interpreter's frames) is run again."""

from __future__ import annotations

import os
import re
import select
import signal
import statistics
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
COMMAND = [sys.executable, "-m", "paminsa_pin"]
STATICS = ["statics", "0.05", "-0.03", "60deg", "-0.3"]
REPORT = ["report", "--resolution", "3", "--out", "rep"]
STAGES = ["model", "statics", "balancing", "maps", "dynamics", "at work", "engines", "replay", "animation",
          "report"]
INTERRUPTED = (130, "", "paminsa: interrupted\n")


def _terminal_defaults() -> None:  # SIGINT as a terminal's Ctrl-C, even if pytest runs with it ignored
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen([*COMMAND, *args] if args and args[0] != "-c" else [sys.executable, *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, bufsize=0,
                            cwd=cwd, env=_env(), preexec_fn=_terminal_defaults)


def timed_run(args: list[str], cwd: Path) -> tuple[float, int, str, str, dict[str, float]]:
    """Run once to its end: (duration s, status, stdout, stderr, {report stage: time it began, s})."""
    t0 = time.monotonic()
    proc = _start(args, cwd)
    out, err, stages = b"", b"", {}
    streams = {proc.stdout: "out", proc.stderr: "err"}
    while streams:
        for stream in select.select(list(streams), [], [], 300)[0]:
            chunk = os.read(stream.fileno(), 65536)
            if not chunk:
                del streams[stream]
            elif streams[stream] == "out":
                out += chunk
            else:
                err += chunk
                for stage in re.findall(r", (\w[\w ]*?) *\]", chunk.decode(errors="replace")):  # tqdm's postfix
                    stages.setdefault(stage, time.monotonic() - t0)
    proc.wait()
    return time.monotonic() - t0, proc.returncode, out.decode(), err.decode(), stages


def before_the_package(result: tuple[int, str, str]) -> bool:
    """Whether an interrupted run died of a SIGINT that landed before any module of the package
    but its ``__init__`` ran: Python's traceback, and every frame in it the interpreter's own
    (``<frozen runpy>``, ``<frozen importlib._bootstrap>``, ...) or the package's ``__init__``.
    No program can handle an interrupt there; one in the launcher or later must be handled."""
    status, out, err = result
    files = re.findall(r'^  File "([^"]+)"', err, flags=re.M)
    return (status == -signal.SIGINT and out == "" and err.startswith("Traceback (most recent call last):\n")
            and err.endswith("\nKeyboardInterrupt\n")
            and all(f.startswith("<frozen ") or f == str(ROOT / "paminsa_pin" / "__init__.py") for f in files))


def interrupted_at(args: list[str], cwd: Path, instant: float) -> tuple[int, str, str]:
    """Run ``args`` and send SIGINT ``instant`` s after starting it: (status, stdout, stderr). A
    run that the signal hit before the package's code (:func:`before_the_package`: the machine
    was slower than measured) is run again at the same instant, up to 5 times."""
    for _ in range(4):
        result = _interrupted_at(args, cwd, instant)
        if not before_the_package(result):
            return result
    return _interrupted_at(args, cwd, instant)


def _interrupted_at(args: list[str], cwd: Path, instant: float) -> tuple[int, str, str]:
    t0 = time.monotonic()
    proc = _start(args, cwd)
    try:
        time.sleep(max(0.0, t0 + instant - time.monotonic()))
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out.decode(), err.decode()


@pytest.fixture()
def interpreter_start(tmp_path_factory) -> float:
    """2 × the median life of ``python -c "import paminsa_pin._launch"`` (s) over 5 runs, measured
    right before the test that uses it (the machine's load changes). That life holds the
    interpreter's start-up, before any interrupt handling can be in place, and the launcher's
    imports (already under its handling): the interrupts land after it, with a margin for a run
    slower than the measured ones."""
    cwd = tmp_path_factory.mktemp("python")
    return 2 * statistics.median(timed_run(["-c", "import paminsa_pin._launch"], cwd)[0] for _ in range(5))


def check(results: list[tuple[float, tuple[int, str, str]]], complete: tuple[int, str, str], folder: Path):
    """Each run is an interrupt (130, one line, no output) or, past the command's end, complete."""
    interrupts = 0
    for instant, result in results:
        if result == INTERRUPTED:
            interrupts += 1
        else:
            assert result == complete, f"SIGINT at {instant:.3f} s: {result}"
    assert list(folder.iterdir()) == [], "a report folder (finished or partial) was left behind"
    return interrupts


def test_the_console_script_is_the_launcher():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"paminsa": "paminsa_pin._launch:main"}


@pytest.mark.parametrize("module", ["paminsa_pin._launch", "paminsa_pin._interrupts"])
def test_ctrl_c_while_the_launcher_loads(tmp_path, module):
    """The one window no timed signal hits reliably: an interrupt while ``python -m paminsa_pin``
    finds and loads the launcher (``__main__``'s import of it) or the handling itself (the
    launcher's import of ``_interrupts``), raised there by an import hook."""
    hook = (f"import runpy, sys\n"
            f"class Interrupt:\n"
            f"    def find_spec(self, name, path=None, target=None):\n"
            f"        if name == {module!r}:\n"
            f"            raise KeyboardInterrupt\n"
            f"sys.meta_path.insert(0, Interrupt())\n"
            f"sys.argv = ['paminsa', *{STATICS!r}]\n"
            f"runpy.run_module('paminsa_pin', run_name='__main__', alter_sys=True)\n")
    proc = subprocess.run([sys.executable, "-c", hook], capture_output=True, text=True, cwd=tmp_path, env=_env())
    assert (proc.returncode, proc.stdout, proc.stderr) == INTERRUPTED


def test_ctrl_c_over_the_start_up_of_a_command(tmp_path, interpreter_start):
    runs = [timed_run(STATICS, tmp_path) for _ in range(3)]
    _, status, out, err, _ = runs[0]
    assert status == 0 and err == "" and out.startswith("static efforts"), err
    assert all(r[1:4] == runs[0][1:4] for r in runs)
    duration = min(r[0] for r in runs)  # the shared machine's load varies: the instants fit the fastest run
    instants = [interpreter_start + (0.9 * duration - interpreter_start) * i / 9 for i in range(10)]
    results = [(t, interrupted_at(STATICS, tmp_path, t)) for t in instants]
    for _ in range(12):  # the machine ran faster than in the timed runs: more instants before the end
        if sum(r == INTERRUPTED for _, r in results) >= 8:
            break
        end = min(t for t, r in results if r != INTERRUPTED)  # the earliest past the command's end
        last = max((t for t, r in results if r == INTERRUPTED and t < end), default=interpreter_start)
        results.append(((last + end) / 2, interrupted_at(STATICS, tmp_path, (last + end) / 2)))
    assert check(results, (0, out, ""), tmp_path) >= 8, results


def interrupted_in_stage(args: list[str], cwd: Path, stage: str, delay: float) -> tuple[int, str, str]:
    """Run a report with its progress bar and send SIGINT ``delay`` s after the bar names ``stage``."""
    proc = _start(args, cwd)
    err = b""
    try:
        while stage not in re.findall(r", (\w[\w ]*?) *\]", err.decode(errors="replace")):
            if not select.select([proc.stderr], [], [], 600)[0] or not (chunk := os.read(proc.stderr.fileno(), 65536)):
                raise AssertionError(f"the report ended before its stage {stage!r}: {err.decode()[-2000:]}")
            err += chunk
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        out, rest = proc.communicate(timeout=600)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out.decode(), (err + rest).decode()


def one_line_after_the_bar(err: str) -> bool:
    """stderr is the progress bar's one line (ended first), then ``paminsa: interrupted``."""
    bar, _, last = err.rpartition("paminsa: interrupted\n")
    return last == "" and (bar == "" or re.fullmatch(r"(\rpaminsa report:[^\r\n]*)+\] *\n", bar) is not None)


@pytest.mark.parametrize("engines", ["none", "installed"])
def test_ctrl_c_in_every_stage_of_a_report(tmp_path, interpreter_start, engines):
    """SIGINT in each stage of a small report (``--resolution 3``), as soon as its progress bar
    names it; in the engines stage (MuJoCo, EXUDYN) 1.5 s and 6 s into its solves. Before the
    first stage (the imports), at two instants."""
    args = [*REPORT, *(["--engines", "none"] if engines == "none" else [])]
    cases = [(stage, 0.0) for stage in STAGES] if engines == "none" else [("engines", 1.5), ("engines", 6.0)]
    for stage, delay in cases:
        status, out, err = interrupted_in_stage(args, tmp_path, stage, delay)
        assert status == 130 and out == "", f"SIGINT {delay} s into {stage}: {status} {out!r} {err[-2000:]!r}"
        assert one_line_after_the_bar(err) and "Traceback" not in err, f"SIGINT {delay} s into {stage}: {err!r}"
        assert list(tmp_path.iterdir()) == [], f"SIGINT {delay} s into {stage} left a report folder behind"
    if engines == "none":  # and in the start-up, before the progress bar exists
        for instant in (interpreter_start, 2 * interpreter_start):
            assert interrupted_at([*args, "--json"], tmp_path, instant) == INTERRUPTED, instant
        assert list(tmp_path.iterdir()) == []


def test_an_interrupt_waits_for_the_end_of_a_deferred_block():
    from paminsa_pin._interrupts import deferred_interrupts

    done = []
    with pytest.raises(KeyboardInterrupt), deferred_interrupts():
        with deferred_interrupts():  # nested: held until the outer block ends
            signal.raise_signal(signal.SIGINT)
            time.sleep(0.01)  # the handler has run (the main thread takes signals between bytecodes)
            done.append("inner")
        done.append("outer")
    assert done == ["inner", "outer"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


COMPILE_INTERRUPTED = """
import signal, sys
from numba.extending import overload
from paminsa_pin import _jit

def ctrl_c():
    pass

@overload(ctrl_c)
def _ctrl_c_while_typing():  # runs inside numba's compilation of add_one
    signal.raise_signal(signal.SIGINT)
    return lambda: None

@_jit.jit
def add_one(x):
    ctrl_c()
    return x + 1

try:
    add_one(1)
except KeyboardInterrupt:
    print("interrupted", len(add_one.overloads), add_one(41), len(add_one.overloads))
"""


def test_ctrl_c_in_a_compilation_is_raised_once_it_is_done(tmp_path):
    """A SIGINT in the middle of numba's compilation (raised from inside its typing) reaches the
    caller as KeyboardInterrupt after the compilation has finished: the function is compiled
    (one overload), and the next call runs it without compiling again."""
    script = tmp_path / "compile_interrupted.py"  # a file: numba's cache locates functions by their file
    script.write_text(COMPILE_INTERRUPTED)
    env = {**_env(), "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, env=env,
                       timeout=300, preexec_fn=_terminal_defaults)
    assert (p.returncode, p.stdout, p.stderr) == (0, "interrupted 1 42 1\n", "")
