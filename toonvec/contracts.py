"""What the stages hand each other: frozen values, and nothing else from the package.

One direction of data flow, and these are its seams::

    source  -> Frame                 (clip.py: a decoded picture and its time)
    tracker -> Observation, Track    (tracker/: named feature points per frame)
    transform -> Pose                (transform/: the model's control points per frame)
    drawer  -> Drawing               (draw/: named shapes of pen operations)
    pipeline -> Animation            (a re-playable stream of drawings at a fixed rate)
    format  -> ExportReport          (formats/: what was written, how big, how exact)

This module imports nothing from toonvec, so every stage can depend on it
and on nothing upstream of itself. Conventions everywhere: pixels, x right, y
down; angles in degrees, positive clockwise on screen; point names are those of
``FACE_MODEL.md`` (left and right are the subject's).
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

Point = tuple[float, float]

#: Called with the number of units (frames) just processed, e.g. ``Progress.update``.
ProgressCallback = Callable[[int], None]

#: Largest vertex error (canvas pixels) keyframe reduction may leave, unless told otherwise: half a
#: pixel, below what the eye sees on a moving face, keeps the Lottie of a talking face near 9 KB/s.
DEFAULT_TOLERANCE = 0.5


# --- source -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ClipInfo:
    """What the container says about a clip (``frame_count`` may be an estimate, 0 if unknown)."""

    path: str
    width: int
    height: int
    fps: float
    frame_count: int


@dataclass(frozen=True, slots=True)
class Frame:
    """One decoded frame: BGR uint8 HxWx3 image (HxW grey when the clip was opened grey, for a
    tracker that reads grey levels only), time in seconds from the container."""

    index: int
    time: float
    image: np.ndarray


# --- tracker ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Observation:
    """What the tracker saw in one frame; a frame without a face has ``found=False`` and no points.

    ``points`` are the face model's image points by name. ``landmarks`` is the
    backend's own raw record (its layout is the backend's business; dlib's is
    iBUG 300-W's 68 points) and ``rigid`` the points that move with the skull
    and not with expressions, used to separate head motion from expression.
    ``eye_distance`` (pixels) is between the eye contours' centres: the face's
    unit of length, in which the smoother measures speed. ``rigid`` and
    ``eye_distance`` are the tracker's raw measures, for smoothing; a track
    file does not keep them (they are empty and 0 when read back).
    ``exposure`` is the mean grey level (0..1) inside the face's box: low while
    a shot fades in from black. ``eye_contrast`` is the grey-level spread inside the eyes over
    the skin's level below them (both eyes averaged; 0 when not measured): it falls when the
    lids cover iris and sclera, a blink's second cue besides the lid gap.
    """

    index: int
    time: float
    found: bool
    points: Mapping[str, Point]
    landmarks: tuple[Point, ...]
    yaw: float
    pitch: float
    roll: float
    confidence: float
    exposure: float = 0.0
    rigid: tuple[Point, ...] = ()
    eye_distance: float = 0.0
    eye_contrast: float = 0.0

    @classmethod
    def missing(cls, index: int, time: float) -> Observation:
        """A frame with no face: marked as missing, nothing invented."""
        return cls(index, time, False, {}, (), 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Track:
    """A whole clip's observations, one per decoded frame, and the smoothing that produced them.

    ``clip.frame_count`` is the number of frames actually tracked. ``warnings`` records what a
    user must know about the run (e.g. a clip that broke mid-way and was kept partially).
    """

    clip: ClipInfo
    frames: tuple[Observation, ...]
    smoothing: Mapping[str, float]
    warnings: tuple[str, ...] = field(default=())
    #: The track file it was read from ("" when it was tracked from ``clip`` in this run):
    #: what a message about it names.
    source: str = field(default="", compare=False)
    #: What the tracker detected, as (first, last) frame-index ranges: blinks, and frames whose
    #: face is too dark or too unsure to draw as measured (empty in older track files).
    blinks: tuple[tuple[int, int], ...] = field(default=())
    unreliable: tuple[tuple[int, int], ...] = field(default=())

    @property
    def origin(self) -> str:
        """The file a user would blame for this track: its track file, else its clip."""
        return self.source or self.clip.path


# --- transformer --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Pose:
    """One frame's face model control points, head turn ``t`` (model units) and roll (degrees, clockwise).

    ``viseme``: the Rhubarb letter (``A``-``H``, ``X``) the voice cues for this frame, so a rig's
    viseme layer is chosen by the cue; empty when no voice drives it (the mouth's shape chooses)."""

    points: Mapping[str, Point]
    turn: float = 0.0
    roll: float = 0.0
    viseme: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", MappingProxyType(dict(self.points)))


@dataclass(frozen=True, slots=True)
class MouthCue:
    """One mouth shape shown from ``start`` to ``end`` seconds of the animation: Rhubarb Lip Sync's
    letters, ``A``-``H``, or ``X`` at rest (see ``toonvec.voice.visemes``)."""

    start: float
    end: float
    value: str


# --- drawer -------------------------------------------------------------------------------


class Op(str, enum.Enum):
    """A pen operation. A str, so recordings compare and print as their names."""

    MOVE_TO = "move_to"
    LINE_TO = "line_to"
    CURVE_TO = "curve_to"
    CLOSE_PATH = "close_path"

    @property
    def arity(self) -> int:
        """How many points the operation takes."""
        return _ARITY[self]


_ARITY = {Op.MOVE_TO: 1, Op.LINE_TO: 1, Op.CURVE_TO: 3, Op.CLOSE_PATH: 0}


@dataclass(frozen=True, slots=True)
class PathOp:
    """One pen call: ``op`` and its points (1 for move/line, 3 for curve, 0 for close).

    An unknown operation or a wrong number of points is refused here, once,
    so no backend ever meets one.
    """

    op: Op
    points: tuple[Point, ...] = ()

    def __post_init__(self) -> None:
        op = self.op
        if type(op) is not Op:  # a drawer passes an Op: no enum lookup (a frame makes hundreds)
            try:
                op = Op(op)
            except ValueError:
                raise ValueError(f"unknown pen operation {self.op!r}") from None
            object.__setattr__(self, "op", op)
        if len(self.points) != _ARITY[op]:
            raise ValueError(f"{op.value} takes {op.arity} points, not {len(self.points)}")


Recording = tuple[PathOp, ...]


@dataclass(frozen=True, slots=True)
class Gradient:
    """A gradient paint in canvas coordinates: linear from ``start`` to ``end``, or radial, a circle
    centred on ``start`` through ``end``. ``stops`` are (offset 0..1, ``#rrggbb``, opacity 0..1) in
    order; beyond the ends the end colours hold (SVG's pad)."""

    kind: str
    start: Point
    end: Point
    stops: tuple[tuple[float, str, float], ...]

    def mapped(self, move: Callable[[Point], Point]) -> Gradient:
        """The gradient with its two points moved (a similarity keeps a radial one circular)."""
        return replace(self, start=move(self.start), end=move(self.end))


@dataclass(frozen=True, slots=True)
class Shape:
    """One path of a face part, painted with one fill and/or stroke.

    ``part`` is the group it belongs to (``hair``, ``face``, ``left-eye``...),
    ``name`` is unique within the drawing. Colours are ``#rrggbb`` or ``None``.
    Strokes have round caps and joins everywhere (OpenCV draws no other).
    ``opacity`` (0..1) scales fill and stroke alike; a shape of an artist's rig
    that is swapped out (an open eye under its blink layer, a mouth shape not
    chosen) keeps its geometry and has opacity 0, so the topology stays.
    ``fill_gradient``/``stroke_gradient`` paint with a gradient instead of the
    colour, which stays as the gradient's mean for a backend that has none.
    """

    part: str
    name: str
    path: Recording
    fill: str | None
    stroke: str | None
    stroke_width: float
    opacity: float = 1.0
    fill_gradient: Gradient | None = None
    stroke_gradient: Gradient | None = None
    #: The name a vector editor shows for it (an artist's layer label), kept on the SVG output.
    label: str = ""


@dataclass(frozen=True, slots=True)
class Drawing:
    """A face drawn on a ``width`` x ``height`` canvas; shapes paint in order (first is bottom).

    The shapes are shown turned by ``rotation`` degrees (clockwise on screen)
    about ``pivot``: the head's roll. It stays a transform rather than being
    baked into the paths, so animated formats write one angle per keyframe
    instead of moving every vertex (``toonvec.draw.drawing.baked`` gives the
    plain paths).
    """

    width: int
    height: int
    shapes: tuple[Shape, ...]
    title: str = ""
    rotation: float = 0.0
    pivot: Point = (0.0, 0.0)

    @property
    def parts(self) -> tuple[str, ...]:
        """Part names in painting order, each once."""
        return tuple(dict.fromkeys(s.part for s in self.shapes))

    def only(self, *parts: str) -> Drawing:
        """The same drawing with just the given parts (to compare renderers part by part)."""
        return replace(self, shapes=tuple(s for s in self.shapes if s.part in parts))

    def signature(self) -> tuple[tuple[str, str, tuple[str, ...]], ...]:
        """What must not change between frames of one animation."""
        return tuple((s.part, s.name, tuple(op.op.value for op in s.path)) for s in self.shapes)


# --- pipeline -----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Animation:
    """``frame_count`` drawings at ``fps``, all on a ``width`` x ``height`` canvas.

    ``frames()`` starts a fresh stream each time it is called, so an exporter
    that needs two passes (or a size-bounded retry) never holds every frame in
    memory unless it chooses to. Frame k is shown at time k / fps. Every
    drawing has the same topology (same shapes, same path operations).
    ``source_frames``, when given, yields the input video frame (BGR) shown
    at each output frame, for side-by-side previews. ``frame_range(start, stop)``,
    when given, yields the drawings of frames ``start`` to ``stop - 1`` alone (what
    ``frames()`` would yield there), so an exporter may draw pieces on several cores;
    a copy with other frames (``dataclasses.replace``) must replace or drop it too.
    """

    width: int
    height: int
    fps: float
    frame_count: int
    frames: Callable[[], Iterator[Drawing]]
    title: str = "toonvec"
    source_frames: Callable[[], Iterator[np.ndarray]] | None = None
    #: The clip the animation was made from ("" when there is none), where its sound is read:
    #: frame 0 shows the clip at ``start`` seconds, so the sound's window is ``start`` to
    #: ``start + duration``.
    clip: str = ""
    start: float = 0.0
    frame_range: Callable[[int, int], Iterator[Drawing]] | None = None
    #: The mouth's shapes as timed cues (from the voice, or read off the tracked mouth), for the
    #: cue formats; made on demand, as drawings are.
    mouth_cues: Callable[[], tuple[MouthCue, ...]] | None = None

    @property
    def duration(self) -> float:
        return self.frame_count / self.fps


# --- outputs ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ExportReport:
    """The outcome of one export.

    ``bytes`` is the size on disk (the sum over frame files for frame
    sequences); ``gzipped_bytes`` the gzip size, for formats that are served
    or stored compressed (Lottie, SVG, TGS). ``keyframes_kept`` /
    ``keyframes_total`` count path keyframes written against one per path per
    frame, and ``max_error`` is the largest distance in pixels, over every
    frame, between any vertex or tangent control point the player will show
    and the exact drawing: a bound on how far the drawn curve moved. Raster
    formats leave the vector fields ``None``. ``tolerance`` is the one finally
    used (TGS may raise it to fit the size limit). ``warnings`` are what the
    user must know about the run (a clip kept partially, for one).
    """

    format: str
    path: str
    frames: int
    duration: float
    bytes: int
    gzipped_bytes: int | None = None
    keyframes_kept: int | None = None
    keyframes_total: int | None = None
    max_error: float | None = None
    tolerance: float | None = None
    warnings: tuple[str, ...] = ()
    #: What the tracker detected in the source (frame-index ranges): blinks drawn shut, and
    #: frames too dark or unsure to trust, drawn eased towards the last reliable pose.
    blinks: tuple[tuple[int, int], ...] = ()
    unreliable: tuple[tuple[int, int], ...] = ()
