"""Face models: the 72-point cartoon face, its parameters and style."""

from .facemodel import (
    POINT_NAMES,
    FaceModel,
    ModelParameters,
    PartStyle,
    default_oblique_weights,
)
from .loader import (
    builtin_names,
    dump_model,
    load_model,
    model_from_dict,
    model_to_dict,
)

__all__ = [
    "POINT_NAMES",
    "FaceModel",
    "ModelParameters",
    "PartStyle",
    "builtin_names",
    "default_oblique_weights",
    "dump_model",
    "load_model",
    "model_from_dict",
    "model_to_dict",
]
