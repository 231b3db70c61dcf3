"""Loading face models: built-in names or files, always validated.

A model file is untrusted input. It is parsed with :mod:`toonvec.jsonio`
(size bound, no NaN), validated against ``face-model.schema.json``, then
checked for what a schema cannot say: every point near the canvas.
"""

from __future__ import annotations

import json
import math
import os
from importlib import resources
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..errors import ModelError
from ..jsonio import parse_json, read_json, validate
from .facemodel import FOLLOW, LAYERS, WEARABLE, Extra, FaceModel, ModelParameters, PartStyle, default_oblique_weights
from .wearables import wearable_extras

MAX_MODEL_BYTES = 1_000_000
SCHEMA = "face-model.schema.json"
#: How far outside the canvas a point may lie, as a fraction of the canvas size.
CANVAS_MARGIN = 0.25


def builtin_path(name: str) -> Any:
    """The packaged file of a built-in model (a Traversable; a real path in an installed package)."""
    return resources.files("toonvec").joinpath(f"model/builtin/{name}.json")


def builtin_names() -> tuple[str, ...]:
    """Names of the models that ship with toonvec."""
    folder = resources.files("toonvec").joinpath("model/builtin")
    return tuple(sorted(p.name[: -len(".json")] for p in folder.iterdir() if p.name.endswith(".json")))


def load_model(name_or_path: str | os.PathLike[str]) -> FaceModel:
    """A built-in model by name, or a model file by path."""
    text = str(name_or_path)
    if text in builtin_names():
        resource = builtin_path(text)
        return model_from_dict(parse_json(resource.read_bytes(), source=text, error=ModelError), source=text)
    path = Path(text)
    if path.suffix.lower() == ".svg":  # an artist's drawing, rigged from its own geometry
        from ..rig.load import load_rig

        return load_rig(path, reference=load_model("male"))
    if not path.exists() and path.suffix != ".json":
        names = ", ".join(builtin_names())
        raise ModelError(f"no such model file, and not a built-in model ({names})", path=text)
    data = read_json(path, max_bytes=MAX_MODEL_BYTES, error=ModelError, what="face model file")
    return model_from_dict(data, source=str(path))


def model_from_dict(data: Any, *, source: str) -> FaceModel:
    """Validate parsed JSON and build the model."""
    validate(data, SCHEMA, source=source, error=ModelError)
    width, height = data["canvas"]["width"], data["canvas"]["height"]
    points = {name: (float(x), float(y)) for name, (x, y) in data["points"].items()}
    for name, (x, y) in points.items():
        _check_on_canvas(f"points/{name}", (x, y), width, height, source)
    p = data["parameters"]
    _check_on_canvas("parameters/mouth_point", p["mouth_point"], width, height, source)
    (x5, y5), (x6, y6) = points["3.5"], points["3.6"]
    eye_distance = math.hypot(x5 - x6, y5 - y6)
    if eye_distance <= 0:
        raise ModelError("field points/3.5: the pupils 3.5 and 3.6 coincide", path=source)
    iris = float(p.get("iris_radius", 0.11 * eye_distance))
    params = ModelParameters(
        eye_height=float(p["eye_height"]),
        mouth_width=float(p["mouth_width"]),
        mouth_height=float(p["mouth_height"]),
        upper_lip_height=float(p["upper_lip_height"]),
        lower_lip_height=float(p["lower_lip_height"]),
        brow_height=float(p["brow_height"]),
        brow_height_outer=float(p["brow_height_outer"]),
        ear_offset=float(p["ear_offset"]),
        mouth_point=(float(p["mouth_point"][0]), float(p["mouth_point"][1])),
        iris_radius=iris,
        pupil_radius=float(p.get("pupil_radius", 0.45 * iris)),
        hair_smoothing=int(p.get("hair_smoothing", 0)),
        max_turn=float(p.get("max_turn", 0.12 * width)),
    )
    weights = default_oblique_weights()
    weights.update({k: float(v) for k, v in data.get("oblique_weights", {}).items()})
    style = {key: PartStyle(s["fill"], s["stroke"], float(s["width"])) for key, s in data["style"].items()}
    extras = tuple(_extra(i, e, points, style, width, height, source) for i, e in enumerate(data.get("extras", ())))
    _check_layers(extras, source)
    worn = {e.part for e in extras}
    for key in WEARABLE:  # a style key alone dresses the model in the plain cut of the part
        if key in style and key not in worn:
            extras += tuple(bind_extra(e, points) for e in wearable_extras(key, points, height, style, worn))
    _check_layers(extras, source)
    return FaceModel(
        name=data["name"],
        description=data.get("description", ""),
        width=width,
        height=height,
        points=points,
        parameters=params,
        oblique_weights=weights,
        style=style,
        source=source,
        extras=extras,
    )


