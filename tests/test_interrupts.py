"""Ctrl-C is an interrupt wherever it lands: a real SIGINT at many instants of a command's life.

Instants over the start-up of ``paminsa statics`` (the interpreter done, the imports of numpy,
Pinocchio, numba and the package, the model's construction, the work) and over every stage of a
small ``paminsa report`` (its progress bar's stage names, timed in a first run, give the stage
windows). Each interrupted run must exit 130 with exactly ``paminsa: interrupted`` on stderr,
nothing on stdout, and leave no report folder (finished or partial). A signal that arrives once
the command has finished (its output complete) is ignored by design: such a run must be a
complete, successful one, and it does not count among the interrupts.

The commands run as ``python -m paminsa_pin`` (the console script's launcher,
``paminsa_pin._launch:main``). The interpreter's own start-up (its ``site`` module and the
installation's ``.pth`` files) runs before any code of the package, so the instants start after
it (1.5 × the life of ``python -c pass``, measured here)."""

from __future__ import annotations

import itertools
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
STAGES = ["model", "statics", "balancing", "maps", "dynamics", "engines", "replay", "animation", "report"]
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
                for stage in re.findall(r", (\w+)\]", chunk.decode(errors="replace")):  # tqdm's postfix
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


@pytest.fixture(scope="module")
def interpreter_start(tmp_path_factory) -> float:
    """1.5 × the median life of ``python -c pass`` (s): the interrupts land after it."""
    cwd = tmp_path_factory.mktemp("python")
    return 1.5 * statistics.median(timed_run(["-c", "pass"], cwd)[0] for _ in range(3))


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


def test_ctrl_c_over_the_start_up_of_a_command(tmp_path, interpreter_start):
    duration, status, out, err, _ = timed_run(STATICS, tmp_path)
    assert status == 0 and err == "" and out.startswith("static efforts"), err
    instants = [interpreter_start + (0.97 * duration - interpreter_start) * i / 9 for i in range(10)]
    results = [(t, interrupted_at(STATICS, tmp_path, t)) for t in instants]
    assert check(results, (0, out, ""), tmp_path) >= 8, results


def _remove_report(folder: Path) -> None:
    for p in sorted(folder.iterdir()):
        p.unlink()
    folder.rmdir()


def test_ctrl_c_over_every_stage_of_a_report(tmp_path, interpreter_start):
    """Two instants in the start-up before the first stage, then one in each stage (at 30 % and
    70 % of the stages longer than 0.3 s), the last at 97 % of the run."""
    duration, status, out, err, stages = timed_run(REPORT, tmp_path)  # with its progress bar: the stages
    assert status == 0 and out.startswith("written:"), err
    assert list(stages) == STAGES, stages  # every stage seen, in order
    assert (tmp_path / "rep" / "report.json").exists()
    _remove_report(tmp_path / "rep")
    edges = [*stages.values(), duration]
    instants = [interpreter_start, (interpreter_start + edges[0]) / 2]
    for begin, end in itertools.pairwise(edges):
        instants += [begin + f * (end - begin) for f in ((0.3, 0.7) if end - begin > 0.3 else (0.5,))]
    instants.append(0.97 * duration)
    results = []
    for instant in instants:
        result = interrupted_at([*REPORT, "--json"], tmp_path, instant)  # no bar: stderr is the one line
        results.append((instant, result[0]))
        if result != INTERRUPTED:  # finished before the signal: a whole report (then removed)
            assert result[0] == 0 and result[2] == "" and '"files"' in result[1], f"SIGINT at {instant:.3f} s: {result}"
            assert instant >= edges[-2], f"SIGINT at {instant:.3f} s, before the last stage, was lost"
            _remove_report(tmp_path / "rep")
        assert list(tmp_path.iterdir()) == [], f"SIGINT at {instant:.3f} s left a report folder behind"
    assert sum(status == 130 for _, status in results) >= len(instants) - 2, results
    assert len(instants) >= 12
