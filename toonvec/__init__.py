"""toonvec: a video of a talking face in, a vector cartoon animation out.

The front door is a few functions: :func:`export` (a clip, image or track
file to Lottie, SVG, TGS, frames or MP4), :func:`export_many` (a batch, on all
cores or a Dask cluster), :func:`track` and :func:`load_model`.
Importing toonvec loads no model and touches no file.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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

#: Where each public name lives: imported on first use (PEP 562), so ``import toonvec`` and the
#: command's start cost nothing here. The command installs its Ctrl-C handling before it imports
#: the library, which then takes a third of a second: a Ctrl-C in that time is a clean stop too.
_HOMES = {
    **dict.fromkeys(("draw_model", "export", "export_many", "load_model", "track"), "api"),
    **dict.fromkeys(("ExportJob", "ExportResult"), "batch"),
    **dict.fromkeys(("Animation", "ExportReport", "Observation", "Track"), "contracts"),
    **dict.fromkeys(("Drawing", "Pose", "draw_face", "neutral_pose"), "draw"),
    **dict.fromkeys(("ClipError", "ExportError", "ModelError", "NoFaceError", "ToonvecError", "TopologyError",
                     "TrackError", "UsageError"), "errors"),
    **dict.fromkeys(("FaceModel", "builtin_names"), "model"),
    "build_model": "photo_model",
}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'toonvec' has no attribute {name!r}")
    value = getattr(import_module(f".{home}", __name__), name)
    globals()[name] = value  # found once; later lookups do not come here
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_HOMES})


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
