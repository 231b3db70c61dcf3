"""dlib's two models, loaded once and shared: the HOG face detector and the 68-point predictor.

Reading the predictor (a 99 MB file) costs about as much as tracking a second of video, so a
process that tracks many clips (a batch worker) loads them once and hands them to each clip's
tracker (``DlibTracker(models=...)``). A set of models serves one clip at a time: dlib's
detector keeps scratch state, so concurrent clips each need their own set.

The detector is built into dlib as a compressed string, which ``get_frontal_face_detector``
decodes in about 0.3 s, a seventh of a ``toonvec track`` of a 12 s clip. Saved once as dlib's plain
file in the user's cache (``$XDG_CACHE_HOME/toonvec``, else ``~/.cache/toonvec``, one file per
dlib version), it reads back in 2 ms, the same detector (the same boxes and scores). A cache
that cannot be written or read is passed over: the built-in copy is always there.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from toonvec.errors import ToonvecError


@dataclass(frozen=True, slots=True)
class DlibModels:
    """The frontal face detector and the shape predictor, as dlib loaded them."""

    detector: Any
    predictor: Any


def load_models(model_path: str | None = None) -> DlibModels:
    """Load the detector and the predictor (``face_recognition_models``' file unless ``model_path``)."""
    try:
        import dlib
    except ImportError as exc:
        if isinstance(exc.__cause__, KeyboardInterrupt):  # a Ctrl-C during dlib's own initialisation
            raise KeyboardInterrupt from None
        raise ToonvecError("tracking a clip needs dlib, which is not installed here "
                           "(pip install dlib-bin); a track file exports without it") from None
    path = model_path if model_path is not None else predictor_location()
    return DlibModels(_detector(dlib), dlib.shape_predictor(path))


def _detector(dlib: Any) -> Any:
    """dlib's frontal face detector, from the cache when it holds this dlib's copy (see above)."""
    try:
        folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "toonvec"
    except RuntimeError:  # no home directory to be found
        return dlib.get_frontal_face_detector()
    cached = folder / f"frontal_face_detector-dlib-{getattr(dlib, '__version__', 'unknown')}.svm"
    if cached.is_file():
        try:
            return dlib.fhog_object_detector(str(cached))
        except RuntimeError:
            pass  # unreadable (cut short, or not dlib's): made again below
    detector = dlib.get_frontal_face_detector()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=".detector-", suffix=".tmp")
        os.close(handle)
        try:
            detector.save(temporary)
            os.replace(temporary, cached)  # whole or not at all, whoever else writes it at once
        finally:
            if os.path.exists(temporary):
                os.unlink(temporary)
    except (OSError, RuntimeError):
        pass  # a read-only home: the next run decodes the built-in copy again
    return detector


def predictor_location() -> str:
    """Where ``face_recognition_models`` keeps the 68-point predictor, found without importing it:
    its ``__init__`` imports ``pkg_resources``, which alone takes 0.15 s of every ``toonvec track``."""
    import importlib.util

    spec = importlib.util.find_spec("face_recognition_models")
    folders = list(spec.submodule_search_locations or []) if spec is not None else []
    for folder in folders:
        path = os.path.join(folder, "models", "shape_predictor_68_face_landmarks.dat")
        if os.path.isfile(path):
            return path
    raise ToonvecError("tracking a clip needs dlib's landmark model, which is not installed here "
                       "(pip install face_recognition_models)")
