"""Cancelling a running plan or flight: :class:`CancelToken` (``tp_cancel``)."""

from __future__ import annotations

from ctypes import byref, c_void_p
from typing import Callable, Optional

from . import lowlevel as _ll
from .lowlevel import Cancelled

__all__ = ["CancelToken", "Cancelled"]


class CancelToken(_ll.TpCancel):
    """A cancellation token: pass it as ``cancel=`` to :meth:`Scene.plan`,
    :func:`simulate` or :func:`plan_and_fly` and call :meth:`request` from another thread (or a
    signal handler) to stop that call within about 100 ms; it then raises :class:`Cancelled`.
    It stays requested until :meth:`reset`."""

    def __init__(self):
        handle = c_void_p()
        _ll.tp_cancel_create(byref(handle))
        super().__init__(handle)

    def request(self) -> None:
        """Asks every call using this token to stop (thread-safe; one atomic store in C)."""
        _ll.tp_cancel_request(self)

    def reset(self) -> None:
        """Clears the request, so the token can serve a new call."""
        _ll.tp_cancel_reset(self)

    @property
    def address(self) -> int:
        """The ``tp_cancel*`` for an options struct's ``cancel`` field."""
        return _ll.TpCancel.from_param(self).value


def token_address(cancel: Optional[CancelToken]) -> Optional[int]:
    """The ``cancel`` field value of an options struct for ``cancel`` (None: NULL)."""
    if cancel is None:
        return None
    if not isinstance(cancel, CancelToken):
        raise TypeError(f"cancel must be a CancelToken, got {type(cancel).__name__}")
    return cancel.address


class CancellableCall:
    """One blocking C call with a progress callback written in Python.

    ctypes cannot let an exception out of a callback (it prints and swallows it), so the
    callback of :meth:`progress` catches whatever ``progress`` raises (KeyboardInterrupt
    included), requests the call's token and keeps the exception; :meth:`run` re-raises it once
    the C call returned, instead of the :class:`Cancelled` that stopped it. ``token`` is the
    caller's ``cancel`` or a private one.
    """

    def __init__(self, cancel: Optional[CancelToken] = None):
        token_address(cancel)  # the type check
        self.token = cancel if cancel is not None else CancelToken()
        self._raised: Optional[BaseException] = None

    def progress(self, progress: Optional[Callable[[float], None]]):
        """``progress`` wrapped for :meth:`run` (None stays None)."""
        if progress is None:
            return None

        def call(fraction: float) -> None:
            if self._raised is not None:
                return
            try:
                progress(fraction)
            except BaseException as error:  # noqa: B036 -- ctypes would swallow it
                self._raised = error
                self.token.request()

        return call

    def run(self, call: Callable[[], object]):
        """``call()`` (the C call and the wrapping of its outputs); re-raises what the progress
        callback raised, dropping (so freeing) the outputs if the call finished anyway."""
        try:
            result = call()
        except Cancelled:
            if self._raised is None:
                raise
            result = None
        if self._raised is not None:
            raised, self._raised = self._raised, None
            del result
            raise raised
        return result
