"""toonvec model: a face model from one photo (#10), on real public-domain portraits.

Photos, none committed: scikit-image's ``astronaut.png`` (Eileen Collins, NASA; public domain),
matplotlib's ``grace_hopper.jpg`` (Grace Hopper, US Navy; public domain: glasses and a cap) and
the shared ``portrait-obama.jpg`` (White House; public domain: smiling with teeth, the
not-neutral case). Each model must validate, draw, drive the shared clip in every format, put
its points back on the photo's landmarks, take the photo's skin and hair colours, and the hair
outlines must differ the way the photos do.
"""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import SHARED_DATA
from players import MIN_IOU, agreement, rlottie_frame, schema_errors

import toonvec
from toonvec.cli import main
from toonvec.draw import draw_face
from toonvec.formats.raster import render_rgba
from toonvec.model import load_model

#: Named points the photo gives unchanged (the lids, pupils, inner lips, lower lip, chin and jaw
#: angles are made neutral: pupils centred between the lids, an open mouth closed, the jaw up).
MEASURED = ("3.8", "3.12", "3.7", "3.11", "4.2", "4.4", "4.4a", "4.6", "4.1", "4.3", "4.3a", "4.5",
            "9.1", "9.2", "9.3", "9.4", "9.5", "9.15", "8.3", "8.4", "8.1", "8.9", "8.10",
            "10.9", "10.10")


def _need(module: str):
    try:
        return __import__(module)
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail(f"{module} is missing: the test extra installs it")
        pytest.skip(f"{module} is not installed (pip install -e '.[test]')")


@pytest.fixture(scope="module")
def photos(tmp_path_factory) -> dict[str, Path]:
    """The portraits as files: astronaut from scikit-image, Grace Hopper from matplotlib, Obama from ../shared."""
    _need("skimage")
    _need("matplotlib")
    from matplotlib import cbook
    from skimage import data

    folder = tmp_path_factory.mktemp("photos")
    cv2.imwrite(str(folder / "astronaut.png"), cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR))
    hopper = folder / "grace_hopper.jpg"
    hopper.write_bytes(Path(cbook.get_sample_data("grace_hopper.jpg", asfileobj=False)).read_bytes())
    out = {"astronaut": folder / "astronaut.png", "hopper": hopper}
    obama = SHARED_DATA / "portrait-obama.jpg"
    if obama.is_file():
        out["obama"] = obama
    elif os.environ.get("CI"):
        pytest.fail(f"{obama} is missing: CI must have ../shared/data")
    return out


@pytest.fixture(scope="module")
def built(photos, tmp_path_factory) -> dict[str, tuple]:
    """Each photo's model file, model, report and preview, made through the library entry point."""
    folder = tmp_path_factory.mktemp("models")
    out = {}
    for name, photo in photos.items():
        model, report = toonvec.build_model(photo, folder / f"{name}.json", preview=folder / f"{name}.png")
        out[name] = (folder / f"{name}.json", model, report, folder / f"{name}.png")
    return out


def _to_photo(report, point) -> np.ndarray:
    a = np.array(report.photo_to_canvas)
    return np.linalg.solve(a[:, :2], np.asarray(point, float) - a[:, 2])


def _lab(colour) -> np.ndarray:
    bgr = np.array([[colour]], np.uint8) if not isinstance(colour, str) else np.array(
        [[[int(colour[5:7], 16), int(colour[3:5], 16), int(colour[1:3], 16)]]], np.uint8)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2LAB)[0, 0].astype(float) * (100 / 255, 1, 1) - (0, 128, 128)


def test_each_model_validates_loads_and_draws(built):
    for name, (path, model, report, preview) in built.items():
        again = load_model(path)  # schema and canvas checks, as for any model file
        assert again.points == model.points and again.style == model.style, name
        drawing = draw_face(again)
        ink = render_rgba(drawing)[..., 3] > 0
        assert ink.mean() > 0.2, name
        shown = cv2.imread(str(preview))
        assert shown is not None and shown.shape[:2] == (again.height, again.width), name
        assert report.summary().startswith("face at "), name


