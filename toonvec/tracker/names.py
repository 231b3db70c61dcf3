"""The face model point names the tracker reports, and the groups the smoother treats apart.

These belong to the face model (``FACE_MODEL.md``), not to any landmark backend: a backend
maps its own points onto :data:`BACKEND_NAMES`, and the shared pupil finder adds
:data:`PUPIL_NAMES`. Left and right are the subject's.
"""

from __future__ import annotations

#: The names every backend reports, in the order the track file keeps them.
BACKEND_NAMES: tuple[str, ...] = (
    # eyes: corners and lid middles
    "3.8", "3.12", "3.2", "3.4", "3.11", "3.7", "3.1", "3.3",
    # mouth: corners, outer lip middles, upper-lip peaks, inner lip middles
    "8.4", "8.3", "8.1", "8.2", "8.9", "8.10", "2.2", "2.3",
    # brows, subject's right then left
    "4.2", "4.4", "4.4a", "4.6", "4.1", "4.3", "4.3a", "4.5",
    # nose
    "9.3", "9.15", "9.2", "9.1", "9.4", "9.5",
    # contour
    "2.1", "2.14", "2.13", "10.10", "10.9",
)

LEFT_PUPIL, RIGHT_PUPIL = "3.5", "3.6"
#: Found in the eye contours by :mod:`toonvec.tracker.pupils`, whatever the backend.
PUPIL_NAMES = (LEFT_PUPIL, RIGHT_PUPIL)

#: Every point name the tracker reports, in a fixed order (the track file keeps it).
POINT_NAMES: tuple[str, ...] = BACKEND_NAMES + PUPIL_NAMES

#: Points whose quick motion is real (blinks, glances): smoothed with the eyelid settings.
EYE_NAMES = frozenset({"3.1", "3.2", "3.3", "3.4", "3.5", "3.6"})
#: The mouth's points, which move fast in speech: smoothed with the mouth settings.
MOUTH_NAMES = frozenset({"8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3"})