def bind_extra(extra: Extra, points: Any) -> Extra:
    """``extra`` with its vertices bound to the points it follows (``points``: the model's)."""
    import numpy as np

    from ..deform import mls_weights

    controls = np.array([points[n] for n in FOLLOW[extra.follow]], dtype=float)
    weights, offsets = mls_weights(np.array(extra.points, dtype=float), controls)
    return replace(extra, weights=weights, offsets=offsets)


#: Parts the 72-point drawing paints itself: an extra may not take their names (but ``hair``,
#: which the hair's own silhouette replaces).
DRAWN_PARTS = ("body", "left-ear", "right-ear", "face", "fringe", "nose", "left-eyebrow", "right-eyebrow", "left-eye",
               "right-eye", "mouth")


def _check_layers(extras: tuple[Extra, ...], source: str) -> None:
    """Each part in one layer, in one run (a format makes one group of each part), named apart
    from the drawing's own parts; the hair's own outline only in the hair's place."""
    seen: dict[str, str] = {}
    previous = None
    for i, e in enumerate(sorted(extras, key=lambda e: LAYERS.index(e.layer))):
        if e.part in DRAWN_PARTS or (e.part == "hair") != (e.layer == "hair"):
            raise ModelError(f"field extras: part '{e.part}' cannot be an extra in layer '{e.layer}'", path=source)
        if (e.layer == "body") != (e.follow == "body"):  # the body's layer is drawn level: only its shapes
            raise ModelError(f"field extras: shape '{e.name}' in layer '{e.layer}' cannot follow '{e.follow}' "
                             "(the 'body' layer and the 'body' points go together)", path=source)
        if e.part in seen and (seen[e.part] != e.layer or previous != e.part):
            raise ModelError(f"field extras: the shapes of part '{e.part}' must be listed together, in one layer",
                             path=source)
        seen[e.part], previous = e.layer, e.part
    for e in extras:
        if not (e.name == e.part or e.name.startswith(e.part + "-")):
            raise ModelError(f"field extras: shape '{e.name}' must be named after its part '{e.part}'", path=source)
    names = [e.name for e in extras]
    if len(set(names)) != len(names):
        raise ModelError("field extras: two shapes share a name", path=source)


def _extra(index: int, e: Any, points: dict[str, tuple[float, float]], style: dict[str, PartStyle],
           width: int, height: int, source: str) -> Extra:
    where = f"extras/{index}"
    if e["style"] not in style:
        raise ModelError(f"field {where}/style: the style has no '{e['style']}'", path=source)
    if e["kind"] == "fill" and len(e["points"]) < 3:
        raise ModelError(f"field {where}/points: a filled outline needs at least 3 points", path=source)
    for k, p in enumerate(e["points"]):
        _check_on_canvas(f"{where}/points/{k}", p, width, height, source)
    extra = Extra(part=e["part"], name=e["name"], style=e["style"], kind=e["kind"], layer=e["layer"],
                  follow=e["follow"], points=tuple((float(x), float(y)) for x, y in e["points"]),
                  smooth=bool(e.get("smooth", True)))
    return bind_extra(extra, points)


def model_to_dict(model: FaceModel) -> dict[str, Any]:
    """The JSON form of a model (what :func:`model_from_dict` reads back)."""
    p = model.parameters
    return {
        "format": "toonvec-face-model/1",
        "name": model.name,
        "description": model.description,
        "canvas": {"width": model.width, "height": model.height},
        "points": {k: [x, y] for k, (x, y) in model.points.items()},
        "parameters": {
            "eye_height": p.eye_height,
            "mouth_width": p.mouth_width,
            "mouth_height": p.mouth_height,
            "upper_lip_height": p.upper_lip_height,
            "lower_lip_height": p.lower_lip_height,
            "brow_height": p.brow_height,
            "brow_height_outer": p.brow_height_outer,
            "ear_offset": p.ear_offset,
            "mouth_point": list(p.mouth_point),
            "iris_radius": p.iris_radius,
            "pupil_radius": p.pupil_radius,
            "hair_smoothing": p.hair_smoothing,
            "max_turn": p.max_turn,
        },
        "oblique_weights": dict(model.oblique_weights),
        "style": {k: {"fill": s.fill, "stroke": s.stroke, "width": s.width} for k, s in model.style.items()},
    } | ({"extras": [extra_to_dict(e) for e in model.extras]} if model.extras else {})


def extra_to_dict(e: Extra) -> dict[str, Any]:
    return {"part": e.part, "name": e.name, "style": e.style, "kind": e.kind, "layer": e.layer, "follow": e.follow,
            "smooth": e.smooth, "points": [[x, y] for x, y in e.points]}


def dump_model(model: FaceModel) -> str:
    return json.dumps(model_to_dict(model), indent=1)


def _check_on_canvas(field: str, point: Any, width: int, height: int, source: str) -> None:
    x, y = float(point[0]), float(point[1])
    mx, my = CANVAS_MARGIN * width, CANVAS_MARGIN * height
    if not (-mx <= x <= width + mx and -my <= y <= height + my):
        raise ModelError(
            f"field {field}: ({x:g}, {y:g}) is far outside the {width}x{height} canvas", path=source
        )
