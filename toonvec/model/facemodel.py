"""The cartoon face model: 72 named points, FAPU-like parameters, oblique weights, style.

Names follow FACE_MODEL.md (simplified MPEG-4 feature points). "Left" and
"right" are the subject's: the subject's right eye (3.2, 3.4, 3.6, 3.8, 3.12)
is on the image's left. Coordinates are model units on the model's canvas,
x to the right and y down.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from ..contracts import Point

HAIR_POINTS: tuple[str, ...] = tuple(f"hair.{i}" for i in range(1, 24))
CONTOUR_POINTS = ("11.1", "11.2", "11.3", "11.2a", "11.3a", "10.9", "10.10", "2.13", "2.14", "2.1")
EAR_POINTS = ("10.1", "10.2", "10.7", "10.8")
NOSE_POINTS = ("9.1", "9.2", "9.3", "9.4", "9.5", "9.6", "9.13", "9.14", "9.15")
BROW_POINTS = ("4.2", "4.4", "4.4a", "4.6", "4.1", "4.3", "4.3a", "4.5")
EYE_POINTS = ("3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "3.7", "3.8", "3.11", "3.12")
MOUTH_POINTS = ("8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3")

POINT_NAMES: tuple[str, ...] = (
    HAIR_POINTS + CONTOUR_POINTS + EAR_POINTS + NOSE_POINTS + BROW_POINTS + EYE_POINTS + MOUTH_POINTS
)

#: The largest head yaw toonvec draws, in degrees: a model's ``max_turn`` is reached there.
MAX_YAW = 30.0

STYLE_KEYS = ("hair", "skin", "nose", "brow", "eye", "iris", "pupil", "lips", "mouth")

#: The model points an extra shape can follow, by name: its vertices are bound to these by
#: moving least squares (``toonvec.deform``), so it moves, rolls and turns with them.
FOLLOW: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "head": tuple(f"hair.{i}" for i in range(1, 17)) + ("11.1", "11.2", "11.3", "11.2a", "11.3a", "10.9", "10.10",
                                                         "2.13", "2.14", "2.1", "10.1", "10.2", "10.7", "10.8"),
    "eyes": ("3.7", "3.8", "3.11", "3.12", "9.6", "9.3"),
    "temples": ("3.7", "3.8", "9.6", "9.3", "10.1", "10.2", "10.9", "10.10"),
    "upper-lip": ("8.1", "8.3", "8.4", "9.15", "9.4", "9.5", "10.9", "10.10"),
    "jaw": ("2.1", "2.13", "2.14", "10.9", "10.10", "8.1", "8.2", "8.3", "8.4", "9.15", "10.7", "10.8"),
    "chin": ("2.1", "2.13", "2.14", "8.2", "8.3", "8.4", "2.3"),
    "cheeks": ("9.4", "9.5", "8.3", "8.4", "10.9", "10.10", "3.7", "3.8", "3.11", "3.12", "3.3", "3.4"),
    "forehead": ("11.1", "11.2", "11.3", "11.2a", "11.3a", "4.1", "4.2", "4.3", "4.4", "4.5", "4.6"),
    # The lid's crease: between the eye's corners and the brow, so it rises part way with a raised
    # brow, and stays when the lids shut (the lids themselves are not among the points).
    "lids": ("3.7", "3.8", "3.11", "3.12", "4.1", "4.2", "4.3", "4.4", "4.5", "4.6"),
    # No points: the body's own shapes (a shirt, a tie) stay where they are drawn, level, as the
    # built-in clothes do, whatever the head does.
    "body": (),
})
#: Where an extra is painted: ``back`` under the body (long hair behind the shoulders), ``body``
#: over the clothes and under the head (a shirt, a collar, a tie; kept level like the clothes), ``hair``
#: in place of the 23-point hair, ``face`` over the face (stubble, a beard, age marks), ``front``
#: over everything (a moustache, glasses, a hat's brim).
LAYERS = ("back", "body", "hair", "face", "front")
#: ``fill``: a closed outline, filled and stroked as its style says; ``line``: a tapered stroke
#: through its points; ``stroke``: an open path stroked at the style's width.
KINDS = ("fill", "line", "stroke")
#: Parts the built-ins (and any model) can wear through a style key of the same name, drawn from
#: their own points when the model has no extra of that part (``shirt`` brings its collar; a
#: ``tie`` is worn on a shirt).
WEARABLE = ("glasses", "beard", "moustache", "goatee", "stubble", "hat", "shirt", "tie")
#: The body's proportions (drawn under every face, and what a shirt or tie is cut to): the neck's
#: half-width as a share of the jaw's half-width; the top of the shoulders, as a share of the way
#: from the chin to the canvas's bottom edge; the shoulders' half-width as a share of the face width.
NECK_WIDTH = 0.55
SHOULDER_LINE = 0.55
SHOULDER_WIDTH = 0.9


def default_oblique_weights() -> dict[str, float]:
    """Algorithm 2.4's per-point x-shift weights (a point moves by ``-weight * t``).

    Face-front points (forehead middle, nose, mouth middle) move the full ``t``,
    the contour, cheeks, forehead ends, hair and ears half of it; eyes and brows
    sit between, their inner ends nearer the front than their outer ends, so
    the nearer half of the face widens and the farther half narrows.
    """
    w: dict[str, float] = {name: 0.5 for name in HAIR_POINTS + CONTOUR_POINTS + EAR_POINTS}
    w["11.1"] = 1.0
    w["11.2a"] = w["11.3a"] = 0.75
    w["2.1"] = 0.8
    w.update({name: 1.0 for name in NOSE_POINTS})
    w.update({"4.2": 0.85, "4.1": 0.85, "4.4": 0.75, "4.3": 0.75, "4.4a": 0.7, "4.3a": 0.7, "4.6": 0.6, "4.5": 0.6})
    w.update({"3.11": 0.85, "3.12": 0.85, "3.7": 0.65, "3.8": 0.65})
    w.update({name: 0.75 for name in ("3.1", "3.2", "3.3", "3.4", "3.5", "3.6")})
    w.update({"8.1": 1.0, "8.2": 1.0, "2.2": 1.0, "2.3": 1.0, "8.9": 0.95, "8.10": 0.95, "8.3": 0.85, "8.4": 0.85})
    return w


@dataclass(frozen=True, slots=True)
class PartStyle:
    """Fill and stroke of one kind of shape; ``None`` means no fill / no stroke."""

    fill: str | None
    stroke: str | None
    width: float


@dataclass(frozen=True, slots=True)
class ModelParameters:
    """The model side of the geometric ratio principle, in model units.

    ``eye_height`` is H'eye, ``mouth_width`` W'mouth, ``mouth_height`` H'mouth,
    ``upper_lip_height``/``lower_lip_height`` H'upperlip/H'lowerlip,
    ``brow_height``/``brow_height_outer`` H'eyebrow (at 4.4/4.3) and H''eyebrow
    (at 4.4a/4.3a), ``ear_offset`` W_ear (mid-eye to ear), ``mouth_point`` the
    basic mouth point M_model. The rest is drawing style: iris and pupil radii,
    Chaikin passes for the hair polygon (0 draws the seed's plain polygon), and
    the largest head turn ``max_turn`` the model allows.
    """

    eye_height: float
    mouth_width: float
    mouth_height: float
    upper_lip_height: float
    lower_lip_height: float
    brow_height: float
    brow_height_outer: float
    ear_offset: float
    mouth_point: Point
    iris_radius: float
    pupil_radius: float
    hair_smoothing: int
    max_turn: float


@dataclass(frozen=True, slots=True)
class Extra:
    """A shape beyond the 72 points (the hair's own silhouette, glasses, a beard, a fold), authored
    in model units on the neutral face and bound to the points ``FOLLOW[follow]`` names.

    ``weights`` and ``offsets`` are the binding, fixed when the model is built: a frame's vertices
    are ``weights @ controls + offsets`` (one matrix product), so every frame has the same
    operations and the keyframed formats morph it vertex by vertex.
    """

    part: str
    name: str
    style: str
    kind: str
    layer: str
    follow: str
    points: tuple[Point, ...]
    smooth: bool = True
    weights: Any = field(default=None, compare=False, repr=False)
    offsets: Any = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class FaceModel:
    """A validated face model; build it with :func:`toonvec.model.load_model`."""

    name: str
    description: str
    width: int
    height: int
    points: Mapping[str, Point]
    parameters: ModelParameters
    oblique_weights: Mapping[str, float]
    style: Mapping[str, PartStyle]
    source: str = field(default="", compare=False)
    extras: tuple[Extra, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", MappingProxyType(dict(self.points)))
        object.__setattr__(self, "oblique_weights", MappingProxyType(dict(self.oblique_weights)))
        object.__setattr__(self, "style", MappingProxyType(dict(self.style)))

    @property
    def mid_eye(self) -> Point:
        """P_mideye: the midpoint of the two pupils."""
        (x1, y1), (x2, y2) = self.points["3.5"], self.points["3.6"]
        return ((x1 + x2) / 2.0, (y1 + y2) / 2.0)

    def turn_for_yaw(self, degrees: float) -> float:
        """Algorithm 2.4's ``t`` for a head yaw in degrees (positive: the face turns towards the image's
        left, the subject's right), linear up to ``MAX_YAW``, where ``max_turn`` is reached."""
        limit = self.parameters.max_turn
        return limit * max(-1.0, min(1.0, degrees / MAX_YAW))

    @property
    def inter_ocular(self) -> float:
        """Distance between the pupils: the natural unit for tolerances."""
        (x1, y1), (x2, y2) = self.points["3.5"], self.points["3.6"]
        return float(((x1 - x2) ** 2 + (y1 - y2) ** 2) ** 0.5)