def test_points_lie_on_the_photo_landmarks(built, photos):
    from toonvec.tracker import track_clip

    for name, (_, model, report, _) in built.items():
        seen = next(o for o in track_clip(photos[name], smoothing=False).frames if o.found)
        unit = report.eye_distance
        errors = {n: float(np.hypot(*(_to_photo(report, model.points[n]) - seen.points[n]))) / unit for n in MEASURED}
        worst = max(errors, key=errors.get)
        assert errors[worst] < 0.03, (name, worst, errors[worst])


def test_skin_and_hair_colours_are_the_photos(built, photos):
    for name in ("astronaut", "obama"):
        if name not in built:
            continue
        _, model, report, _ = built[name]
        image = cv2.imread(str(photos[name]))
        unit = report.eye_distance

        def patch(point, radius=0.08) -> np.ndarray:
            x, y = _to_photo(report, point)
            r = max(2, round(radius * unit))
            pixels = image[round(y) - r:round(y) + r, round(x) - r:round(x) + r].reshape(-1, 3)
            return np.median(pixels, axis=0)

        p = model.points
        for side in (("3.8", "8.4"), ("3.7", "8.3")):  # the cheek: halfway from the eye's corner to the mouth's
            cheek = ((p[side[0]][0] + p[side[1]][0]) / 2, (p[side[0]][1] + p[side[1]][1]) / 2)
            distance = np.linalg.norm(_lab(patch(cheek).astype(np.uint8)) - _lab(model.style["skin"].fill))
            assert distance < 14, (name, "skin", distance)
        crown = (p["11.1"][0], p["11.1"][1] + 0.35 * (p["hair.9"][1] - p["11.1"][1]))  # above the hairline
        distance = np.linalg.norm(_lab(patch(crown).astype(np.uint8)) - _lab(model.style["hair"].fill))
        assert distance < 25, (name, "hair", distance)


def _hair_mask(model) -> np.ndarray:
    """The hair as it shows: its part, less what the face and ears are painted over."""
    drawing = draw_face(model)
    covered = render_rgba(drawing.only("face", "left-ear", "right-ear"))[..., 3] > 0
    return (render_rgba(drawing.only("hair"))[..., 3] > 0) & ~covered


def test_hair_outlines_differ_as_the_photos_do(built):
    """Collins' full, rounded hair stands out past her face at the temples; Obama's is cropped close
    to the skull; Grace Hopper's cap is tall and flat at the sides. Checked on the hair as it shows
    (the traced silhouette runs on under the face). Measured: 0.30, 0.46 and 0.59 overlap."""
    masks = {name: _hair_mask(model) for name, (_, model, _, _) in built.items()}
    names = sorted(masks)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            union = (masks[a] | masks[b]).sum()
            assert (masks[a] & masks[b]).sum() / union < 0.7, (a, b)

    def width_at_brows(name: str) -> float:
        model = built[name][1]
        row = round(min(model.points["4.4"][1], model.points["4.3"][1]))
        cols = np.nonzero(masks[name][row])[0]
        return (cols.max() - cols.min()) / model.inter_ocular

    if "obama" in built:
        assert width_at_brows("astronaut") > width_at_brows("obama") + 0.2


