"""Drawing: pens and recordings, curve schemes, and the face drawer."""

from ..contracts import Drawing, PathOp, Pose, Shape
from ..geometry import Affine
from .drawing import baked, check_topology
from .face import draw_face, neutral_pose
from .pens import Pen, RecordingPen, TransformPen, replay

__all__ = [
    "Affine",
    "Drawing",
    "PathOp",
    "Pen",
    "Pose",
    "RecordingPen",
    "Shape",
    "TransformPen",
    "baked",
    "check_topology",
    "draw_face",
    "neutral_pose",
    "replay",
]
