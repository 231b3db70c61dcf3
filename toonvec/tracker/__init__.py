"""The facial feature tracker: a clip in, per-frame named feature points and head pose out.

``track_clip`` runs the whole stage with a landmark backend (:class:`Tracker`; dlib's by
default, loaded only when a clip is tracked); ``replay_track`` reads a saved track back
instead; ``save_track``/``load_track`` keep a track on disk.
"""

from toonvec.contracts import Observation, Point, Track
from toonvec.tracker.backend import FaceFix, Tracker
from toonvec.tracker.replay import replay_track
from toonvec.tracker.smoothing import OneEuroSettings, Smoothing
from toonvec.tracker.trackfile import load_track, save_track
from toonvec.tracker.tracking import track_clip

__all__ = [
    "FaceFix",
    "Observation",
    "OneEuroSettings",
    "Point",
    "Smoothing",
    "Track",
    "Tracker",
    "load_track",
    "replay_track",
    "save_track",
    "track_clip",
]