def _long_haired(photo: Path, out: Path) -> Path:
    """The astronaut with long hair: her own hair's texture down both sides of her face, from the
    temples to two eye distances below the chin (placed by her landmarks, soft-edged)."""
    from toonvec.tracker import track_clip

    image = cv2.imread(str(photo))
    seen = next(o for o in track_clip(photo, smoothing=False).frames if o.found)
    p, u = seen.points, seen.eye_distance
    (lx, ly), (rx, _), (cx, cy) = p["10.10"], p["10.9"], p["2.1"]
    crown = image[round(ly - 1.4 * u):round(ly - 0.7 * u), round(lx):round(rx)]  # her hair, above the forehead
    tile = np.tile(crown, (image.shape[0] // crown.shape[0] + 1, image.shape[1] // crown.shape[1] + 1, 1))
    mask = np.zeros(image.shape[:2], np.uint8)
    for x, side in ((lx, -1), (rx, 1)):
        inner, outer = x - side * 0.05 * u, x + side * 1.0 * u
        neck = cx + side * 0.45 * u
        poly = [(inner, ly - 0.4 * u), (x - side * 0.1 * u, cy), (neck, cy + 0.3 * u), (neck, cy + 2.0 * u),
                (outer, cy + 2.0 * u), (outer, ly - 0.4 * u)]
        cv2.fillPoly(mask, [np.round(poly).astype(np.int32)], 1)
    soft = cv2.GaussianBlur(mask.astype(float), (7, 7), 0)[..., None]
    cv2.imwrite(str(out), (image * (1 - soft) + tile[:image.shape[0], :image.shape[1]] * soft).astype(np.uint8))
    return out


def test_long_hair_hangs_past_the_jaw_beside_the_neck(photos, built, tmp_path):
    """Hair past the jaw is traced to its ends, outside the jaw's line, and not closed under the chin
    like a hood (a row under the chin used to walk out from the chin's x and stop at the shirt)."""
    model, _ = toonvec.build_model(_long_haired(photos["astronaut"], tmp_path / "long.png"))
    short = built["astronaut"][1]
    p, u = model.points, model.inter_ocular
    for end, jaw, side in (("hair.1", "2.14", -1), ("hair.16", "2.13", 1)):
        assert p[end][1] > p["2.1"][1] + 0.5 * u, (end, p[end], p["2.1"])  # below the chin
        assert side * (p[end][0] - p[jaw][0]) > 0.3 * u, (end, p[end], p[jaw])  # outside the jaw
        assert short.points[end][1] < p["2.1"][1], end  # her own hair ends above the chin
    hair = _hair_mask(model)
    x, y = p["2.1"]
    below = hair[round(y) + 4:round(y + u), round(x - 0.2 * u):round(x + 0.2 * u)]
    assert below.mean() < 0.05  # none under the chin: the neck shows between the two sides
    assert hair[round(p["2.1"][1] + 0.5 * u)].sum() > 0.5 * u  # while it hangs beside the neck


def test_a_bald_head_is_drawn_bald(photos, tmp_path):
    """Obama with his hair painted over in his forehead's colour (the hair region toonvec found on
    the real photo, widened and soft-edged): the model says bald and draws the crown as skin, without the hair's sheen."""
    from toonvec.portrait.photo import find_face
    from toonvec.portrait.segment import segment

    if "obama" not in photos:
        pytest.skip("the shared Obama portrait is not here")
    sitting = find_face(photos["obama"])
    regions = segment(sitting.image, sitting.points, sitting.roll)
    height, width = sitting.image.shape[:2]
    hair = cv2.warpAffine(regions.hair * 255, cv2.invertAffineTransform(regions.matrix), (width, height))
    hair = cv2.dilate(hair, np.ones((9, 9), np.uint8))
    p, u = sitting.points, sitting.eye_distance
    x, y = (p["4.4"][0] + p["4.3"][0]) / 2, min(p["4.4"][1], p["4.3"][1]) - 0.45 * u
    forehead = sitting.image[round(y - 0.1 * u):round(y + 0.1 * u), round(x - 0.3 * u):round(x + 0.3 * u)]
    skin = np.clip(forehead.reshape(-1, 3).mean(0) + np.random.default_rng(1).normal(0, 4, sitting.image.shape), 0, 255)
    soft = cv2.GaussianBlur(hair.astype(float) / 255, (15, 15), 0)[..., None]
    bald = tmp_path / "bald.png"
    cv2.imwrite(str(bald), (sitting.image * (1 - soft) + skin * soft).astype(np.uint8))
    model, report = toonvec.build_model(bald)
    assert report.bald and "; bald" in report.summary()
    assert np.linalg.norm(_lab(model.style["hair"].fill) - _lab(model.style["skin"].fill)) < 6  # the crown is skin
    assert "sheen" not in model.style


def test_a_greyscale_photo_gives_a_grey_palette(photos, tmp_path):
    grey = tmp_path / "grey.png"
    cv2.imwrite(str(grey), cv2.cvtColor(cv2.imread(str(photos["astronaut"])), cv2.COLOR_BGR2GRAY))
    model, report = toonvec.build_model(grey)
    assert report.grey
    for key, style in model.style.items():
        for colour in (style.fill, style.stroke):
            if colour is not None:
                r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
                assert max(r, g, b) - min(r, g, b) <= 2, (key, colour)


def test_warnings_say_what_the_photo_is(built):
    assert any("mouth open" in w for w in built["astronaut"][2].warnings) is True
    assert any("glasses" in w for w in built["hopper"][2].warnings)
    assert not any("glasses" in w for w in built["astronaut"][2].warnings)
    if "obama" in built:
        assert any("smiling" in w for w in built["obama"][2].warnings)
        assert not any("glasses" in w for w in built["obama"][2].warnings)


def test_the_model_drives_the_clip_in_every_format(built, obama_track, tmp_path):
    from toonvec.formats.registry import exporters
    from toonvec.tracker import save_track

    track = tmp_path / "obama.track.json"
    save_track(obama_track, track)
    model_file = built["astronaut"][0]
    load_model(model_file)  # a model the loader refuses fails here, before any export
    for exporter in exporters().values():
        if exporter.name == "m4a":
            continue  # sound only: no face in it
        out = tmp_path / (f"out-{exporter.name}" + (exporter.extensions[0] if exporter.extensions else ""))
        extra = {"player_url": "lottie.min.js"} if exporter.name == "lottie-html" else {}
        report = toonvec.export(track, out, format=exporter.name, model=str(model_file), **extra)
        assert out.exists() and report.frames == 60, exporter.name
    doc = json.loads((tmp_path / "out-lottie.json").read_text())
    assert schema_errors(doc) == []
    sticker = json.loads(gzip.decompress((tmp_path / "out-tgs.tgs").read_bytes()))
    assert schema_errors(sticker) == []
    from toonvec.pipeline import animation_from_track, load_source

    for name, (path, _, _, _) in built.items():  # every photo's model, as Lottie, against the reference raster
        lottie = tmp_path / f"{name}.json"
        toonvec.export(track, lottie, model=str(path))
        doc = json.loads(lottie.read_text())
        assert schema_errors(doc) == [], name
        anim = animation_from_track(load_source(track), load_model(path), size=512)
        reference = render_rgba(list(anim.frames())[40])
        assert agreement(rlottie_frame(doc, 40, 512, 512), reference) >= MIN_IOU, name
    frames = sorted((tmp_path / "out-png-frames").glob("frame_*.png"))
    assert len(frames) == 60
    video = cv2.VideoCapture(str(tmp_path / "out-mp4.mp4"))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == 60
    video.release()


def test_a_frame_of_a_clip(obama_clip, tmp_path):
    model, report = toonvec.build_model(obama_clip, frame=48)
    assert report.eye_distance > 40 and len(model.points) == 72


def _run(capsys, *argv) -> tuple[int, list[str]]:
    code = main(list(map(str, argv)))
    lines = [line for line in capsys.readouterr().err.splitlines() if line]
    return code, lines


def test_bad_photos_are_one_line_naming_the_photo(photos, tmp_path, capsys):
    astronaut = cv2.imread(str(photos["astronaut"]))
    text = tmp_path / "notes.jpg"
    text.write_text("not a picture")
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((400, 400, 3), 128, np.uint8))
    small = tmp_path / "small.png"
    cv2.imwrite(str(small), cv2.resize(astronaut, None, fx=0.88, fy=0.88, interpolation=cv2.INTER_AREA))
    pair = tmp_path / "pair.png"
    cv2.imwrite(str(pair), cv2.hconcat([astronaut, astronaut]))
    tilted = tmp_path / "tilted.png"
    turn = cv2.getRotationMatrix2D((227, 125), 40, 1.0)  # about Collins' face
    cv2.imwrite(str(tilted), cv2.warpAffine(astronaut, turn, astronaut.shape[1::-1], borderMode=cv2.BORDER_REPLICATE))
    cases = [
        (text, (), 3, "notes.jpg"),
        (tilted, (), 2, "tilted"),
        (tmp_path / "missing.jpg", (), 3, "no such file"),
        (blank, (), 4, "no face found"),
        (small, (), 2, "too small"),
        (pair, (), 2, "several faces"),
        (photos["astronaut"], ("--face", "3"), 4, "there is no face 3"),
        (photos["astronaut"], ("--frame", "2"), 3, "has no frame 2"),
        (photos["hopper"], ("--strict",), 2, "glasses"),
    ]
    for photo, extra, code, words in cases:
        out = tmp_path / "me.json"
        got, lines = _run(capsys, "model", photo, "-o", out, *extra)
        assert got == code and len(lines) == 1, (photo, extra, got, lines)
        assert str(photo.name) in lines[0] and words in lines[0], lines
        assert not out.exists() and not list(tmp_path.glob(".*me*")), (photo, extra)


def test_several_faces_with_face_picks_one(photos, tmp_path):
    pair = tmp_path / "pair.png"
    astronaut = cv2.imread(str(photos["astronaut"]))
    cv2.imwrite(str(pair), cv2.hconcat([astronaut, astronaut]))
    _, report = toonvec.build_model(pair, face=1)
    assert report.box[0] > astronaut.shape[1] or report.box[2] < astronaut.shape[1]


def test_outputs_are_checked_before_any_work(photos, tmp_path, capsys):
    photo = tmp_path / "me.png"
    photo.write_bytes(photos["astronaut"].read_bytes())
    before = photo.read_bytes()
    out = tmp_path / "me.json"
    out.write_text("mine")
    code, lines = _run(capsys, "model", photo, "-o", out)
    assert code == 2 and "already exists" in lines[0] and out.read_text() == "mine"
    code, lines = _run(capsys, "model", photo, "-o", tmp_path / "new.json", "--preview", photo, "--force")
    assert code == 2 and "input" in lines[0] and photo.read_bytes() == before
    assert not (tmp_path / "new.json").exists()
    code, lines = _run(capsys, "model", photo, "-o", tmp_path / "me.txt")
    assert code == 2 and ".json" in lines[0]
    code, lines = _run(capsys, "model", photo, "-o", out, "--force", "--preview", tmp_path / "me.svg")
    assert code == 0 and len(lines) == 1 and "-> " in lines[0]
    assert load_model(out).name == "me" and b"<svg" in (tmp_path / "me.svg").read_bytes()


def test_a_preview_that_cannot_be_written_leaves_no_model_either(photos, tmp_path, monkeypatch):
    """The model file used to be placed before the preview was drawn, so a failed preview left it."""
    from toonvec.errors import ExportError
    from toonvec.formats import raster

    def full_disk(drawing, path, **_):
        path.write_bytes(b"half a png")
        raise ExportError("cannot write: No space left on device", path=path)

    monkeypatch.setattr(raster, "write_png", full_disk)
    photo = tmp_path / "me.png"
    photo.write_bytes(photos["astronaut"].read_bytes())
    with pytest.raises(ExportError):
        toonvec.build_model(photo, tmp_path / "me.json", preview=tmp_path / "me-preview.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["me.png"]  # no model, no preview, no temporaries


def test_a_photo_cut_through_the_hair_continues_the_head_past_its_edge(photos, tmp_path):
    """The head runs off the photo's top: the hair is traced down from the photo's edge and a
    dome continues it above (no flat top along the cut), and the summary says it was guessed."""
    cut = tmp_path / "cut.png"
    cv2.imwrite(str(cut), cv2.imread(str(photos["astronaut"]))[60:, 100:400])
    model, report = toonvec.build_model(cut, tmp_path / "cut.json")
    assert any("the head leaves the photo" in w for w in report.warnings)
    assert not any("hair region uncertain" in w for w in report.warnings)
    hair = _hair_mask(load_model(tmp_path / "cut.json"))
    above = round(model.points["11.1"][1])
    assert hair[:above].sum() > 0.5 * model.inter_ocular ** 2  # a head of hair over the forehead
    silhouette = next(e for e in model.extras if e.name == "hair-silhouette")
    _, (dx, _, dy) = report.photo_to_canvas
    edge_y = [dx * x + dy for x in (0.0, 300.0)]  # the photo's top edge (y = 0) on the canvas
    assert min(y for _, y in silhouette.points) < min(edge_y) - 0.1 * model.inter_ocular


def test_exaggerate_moves_every_point_away_from_the_mean_face(photos, tmp_path, capsys):
    mean = {n: np.mean([load_model(b).points[n] for b in ("male", "female")], axis=0) for n in MEASURED}
    plain, _ = toonvec.build_model(photos["astronaut"])
    caricature, _ = toonvec.build_model(photos["astronaut"], exaggerate=1.5)

    def spread(model) -> float:
        return float(sum(np.hypot(*(np.asarray(model.points[n]) - mean[n])) for n in MEASURED))

    assert spread(caricature) > 1.3 * spread(plain)
    code, lines = _run(capsys, "model", photos["astronaut"], "-o", tmp_path / "k.json", "--exaggerate", "9")
    assert code == 2 and "--exaggerate" in lines[0] and not (tmp_path / "k.json").exists()


def test_the_strongest_caricature_keeps_every_part_whole(photos):
    """At the largest K a narrow eye stays open (offsets shut the astronaut's smiling eyes past closed:
    a negative H'eye, an internal schema error) and the hair keeps its shape around the exaggerated
    head (its offset from the built-ins' mean hair once made streamers and a cap over the eyes)."""
    from toonvec.portrait.assemble import EXAGGERATE

    for name in ("astronaut", "hopper"):
        plain, _ = toonvec.build_model(photos[name])
        strong, _ = toonvec.build_model(photos[name], exaggerate=EXAGGERATE[1])
        assert strong.parameters.eye_height > 0.05 * strong.inter_ocular, name
        for upper, lower in (("3.2", "3.4"), ("3.1", "3.3")):
            assert strong.points[lower][1] > strong.points[upper][1], (name, upper)
        # The hair's ends stay where the plain model has them, relative to the chin (within an eye distance).
        for end in ("hair.1", "hair.16"):
            drop = lambda m: (m.points[end][1] - m.points["2.1"][1]) / m.inter_ocular  # noqa: E731
            assert abs(drop(strong) - drop(plain)) < 1.0, (name, end, drop(strong), drop(plain))
        hairline = max(strong.points[n][1] for n in ("11.1", "11.2a", "11.3a"))
        assert hairline < min(strong.points["4.4"][1], strong.points["4.3"][1]), name  # above the brows


def test_ratio_measures_are_the_photos(built, photos):
    """H'eye and W'mouth over the eye distance are the photo's, as the tracker measures them."""
    from toonvec.tracker import track_clip

    for name, (_, model, _, _) in built.items():
        seen = next(o for o in track_clip(photos[name], smoothing=False).frames if o.found).points
        model_unit = float(np.hypot(*np.subtract(np.mean([model.points["3.8"], model.points["3.12"]], axis=0),
                                                 np.mean([model.points["3.7"], model.points["3.11"]], axis=0))))
        unit = float(np.hypot(*np.subtract(np.mean([seen["3.8"], seen["3.12"]], axis=0),
                                           np.mean([seen["3.7"], seen["3.11"]], axis=0))))
        mouth = np.hypot(*np.subtract(seen["8.3"], seen["8.4"])) / unit
        eye = np.mean([np.hypot(*np.subtract(seen[a], seen[b])) for a, b in (("3.2", "3.4"), ("3.1", "3.3"))]) / unit
        assert model.parameters.mouth_width / model_unit == pytest.approx(mouth, rel=0.03), name
        assert model.parameters.eye_height / model_unit == pytest.approx(eye, rel=0.1), name


def test_glasses_are_drawn_on_who_wears_them_and_left_off_on_request(built, photos, tmp_path):
    """Grace Hopper's glasses become the model's glasses part (lenses round her eyes, a bridge, temples),
    in her rims' colour; the bare faces get none; ``--no-glasses`` leaves them off."""
    parts = {name: {e.part for e in model.extras} for name, (_, model, _, _) in built.items()}
    assert "glasses" in parts["hopper"]
    assert "glasses" not in parts["astronaut"] and "glasses" not in parts.get("obama", set())
    hopper = built["hopper"][1]
    lenses = [e for e in hopper.extras if e.name.endswith("-lens")]
    assert len(lenses) == 2
    for lens, (outer, inner) in zip(lenses, (("3.8", "3.12"), ("3.7", "3.11"))):
        xs = sorted(x for x, _ in lens.points)
        centre = (hopper.points[outer][0] + hopper.points[inner][0]) / 2
        assert xs[0] < centre < xs[-1]
    assert hopper.style["glasses"].stroke is not None
    out = tmp_path / "bare.json"
    done = subprocess.run([sys.executable, "-m", "toonvec", "model", str(photos["hopper"]), "-o", str(out),
                           "--no-glasses", "-q"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    bare = load_model(out)
    assert "glasses" not in {e.part for e in bare.extras}
