"""dlib's two models, loaded once and shared: the HOG face detector and the 68-point predictor.

Reading the predictor (a 99 MB file) costs about as much as tracking a second of video, so a
process that tracks many clips (a batch worker) loads them once and hands them to each clip's
tracker (``DlibTracker(models=...)``). A set of models serves one clip at a time: dlib's
detector keeps scratch state, so concurrent clips each need their own set.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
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
    return DlibModels(dlib.get_frontal_face_detector(), dlib.shape_predictor(path))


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
