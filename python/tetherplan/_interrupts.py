"""SIGINT and SIGTERM in the command line: a cancel of the running library call, then the
command unwinds (removing its temporaries), prints one line ``interrupted`` and exits with
128 + the signal number (130, 143).

Python runs signal handlers in the main thread only, between bytecodes: a blocking C call in the
main thread would hold the handler back until it returned. :meth:`Interrupts.run` therefore
makes the call in a worker thread, with a :class:`CancelToken`, while the main thread waits in
short joins; the handler requests the token (the call returns within about 100 ms with
Cancelled) and raises :class:`Interrupted` in the main thread, wherever it is (loading, writing
figures). ``scripts/tetherplan`` blocks both signals before Python imports the package, and
:meth:`Interrupts.install` unblocks them once the handler is in place, so that a signal during
start-up waits for the handler instead of ending the process with a traceback.
"""

from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: How long the main thread waits in one join of a worker (s): the handler's latency.
_JOIN_STEP_S = 0.05


class Interrupted(BaseException):
    """The command was interrupted by ``signum`` (a BaseException, as KeyboardInterrupt, so
    that ``except Exception`` does not stop it)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


class Interrupts:
    """The handler of SIGINT and SIGTERM for one command. The first signal counts; later ones
    are ignored, so that the clean-up runs to its end."""

    def __init__(self):
        self.signum = None
        self._tokens = []
        self._deferring = False
        self._finished = False

    def install(self) -> "Interrupts":
        for signum in SIGNALS:
            signal.signal(signum, self._handle)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)
        return self

    def finish(self) -> None:
        """The command is done: a signal from now on is ignored, and blocked, so that neither
        the handler nor the default action (restored while Python shuts down) can change how
        the exiting process ends."""
        self._finished = True
        signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)

    def _handle(self, signum, _frame) -> None:
        if self.signum is not None or self._finished:
            return
        self.signum = signum
        for token in self._tokens:
            token.request()
        if not self._deferring:
            raise Interrupted(signum)

    @contextlib.contextmanager
    def deferred(self):
        """A block that an interrupt does not cut short (e.g. renaming outputs into place): a
        signal during it raises Interrupted when it ends."""
        self._deferring = True
        try:
            yield
        finally:
            self._deferring = False
        if self.signum is not None:
            raise Interrupted(self.signum)

    def run(self, function, *args, **kwargs):
        """``function(*args, cancel=token, **kwargs)`` in a worker thread; its result, or what
        it raised. On an interrupt the token is requested, the worker joined (it returns within
        about 100 ms) and Interrupted raised."""
        from .cancel import CancelToken

        token = CancelToken()
        outcome = {}

        def work():
            try:
                outcome["value"] = function(*args, cancel=token, **kwargs)
            except BaseException as error:  # noqa: B036 -- handed to the main thread
                outcome["error"] = error

        worker = threading.Thread(target=work, name="tetherplan-call", daemon=True)
        self._tokens.append(token)
        try:
            if self.signum is not None:
                raise Interrupted(self.signum)
            worker.start()
            while worker.is_alive():
                worker.join(_JOIN_STEP_S)
        except Interrupted:
            token.request()
            with contextlib.suppress(RuntimeError):  # interrupted before it started
                worker.join()
            raise
        finally:
            self._tokens.remove(token)
        if "error" in outcome:
            raise outcome["error"]
        return outcome["value"]
