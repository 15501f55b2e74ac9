"""Ctrl-C is an interrupt wherever it lands: a real SIGINT at many instants of a command's life.

Ten instants over the start-up of ``paminsa statics`` (after the interpreter's own start-up: the
imports of numpy, Pinocchio, numba and the package, the model's construction, the work), spread
over its shortest duration in three first runs; and fourteen in a small ``paminsa report``: two in its
imports, then in each of its stages, located live by the stage names of its progress bar (so the
instants follow the machine's load and a first compilation of the kernels), the engines stage
(MuJoCo, EXUDYN) included. Each interrupted run must exit 130 with one line on stderr
(``paminsa: interrupted``, after the progress bar's own line when there is one), nothing on
stdout, and leave no report folder (finished or partial). A signal that arrives once a command
has finished (its output complete) is ignored by design: such a ``statics`` run must be a complete,
successful one, and it does not count among the interrupts.

The commands run as ``python -m paminsa_pin`` (the console script's launcher,
``paminsa_pin._launch:main``). The interpreter's own start-up (its ``site`` module and the
installation's ``.pth`` files) runs before any interrupt handling can be in place, so the instants
start after it (2 × the life of ``python -c "import paminsa_pin._launch"``, measured before each
test: the interpreter's start-up and the launcher's imports)."""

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


def interrupted_at(args: list[str], cwd: Path, instant: float) -> tuple[int, str, str]:
    """Run ``args`` and send SIGINT ``instant`` s after starting it: (status, stdout, stderr)."""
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
