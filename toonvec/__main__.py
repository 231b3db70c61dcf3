"""``python -m toonvec``, and the ``toonvec`` command (its entry point is :func:`run`)."""

from __future__ import annotations

import os
import signal
import sys
from typing import Any, NoReturn

#: The signals that stop a run (``toonvec.cli._Signals.NAMES``, not imported yet here); each ends
#: it with 128 + its number, the codes toonvec documents.
_STOPS = ("SIGINT", "SIGTERM", "SIGHUP")


def _stop_early(number: int, frame: Any) -> None:
    """A signal before the command's own handling is in place: nothing was begun, so say so and end."""
    print("toonvec: interrupted; no partial output was left", file=sys.stderr, flush=True)
    os._exit(128 + number)


def run() -> NoReturn:
    """The command, with a quiet stop for a signal in its first tenth of a second (the imports),
    before :func:`toonvec.cli.main` takes over the signals."""
    for name in _STOPS:
        number = getattr(signal, name, None)
        if number is not None and signal.getsignal(number) is not signal.SIG_IGN:
            signal.signal(number, _stop_early)
    from .native import MAX_PIXELS

    # OpenCV reads its decoding bound once, as it loads: set here, before anything imports it, a
    # picture over it (a 100-megapixel PNG of a few kB) is refused from its header, not decoded.
    os.environ.setdefault("OPENCV_IO_MAX_IMAGE_PIXELS", str(MAX_PIXELS))
    from .cli import entry

    entry()


if __name__ == "__main__":
    run()
