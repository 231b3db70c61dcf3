"""dlib's two models, loaded once and shared: the HOG face detector and the 68-point predictor.

Reading the predictor (a 99 MB file) costs about as much as tracking a second of video, so a
process that tracks many clips (a batch worker) loads them once and hands them to each clip's
tracker (``DlibTracker(models=...)``). A set of models serves one clip at a time: dlib's
detector keeps scratch state, so concurrent clips each need their own set.
"""

from __future__ import annotations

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
    except ImportError:
        raise ToonvecError("tracking a clip needs dlib, which is not installed here "
                           "(pip install dlib-bin); a track file exports without it") from None
    path = model_path
    if path is None:
        try:
            import face_recognition_models
        except ImportError:
            raise ToonvecError("tracking a clip needs dlib's landmark model, which is not installed here "
                               "(pip install face_recognition_models)") from None
        path = face_recognition_models.pose_predictor_model_location()
    return DlibModels(dlib.get_frontal_face_detector(), dlib.shape_predictor(path))
