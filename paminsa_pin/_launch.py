"""The ``paminsa`` console script: Ctrl-C is an interrupt from the package's first line on.

The console script's entry point is :func:`main` here. This module imports only cheap parts of
the standard library, and the package's ``__init__`` imports nothing (its names are loaded on
first use), so the interrupt handling below is in place before numpy, Pinocchio, numba or any
module of the command is imported: a Ctrl-C while they load exits 130 with one line on stderr
(``paminsa: interrupted``) and no traceback, like one that lands while the command works
(:func:`paminsa_pin.cli.main`). Before this module runs there is only the interpreter's own
start-up (its ``site`` module and the installation's ``.pth`` files), which no program reaches.

The pieces the command line shares: :func:`interrupts_not_lost` (an interrupt swallowed by a
weakref callback or a finaliser is delivered again), :func:`from_interrupt` (an error caused by
the interrupt is the interrupt) and :func:`report_interrupt` (the work lets go, one line).
"""

from __future__ import annotations

import contextlib
import gc
import signal
import sys
import traceback

#: exit status of an interrupted command (128 + SIGINT)
INTERRUPTED = 130


def from_interrupt(exc: BaseException | None) -> bool:
    """Whether ``exc`` is Ctrl-C's KeyboardInterrupt or was raised because of it (numba's
    dispatcher, interrupted while it unpickles, raises a SystemError caused by the interrupt)."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def release(interrupt: BaseException) -> None:
    """Let the interrupted work go: clear its frames and collect what they held. An object the
    interrupt left half-built may fail to finalise (a progress bar interrupted in its constructor
    has no position to clear); after Ctrl-C that is no news, so it is not printed."""
    hook, sys.unraisablehook = sys.unraisablehook, lambda unraisable: None
    try:
        traceback.clear_frames(interrupt.__traceback__)
        gc.collect()
    finally:
        sys.unraisablehook = hook


def report_interrupt(interrupt: BaseException) -> int:
    """The end of an interrupted command: the work lets go first (a progress bar ends its line),
    then one line on stderr; returns :data:`INTERRUPTED`."""
    release(interrupt)
    print("paminsa: interrupted", file=sys.stderr, flush=True)
    return INTERRUPTED


@contextlib.contextmanager
def interrupts_not_lost():
    """Ctrl-C reaches the command even if it lands in a weakref callback or a finaliser.

    Python cannot raise an exception out of those: it reports it as "unraisable" and goes on, so
    the KeyboardInterrupt was printed as "Exception ignored" and the work went on to its end. Here
    such an interrupt is delivered again (``signal.raise_signal``), and is raised in the work's own
    code at its next step (10 ms later: raised at once, it would land in the hook itself). One
    still pending when the work ends is dropped: the work is over, done or interrupted."""
    import threading

    previous = sys.unraisablehook
    active = True

    def deliver() -> None:
        if active:
            signal.raise_signal(signal.SIGINT)

    def hook(unraisable) -> None:
        if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
            threading.Timer(0.01, deliver).start()
        else:
            previous(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        active = False
        sys.unraisablehook = previous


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


def main(argv: list[str] | None = None) -> int:
    """The console script ``paminsa``: import the command line under the interrupt handling, run
    it with ``argv`` (default ``sys.argv[1:]``) and return its exit status.

    Once the command has ended (done, failed or interrupted and reported), a late Ctrl-C while the
    interpreter shuts down changes nothing: SIGINT is ignored from then on, so the status and the
    output stay those of the command."""
    try:
        with interrupts_not_lost():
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
