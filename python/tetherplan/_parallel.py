"""Two groups of independent jobs at once: one in a forked child, one in this process.

``fly`` draws its figures this way: matplotlib is single-threaded and holds the GIL, so a
second process is the only way to use the second core. The child is forked after the flight,
so it has the flight, the scene and the imported matplotlib without pickling any of them; it
writes its files itself and sends back only what it raised.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import pickle
import signal
from typing import Callable, Sequence


def _usable_cpus() -> int:
    with contextlib.suppress(AttributeError, OSError):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _read_all(descriptor: int) -> bytes:
    chunks = []
    while chunk := os.read(descriptor, 65536):
        chunks.append(chunk)
    return b"".join(chunks)


_PR_SET_PDEATHSIG = 1  # <sys/prctl.h>


def _die_with(parent: int) -> None:
    """Linux: SIGKILL for this child when ``parent`` ends, so that a parent killed outright
    does not leave it writing into the parent's staging directory (which the next run
    removes)."""
    with contextlib.suppress(Exception):
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL))
    if os.getppid() != parent:  # ended before prctl
        os._exit(1)


def _child(parent: int, jobs: Sequence[Callable[[], None]], read: int, write: int) -> None:
    """Runs ``jobs`` and ends the process: it never returns into the caller, whose ``finally``
    blocks and context managers (removing the outputs' staging directory) belong to the
    parent. What a job raised goes to the parent pickled, through ``write``."""
    status = 1
    try:
        os.close(read)
        _die_with(parent)
        for job in jobs:
            job()
        status = 0
    except BaseException as error:  # noqa: B036 -- Interrupted too: the parent decides
        with contextlib.suppress(BaseException):
            try:
                data = pickle.dumps(error)
            except Exception:  # an exception that does not pickle: its text
                data = pickle.dumps(RuntimeError(f"{type(error).__name__}: {error}"))
            os.write(write, data)
    finally:
        os._exit(status)


def run_split(child_jobs: Sequence[Callable[[], None]],
              own_jobs: Sequence[Callable[[], None]]) -> None:
    """Calls the functions of ``child_jobs`` in a forked child while this process calls those of
    ``own_jobs``; returns when both are done. What the child raised is raised here (after this
    process's jobs). Whatever interrupts this process meanwhile (an exception, Interrupted)
    kills the child before it propagates. Without fork or with one usable CPU, every job runs
    here, the child's first. No other thread may run while it forks (a lock held by a thread
    that the child does not have would stay held there)."""
    if not child_jobs or not hasattr(os, "fork") or _usable_cpus() < 2:
        for job in (*child_jobs, *own_jobs):
            job()
        return
    read, write = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:
        _child(parent, child_jobs, read, write)
    os.close(write)
    try:
        for job in own_jobs:
            job()
        raised = _read_all(read)  # until the child's end closes: it has finished
        _, wait_status = os.waitpid(pid, 0)
    except BaseException:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)
        raise
    finally:
        os.close(read)
    if raised:
        raise pickle.loads(raised)
    if os.waitstatus_to_exitcode(wait_status) != 0:
        raise RuntimeError(f"the child process drawing figures ended with status "
                           f"{os.waitstatus_to_exitcode(wait_status)}")
