"""toonvec: a video of a talking face in, a vector cartoon animation out.

The front door is a few functions: :func:`export` (a clip, image or track
file to Lottie, SVG, TGS, frames or MP4), :func:`export_many` (a batch, on all
cores or a Dask cluster), :func:`track` and :func:`load_model`.
Importing toonvec loads no model and touches no file.
"""

from .api import draw_model, export, export_many, load_model, track
from .batch import ExportJob, ExportResult
from .contracts import Animation, ExportReport, Observation, Track
from .draw import Drawing, Pose, draw_face, neutral_pose
from .errors import (
    ClipError,
    ExportError,
    ModelError,
    NoFaceError,
    ToonvecError,
    TopologyError,
    TrackError,
    UsageError,
)
from .model import FaceModel, builtin_names
from .photo_model import build_model

__version__ = "0.1.0"

__all__ = [
    "Animation",
    "ClipError",
    "Drawing",
    "ExportError",
    "ExportJob",
    "ExportReport",
    "ExportResult",
    "FaceModel",
    "ModelError",
    "NoFaceError",
    "Observation",
    "Pose",
    "TopologyError",
    "ToonvecError",
    "Track",
    "TrackError",
    "UsageError",
    "build_model",
    "builtin_names",
    "draw_face",
    "draw_model",
    "export",
    "export_many",
    "load_model",
    "neutral_pose",
    "track",
]
