"""Drawing: pens and recordings, curve schemes, and the face drawer."""

from .drawing import Drawing, Shape, check_topology
from .face import Pose, draw_face, neutral_pose
from .pens import Affine, PathOp, Pen, RecordingPen, TransformPen, replay

__all__ = [
    "Affine",
    "Drawing",
    "PathOp",
    "Pen",
    "Pose",
    "RecordingPen",
    "Shape",
    "TransformPen",
    "check_topology",
    "draw_face",
    "neutral_pose",
    "replay",
]
