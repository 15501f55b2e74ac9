"""Ctrl-C: the pieces the launcher, the commands and the compiler share.

:func:`interrupts_not_lost` (an interrupt swallowed by a weakref callback or a finaliser is
delivered again), :func:`from_interrupt` (an error caused by the interrupt is the interrupt),
:func:`report_interrupt` (the work lets go, one line on stderr) and :func:`deferred_interrupts`
(an interrupt waits for the end of a block that must not stop halfway). This module imports only
cheap parts of the standard library: the launcher (:mod:`paminsa_pin._launch`) holds it before
anything heavy is imported.
"""

from __future__ import annotations

import contextlib
import gc
import signal
import sys
import traceback
from collections.abc import Callable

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


@contextlib.contextmanager
def deferred_interrupts(on_interrupt: Callable[[], object] | None = None):
    """Hold a Ctrl-C that lands in the block until the block has ended, then raise it.

    For work that must not stop halfway: numba's compilation, and the load of its cached machine
    code, hand native objects to LLVM in Python code (llvmlite's ``ExecutionEngine.add_module``
    marks a module as the engine's one statement after giving it; a module not marked is freed by
    its own finaliser as well); a native solver that can be asked to stop at its next step
    (``on_interrupt``, called from the handler at each Ctrl-C). Only the main thread receives
    KeyboardInterrupt, so only there, and only while SIGINT's handler is a Python function
    (Python's own, or the caller's), is it replaced for the block: the signal is kept and the
    previous handler called with it at the end. Blocks nest."""
    import threading

    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or not callable(previous):
        yield
        return
    held: list = []

    def hold(signum, frame) -> None:
        held.append((signum, frame))
        if on_interrupt is not None:
            on_interrupt()

    signal.signal(signal.SIGINT, hold)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if held:
            previous(*held[0])
