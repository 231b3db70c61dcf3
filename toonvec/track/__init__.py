"""The facial feature tracker: a clip in, per-frame named feature points and head pose out.

``track_clip`` runs the whole stage; ``save_track``/``load_track`` keep its result on disk.
"""

from toonvec.contracts import Observation, Point, Track
from toonvec.track.backend import FaceFix, Tracker
from toonvec.track.smoothing import OneEuroSettings, Smoothing
from toonvec.track.trackfile import load_track, save_track
from toonvec.track.tracking import track_clip

__all__ = [
    "FaceFix",
    "Observation",
    "OneEuroSettings",
    "Point",
    "Smoothing",
    "Track",
    "Tracker",
    "load_track",
    "save_track",
    "track_clip",
]
