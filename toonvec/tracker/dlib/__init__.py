"""The dlib backend: the only code that knows dlib's 68-point layout.

:class:`DlibTracker` follows a face with dlib's HOG detector and 68-point shape predictor
and reports named fixes (:class:`toonvec.tracker.backend.FaceFix`). dlib itself is imported
only when the tracker first looks at a frame, so importing this package needs no dlib.
"""

from toonvec.tracker.dlib.models import DlibModels, load_models
from toonvec.tracker.dlib.tracker import DlibTracker, fix_from_landmarks

__all__ = ["DlibModels", "DlibTracker", "fix_from_landmarks", "load_models"]
