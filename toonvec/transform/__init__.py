"""The face model transformer: tracked image points to the model's control points."""

from .calibration import Calibration, calibrate
from .sequence import TimedPose, track_poses
from .transformer import FaceTransformer, TransformSettings, blend

__all__ = ["Calibration", "FaceTransformer", "TimedPose", "TransformSettings", "blend", "calibrate", "track_poses"]
