"""The ``paminsa`` console script: Ctrl-C is an interrupt from the package's first line on.

The console script's entry point is :func:`main` here. This module imports only cheap parts of
the standard library, and the package's ``__init__`` imports nothing (its names are loaded on
first use), so the interrupt handling below is in place before numpy, Pinocchio, numba or any
module of the command is imported: a Ctrl-C while they load exits 130 with one line on stderr
(``paminsa: interrupted``) and no traceback, like one that lands while the command works
(:func:`paminsa_pin.cli.main`); so does one while this module's own imports load. Before this
module runs there is only the interpreter's own start-up (its ``site`` module and the
installation's ``.pth`` files), which no program reaches, and the package's ``__init__`` (no
import but ``importlib``, already loaded).

The pieces the command line shares with it are in :mod:`paminsa_pin._interrupts`.
"""

from __future__ import annotations

import sys

try:  # a Ctrl-C while the launcher itself loads (a few milliseconds) is an interrupt as well
    import contextlib
    import signal

    from ._interrupts import INTERRUPTED, from_interrupt, interrupts_not_lost, report_interrupt
except KeyboardInterrupt:
    print("paminsa: interrupted", file=sys.stderr, flush=True)
    raise SystemExit(130) from None


def _handled_interrupt_exit(status: int) -> None:
    """End the process with ``status`` although an interrupt went through code run by ``PyRun_*``.

    CPython remembers a KeyboardInterrupt that ends such a run (some compiled extensions run
    Python code that way) in a flag of the interpreter, even when the interrupt is caught later,
    and after its shutdown kills itself with SIGINT (exit status −2) instead of returning the
    status. The flag is cleared where the interpreter exports it (CPython 3.11); elsewhere the
    process ends here, after the exit functions and with its output flushed."""
    import ctypes

    try:
        ctypes.c_int.in_dll(ctypes.pythonapi, "_Py_UnhandledKeyboardInterrupt").value = 0
    except (ValueError, AttributeError, OSError):  # not exported (CPython ≥ 3.12 keeps it in _PyRuntime)
        import atexit
        import os

        atexit._run_exitfuncs()
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(status)


#: the subcommands that evaluate one pose: their process runs the kernels as plain Python
#: (:func:`paminsa_pin._jit.interpret`), as numba's start-up would cost more than their work
ONE_POSE = ("ik", "statics")


def _subcommand(args: list[str]) -> str | None:
    """The subcommand of a command line (its first word that is not an option: ``paminsa`` itself
    takes only ``--help`` and ``--version``)."""
    return next((a for a in args if not a.startswith("-")), None)


def main(argv: list[str] | None = None) -> int:
    """The console script ``paminsa``: import the command line under the interrupt handling, run
    it with ``argv`` (default ``sys.argv[1:]``) and return its exit status.

    The process of a one-pose command (:data:`ONE_POSE`, ``argv`` None: the whole process is the
    command) runs the kernels interpreted. Once the command has ended (done, failed or interrupted
    and reported), a late Ctrl-C while the interpreter shuts down changes nothing: SIGINT is
    ignored from then on, so the status and the output stay those of the command."""
    try:
        with interrupts_not_lost():
            if argv is None and _subcommand(sys.argv[1:]) in ONE_POSE:
                from ._jit import interpret

                interpret()
            from .cli import main as command

            status = command(argv)
    except BaseException as exc:
        if not from_interrupt(exc):
            raise
        status = report_interrupt(exc)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if status == INTERRUPTED:
        _handled_interrupt_exit(status)
    return status


if __name__ == "__main__":
    sys.exit(main())
