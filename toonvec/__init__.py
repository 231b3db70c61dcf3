"""toonvec: a video of a talking face in, a vector cartoon animation out."""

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
from .model import FaceModel, builtin_names, load_model

__version__ = "0.1.0"

__all__ = [
    "ClipError",
    "Drawing",
    "ExportError",
    "FaceModel",
    "ModelError",
    "NoFaceError",
    "Pose",
    "TopologyError",
    "ToonvecError",
    "TrackError",
    "UsageError",
    "builtin_names",
    "draw_face",
    "load_model",
    "neutral_pose",
]
