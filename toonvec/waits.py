"""Bounded waits for a clip's decoding: no read waits longer than the stall bound, and none
keeps a signal from landing.

Why: a clip's bytes can stop coming (a playlist naming a pipe nobody writes to, a network
mount that hangs, a decoder that waits for input), and a C call that blocks in the main thread
runs no Python signal handler until it returns, so SIGTERM would wait as long as it does. Each
such call runs on a helper thread of the clip's own; the caller waits for it in short steps
(every step a moment where a signal's KeyboardInterrupt can land) and gives up after
:func:`stall_seconds` without an answer. A call that never returns keeps its helper thread
(a daemon), which ends with the process.
"""

from __future__ import annotations

import math
import os
import queue
import threading
import time
from collections.abc import Callable
from typing import TypeVar

from toonvec.errors import UsageError

T = TypeVar("T")

#: The environment variable that sets the stall bound, in seconds.
STALL_VARIABLE = "TOONVEC_STALL_SECONDS"
#: How long a decoder may go without giving a frame (or an open without answering) by default.
DEFAULT_STALL_SECONDS = 30.0
#: The longest single wait: the most a signal's handling waits for a waiting thread to look up.
STEP = 0.1


def stall_seconds() -> float:
    """The stall bound: ``TOONVEC_STALL_SECONDS`` when set (a number above 0), else 30 s."""
    text = os.environ.get(STALL_VARIABLE, "").strip()
    if not text:
        return DEFAULT_STALL_SECONDS
    try:
        seconds = float(text)
    except ValueError:
        seconds = math.nan
    if not (math.isfinite(seconds) and seconds > 0):
        raise UsageError(f"{STALL_VARIABLE} must be a number of seconds above 0, not {text!r}")
    return seconds


class Stalled(Exception):
    """A call or a stream gave no answer within the stall bound."""

    def __init__(self, seconds: float) -> None:
        super().__init__(f"no answer for {seconds:g} s")
        self.seconds = seconds


class Helper:
    """One daemon thread that makes a clip's blocking calls, one at a time, in order.

    :meth:`call` waits for the answer in steps of :data:`STEP` and raises :class:`Stalled` after
    ``seconds``; the helper is then stuck (its call may never return) and refuses further calls,
    so nothing else touches what the stuck call holds (OpenCV's capture) until it does. A wait a
    signal interrupted leaves it stuck the same way.
    """

    def __init__(self, name: str = "toonvec-clip") -> None:
        self._requests: queue.SimpleQueue[Callable[[], object] | None] = queue.SimpleQueue()
        self._answers: queue.SimpleQueue[tuple[bool, object]] = queue.SimpleQueue()
        self.stuck = False
        self._thread = threading.Thread(target=self._serve, name=name, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while (request := self._requests.get()) is not None:
            try:
                self._answers.put((True, request()))
            except BaseException as exc:  # noqa: BLE001 - raised again in the caller's thread
                self._answers.put((False, exc))

    def call(self, function: Callable[[], T], seconds: float) -> T:
        """``function()`` on the helper thread; its result, or its exception raised here."""
        if self.stuck:
            raise Stalled(seconds)
        self._requests.put(function)
        deadline = time.monotonic() + seconds
        try:
            while True:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise Stalled(seconds)
                try:
                    ok, value = self._answers.get(timeout=min(STEP, left))
                    break
                except queue.Empty:
                    continue
        except BaseException:
            self.stuck = True  # its answer, when it comes, is nobody's
            raise
        if ok:
            return value  # type: ignore[return-value]
        raise value  # type: ignore[misc]

    def close(self, last: Callable[[], object] | None = None) -> None:
        """Have ``last`` run (a release) after the call in progress, if any, without waiting for
        it; then let the thread end. Safe to call twice."""
        if last is not None:
            self._requests.put(last)
        self._requests.put(None)
