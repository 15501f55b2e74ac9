"""How the kernels run: compiled by numba (the default), or interpreted, numba never imported.

Every compiled function of the package (:mod:`paminsa_pin._kernel`, :mod:`paminsa_pin._pose_kernel`,
:mod:`paminsa_pin.study.boundary`) is decorated with :func:`jit`. By default that is numba's
``njit`` with the on-disk cache (``cache=True``), IEEE arithmetic (``error_model="numpy"``: a
division by zero gives inf or NaN, never an exception) and the GIL released. A function's
compilation, or the load of its cached machine code at its first call, runs under
:func:`paminsa_pin._interrupts.deferred_interrupts`: a Ctrl-C then is raised once it is done,
never halfway (where it would leave LLVM's objects half-registered).

A function compiled for a call from Python types the arrays it does not write (all but those
named in ``writes=``) as read-only, whether the caller's are or not, and the caller's types are
then registered for that machine code: each function is compiled (and cached) once, not once per
mix of writable and read-only inputs (a frozen constant, a user's read-only view), and a later
call of either kind goes straight to it. A function that writes an array it did not declare does
not compile. Likewise a call from one compiled function to another types its constant arguments
(``closed_forms(..., True, ...)``) by their type, not their value: one machine code for every
call, not one per constant.

A process that evaluates one pose spends more on numba's start-up than on its work: numba's
import, then, at the first call of a compiled function, the load of its typing and lowering
registries and of the cached machine code (0.35 s together on a quiet machine, twice numpy and
Pinocchio's import). :func:`interpret` lets such a process — the console script's one-pose
commands, ``paminsa statics`` and ``paminsa ik`` — run the same functions as plain Python on the
same numpy arrays: the same formulas and, operation for operation, the same IEEE arithmetic and
libm calls (``tests/test_jit.py`` compares the two bit for bit over random poses), at some
microseconds per operation instead of nanoseconds. Interpreted, each function runs under
``numpy.errstate(all="ignore")``, as the compiled code raises no floating-point warnings.

The choice is made once per process, when the first kernel is defined (the first import of
:mod:`paminsa_pin._kernel`).

numba checks a function's cached machine code against its own source file only, but that code
holds the compiled functions it calls from other modules: after an edit of
:mod:`paminsa_pin._tree_kernel` alone (or a checkout that changes only it), the pose stage would
load its old machine code, built with the old callee, and run it. So every compiled function's
cache is keyed on the contents of all the modules of :data:`KERNEL_MODULES` as well.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, overload

F = TypeVar("F", bound=Callable[..., Any])

#: the package's modules whose compiled functions call one another (paths in the package)
KERNEL_MODULES = ("_jit.py", "_kernel.py", "_pose_kernel.py", "_tree_kernel.py", "study/boundary.py")

_interpreted = False
_decided = False


def interpret() -> bool:
    """Run this process's kernels as plain Python, numba never imported, if no kernel has been
    defined yet; returns whether they will be (False: they are already compiled)."""
    global _interpreted
    if not _decided:
        _interpreted = True
    return _interpreted


def interpreted() -> bool:
    """Whether this process's kernels run as plain Python (:func:`interpret`)."""
    return _interpreted


@overload
def jit(fn: F, /) -> F: ...
@overload
def jit(*, writes: tuple[str, ...]) -> Callable[[F], F]: ...
def jit(fn=None, /, *, writes=()):
    """The package's compiler: numba's ``njit(cache=True, error_model="numpy", nogil=True)``, or,
    after :func:`interpret`, ``fn`` itself under ``numpy.errstate(all="ignore")``. ``@jit`` for a
    function that writes none of its array arguments, ``@jit(writes=("work",))`` names those it
    writes (see module)."""
    if fn is None:
        return functools.partial(jit, writes=writes)
    global _decided
    _decided = True
    if _interpreted:
        return _quiet(fn)
    params = fn.__code__.co_varnames[:fn.__code__.co_argcount]
    if unknown := set(writes) - set(params):
        raise TypeError(f"{fn.__qualname__} has no parameter {sorted(unknown)} to write")
    return _njit()(fn, params, tuple(i for i, name in enumerate(params) if name not in writes))


