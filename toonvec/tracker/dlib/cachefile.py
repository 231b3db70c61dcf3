"""Writing a file into toonvec's cache folder: whole or not at all, and never an error.

Both of dlib's models are kept there (the detector as dlib's plain file, the landmark model's
arrays), and a cache that cannot be written only means the next run makes it again.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def keep_cached(path: Path, write: Callable[[str], None]) -> bool:
    """Put a file in the cache whole or not at all: ``write`` fills a temporary file beside
    ``path``, which then replaces it (another run writing the same file at the same time writes
    the same bytes). False when it cannot be written (a read-only home, a full disk)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-", suffix=".tmp")
        os.close(handle)
        try:
            write(temporary)
            os.replace(temporary, path)
        finally:
            if os.path.exists(temporary):
                os.unlink(temporary)
    except (OSError, RuntimeError):  # RuntimeError: dlib's own writer failing
        return False
    return True
