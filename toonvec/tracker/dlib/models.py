"""dlib's two models, loaded once and shared: the HOG face detector and the 68-point predictor.

Loading them costs about as much as tracking a second of video, so a process that tracks many
clips (a batch worker) loads them once and hands them to each clip's tracker
(``DlibTracker(models=...)``). A set of models serves one clip at a time: dlib's detector keeps
scratch state, so concurrent clips each need their own set.

The detector is built into dlib as a compressed string, which ``get_frontal_face_detector``
decodes in about 0.3 s, a seventh of a ``toonvec track`` of a 12 s clip. Saved once as dlib's plain
file in the user's cache (``$XDG_CACHE_HOME/toonvec``, else ``~/.cache/toonvec``, one file per
dlib version), it reads back in 2 ms, the same detector (the same boxes and scores). A cache
that cannot be written or read is passed over: the built-in copy is always there.

The predictor (a 99 MB file, which dlib reads in 1.0-1.3 s holding the interpreter lock) is
run in numpy (:mod:`predictor`) from its arrays, converted once (:mod:`dlibfile`, about 2 s)
and read from the same cache folder afterwards (:mod:`cascade_cache`, 30-60 ms): the same
points as dlib's. A model file the converter does not know is left to dlib, behind the same
call.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from toonvec.errors import ToonvecError
from toonvec.tracker.dlib.cachefile import keep_cached


class LandmarkPredictor(Protocol):
    """What the tracker asks of the landmark model."""

    def predict(self, gray: np.ndarray, rect: tuple[int, int, int, int]) -> np.ndarray:
        """The landmarks (N x 2 whole pixels, float64) in a grey uint8 image for a face box
        (left, top, right, bottom, right and bottom inside), as dlib's predictor gives them."""
        ...


@dataclass(frozen=True, slots=True)
class DlibModels:
    """The frontal face detector (dlib's) and the landmark predictor (numpy's run of dlib's model,
    or dlib's own)."""

    detector: Any
    predictor: LandmarkPredictor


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
    return DlibModels(_detector(dlib), _predictor(dlib, path))


def _cache_folder() -> Path | None:
    """``$XDG_CACHE_HOME/toonvec``, else ``~/.cache/toonvec``; None without a home directory."""
    try:
        return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "toonvec"
    except RuntimeError:  # no home directory to be found
        return None


def _predictor(dlib: Any, path: str) -> LandmarkPredictor:
    """The predictor of the model at ``path``: its cascade run in numpy (cached, see above), or
    dlib's own reading of it when the file is not one the converter knows."""
    from toonvec.tracker.dlib.cascade_cache import load_cascade
    from toonvec.tracker.dlib.dlibfile import DlibFileError
    from toonvec.tracker.dlib.predictor import CascadePredictor, DlibPredictor

    try:
        return CascadePredictor(load_cascade(path, _cache_folder()))
    except (DlibFileError, ValueError, OSError, MemoryError):
        pass  # not a cascade this reader knows, or not readable: dlib reads it, or says why not
    try:
        return DlibPredictor(dlib.shape_predictor(path))
    except RuntimeError as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else "unreadable"
        raise ToonvecError(f"{path}: not a dlib landmark model ({reason})") from None


def _detector(dlib: Any) -> Any:
    """dlib's frontal face detector, from the cache when it holds this dlib's copy (see above)."""
    folder = _cache_folder()
    if folder is None:
        return dlib.get_frontal_face_detector()
    cached = folder / f"frontal_face_detector-dlib-{getattr(dlib, '__version__', 'unknown')}.svm"
    if cached.is_file():
        try:
            return dlib.fhog_object_detector(str(cached))
        except RuntimeError:
            pass  # unreadable (cut short, or not dlib's): made again below
    detector = dlib.get_frontal_face_detector()
    keep_cached(cached, detector.save)  # a read-only home: the next run decodes the built-in copy again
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
