"""A small progress bar on stderr, shared by every long-running command.

It draws only when asked to *and* the stream is a terminal, so logs, pipes and CI output
never fill with carriage returns. Redraws are throttled, so ``update`` is cheap enough to
call once per frame.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import TextIO

_MIN_REDRAW_SECONDS = 0.1
_BAR_WIDTH = 28


class Progress:
    """``with Progress(total, enabled, label) as bar: bar.update()`` draws ``label [###---] n/total``.

    ``total`` may be 0 or unknown (None): the bar then shows a running count. ``enabled`` is
    the caller's wish (e.g. ``not args.quiet``); the bar still stays off when ``stream`` is not
    a terminal.
    """

    def __init__(self, total: int | None, enabled: bool = True, label: str = "",
                 *, stream: TextIO | None = None) -> None:
        self.total = total if total and total > 0 else None
        self.label = label
        self.count = 0
        self._stream = sys.stderr if stream is None else stream
        isatty = getattr(self._stream, "isatty", None)
        self.enabled = bool(enabled) and callable(isatty) and bool(isatty())
        self._last_draw = 0.0
        self._drawn = False

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def update(self, n: int = 1) -> None:
        """Count ``n`` more units done; redraw at most every 0.1 s."""
        self.count += n
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last_draw >= _MIN_REDRAW_SECONDS or (self.total is not None and self.count >= self.total):
            self._last_draw = now
            self._draw()

    def _draw(self) -> None:
        prefix = f"{self.label} " if self.label else ""
        if self.total is None:
            line = f"{prefix}{self.count}"
        else:
            done = min(self.count, self.total)
            filled = round(_BAR_WIDTH * done / self.total)
            line = f"{prefix}[{'#' * filled}{'-' * (_BAR_WIDTH - filled)}] {done}/{self.total}"
        self._stream.write("\r" + line + "\x1b[K")
        self._stream.flush()
        self._drawn = True

    def close(self) -> None:
        """Draw the final state and end the line, so later output starts on a fresh one."""
        if self.enabled and (self._drawn or self.count):
            self._draw()
            self._stream.write("\n")
            self._stream.flush()
        self.enabled = False