def _quiet(fn: F) -> F:
    import numpy as np

    @functools.wraps(fn)
    def run(*args, **kwargs):
        with np.errstate(all="ignore"):
            return fn(*args, **kwargs)

    return run  # type: ignore[return-value]


@functools.cache
def _njit():
    import numba
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.types import Array, unliteral

    from ._interrupts import deferred_interrupts

    _ensure_cache_dir(numba)
    compiler = numba.njit(cache=True, error_model="numpy", nogil=True)

    def compiled(fn, params: tuple[str, ...], read_only: tuple[int, ...]):
        dispatcher: Any = compiler(fn)
        cache_file = dispatcher._cache._cache_file  # its index is valid for this stamp only
        cache_file._source_stamp = (cache_file._source_stamp, sources_digest())
        compile_for_args = dispatcher._compile_for_args  # what a call without a matching signature runs

        aliases: set[tuple[int, ...]] = set()

        @functools.wraps(compile_for_args)
        def uninterrupted(*args):
            typed = [_read_only(a) if i in read_only else a for i, a in enumerate(args)]
            with deferred_interrupts(), global_compiler_lock:
                entry = compile_for_args(*typed)
                if any(t is not a for t, a in zip(typed, args)):  # the caller's types: the same machine code
                    codes = tuple(dispatcher.typeof_pyval(a)._code for a in args)
                    if codes not in aliases:
                        aliases.add(codes)
                        dispatcher._insert(list(codes), entry, False)
            return entry

        dispatcher._compile_for_args = uninterrupted
        call_template = dispatcher.get_call_template  # what a call from a compiled function runs

        def as_read(ty, read: bool):
            ty = unliteral(ty)
            return ty.copy(readonly=True) if read and isinstance(ty, Array) else ty

        def unspecialised(args, kws):
            return call_template(tuple(as_read(a, i in read_only) for i, a in enumerate(args)),
                                 {k: as_read(v, params.index(k) in read_only) for k, v in kws.items()})

        dispatcher.get_call_template = unspecialised
        return dispatcher

    return compiled


@functools.cache
def sources_digest() -> str:
    """SHA-256 of the modules of :data:`KERNEL_MODULES`, hex: part of every cache's stamp."""
    import hashlib

    digest, root = hashlib.sha256(), Path(__file__).parent
    for name in KERNEL_MODULES:
        digest.update(name.encode() + b"\0" + (root / name).read_bytes())
    return digest.hexdigest()


def _read_only(a):
    """A read-only view of a writable array (else ``a``): what a read-only argument is typed from."""
    import numpy as np

    if not (isinstance(a, np.ndarray) and a.flags.writeable):
        return a
    view = a.view()
    view.flags.writeable = False
    return view


def _writable(path: Path) -> bool:
    while not path.exists():
        path = path.parent
    return os.access(path, os.W_OK)


def _ensure_cache_dir(numba) -> None:
    """Give numba a writable cache directory if neither the package's nor the user's is
    (numba reads ``numba.config.CACHE_DIR`` when it first compiles or loads a function): next to
    the package's modules when their directory is writable, else numba's per-user directory;
    when neither is (a read-only installation and home), a temporary directory, unless
    ``NUMBA_CACHE_DIR`` names one."""
    if getattr(numba.config, "CACHE_DIR", ""):  # NUMBA_CACHE_DIR
        return
    import tempfile

    user_cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    if not (_writable(Path(__file__).parent / "__pycache__") or _writable(user_cache)):
        setattr(numba.config, "CACHE_DIR", str(Path(tempfile.gettempdir()) / "paminsa_pin-numba-cache"))  # noqa: B010
