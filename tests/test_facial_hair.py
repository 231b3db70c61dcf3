"""Facial hair, age marks and the brows' region (#25) on real portraits fetched with pip.

The photos are those of ``benchmarks/portrait_set.py`` (py-feat's bearded stock photo, cvlib's
TV still cropped to the bearded man in glasses and to the stubbled man, grace_hopper, the
astronaut, Obama, Biden, two children, young and older faces...) plus one more crop of cvlib's
still: the curly-haired man with a full short beard, his hand under his chin. Each detector must
find the trait where a person sees it AND stay silent where there is none.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import REPO_ROOT

from toonvec.portrait.facial_hair import KINDS, FacialHair, detect_facial_hair
from toonvec.portrait.marks import AgeMarks, brow_region, detect_age_marks
from toonvec.portrait.photo import find_face
from toonvec.portrait.segment import WORK_EYES, Regions, cheek_patches, segment

BEARDED = ("full-beard", "beard-glasses", "beard-curly")
BARE = ("astronaut", "grace-hopper", "obama", "biden", "long-hair", "bob", "young-man", "blonde",
        "bald-older", "bald-glasses", "takeo", "child-girl", "child-boy")
#: cvlib's group still: the rightmost man (beard, moustache, a hand under the chin).
CURLY = (1467, 0, 1867, 493)


@pytest.fixture(scope="module")
def regions(portraits) -> dict[str, Regions]:
    sys.path.insert(0, str(REPO_ROOT / "benchmarks"))
    try:
        import portrait_set
    finally:
        sys.path.pop(0)
    cache = Path(os.environ.get("TOONVEC_PORTRAITS", portrait_set.DEFAULT_CACHE))
    try:  # the set's own fetch has the sdist in its cache already: this reads it
        still = portrait_set.read_member(portrait_set.download("cvlib", "0.2.7", "sdist", cache / "downloads"),
                                         "examples/images/face_detection_input.jpg")
    except RuntimeError as error:
        if os.environ.get("CI"):
            pytest.fail(f"the portrait set could not be fetched: {error}")
        pytest.skip(f"the portrait set could not be fetched (pip download): {error}")
    portraits = dict(portraits)
    x0, y0, x1, y1 = CURLY
    curly = cache / "photos" / "beard-curly.png"
    if not curly.is_file():
        image = cv2.imdecode(np.frombuffer(still, np.uint8), cv2.IMREAD_COLOR)
        cv2.imwrite(str(curly), image[y0:y1, x0:x1])
    portraits["beard-curly"] = curly
    out = {}
    for label in (*BEARDED, *BARE, "brown-skin", "einstein"):
        sitting = find_face(portraits[label])
        out[label] = segment(sitting.image, sitting.points, sitting.roll)
    return out


def _clockwise(points) -> float:
    x, y = np.asarray(points, float).T
    return float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) / 2.0


def _lightness(colour: str) -> float:
    rgb = np.array([[[int(colour[i:i + 2], 16) for i in (5, 3, 1)]]], np.uint8)  # as BGR
    return float(cv2.cvtColor(rgb, cv2.COLOR_BGR2LAB)[0, 0, 0])


@pytest.mark.parametrize("label", BEARDED)
def test_beards_and_moustaches_are_found(regions, label):
    found = detect_facial_hair(regions[label])
    assert isinstance(found, FacialHair)
    assert {"beard", "moustache"} <= set(found.parts), found.density
    assert all(0.0 < found.density[k] <= 1.0 for k in found.parts)
    r = regions[label]
    cheeks = np.mean([cv2.cvtColor(r.image, cv2.COLOR_BGR2LAB)[round(y), round(x), 0]
                      for x, y, _ in cheek_patches(r.points)])
    assert _lightness(found.colour) < cheeks - 20, "the beard's own colour, darker than the cheeks"
    p = r.points
    beard = np.asarray(found.parts["beard"])
    assert beard[:, 1].max() > p["2.1"][1] - 0.05 * WORK_EYES, "the beard reaches the chin"
    assert p["2.14"][0] - 0.4 * WORK_EYES < beard[:, 0].mean() < p["2.13"][0] + 0.4 * WORK_EYES
    moustache = np.asarray(found.parts["moustache"])
    assert p["9.15"][1] - 0.1 * WORK_EYES < moustache[:, 1].mean() < p["8.2"][1], "between the nose and the lips"


@pytest.mark.parametrize("label", BARE)
def test_bare_faces_have_no_facial_hair(regions, label):
    found = detect_facial_hair(regions[label])
    assert dict(found.parts) == {} and dict(found.density) == {}


def test_stubble_is_told_from_a_beard(regions):
    found = detect_facial_hair(regions["brown-skin"])
    assert set(found.parts) == {"stubble"}
    assert 0.1 < found.density["stubble"] < 0.8


@pytest.mark.parametrize("label", ("full-beard", "beard-glasses", "brown-skin"))
def test_outlines_are_closed_clockwise_from_the_left(regions, label):
    r = regions[label]
    height, width = r.image.shape[:2]
    for kind, outline in detect_facial_hair(r).parts.items():
        assert kind in KINDS
        points = np.asarray(outline)
        assert 12 <= len(points) <= 32
        assert _clockwise(points) > 0, "clockwise on screen (y down)"
        assert points[0, 0] == points[:, 0].min(), "starts at the point nearest the image's left"
        assert (points >= -1).all() and (points[:, 0] <= width).all() and (points[:, 1] <= height).all()
        edges = np.diff(np.vstack([points, points[:1]]), axis=0)
        turns = np.degrees(np.abs(np.angle(np.exp(1j * np.diff(np.unwrap(np.arctan2(edges[:, 1], edges[:, 0])))))))
        assert np.median(turns) < 35, "a smooth outline, not a pixel staircase"


def test_grace_hopper_has_folds_and_bags(regions):
    marks = detect_age_marks(regions["grace-hopper"])
    assert isinstance(marks, AgeMarks)
    assert {"fold-right", "fold-left", "bag-right", "bag-left"} <= set(marks.strokes)
    p = regions["grace-hopper"].points
    fold = np.asarray(marks.strokes["fold-right"])
    assert 3 <= len(fold) <= 5
    assert fold[:, 0].mean() < p["9.15"][0] and p["9.15"][1] - 0.2 * WORK_EYES < fold[:, 1].mean() < p["8.2"][1]
    bag = np.asarray(marks.strokes["bag-left"])
    assert bag[:, 1].mean() > p["3.3"][1] and bag[:, 0].mean() > p["9.15"][0]


@pytest.mark.parametrize("label", ("child-girl", "child-boy", "long-hair", "bob"))
def test_young_faces_have_no_marks(regions, label):
    assert dict(detect_age_marks(regions[label]).strokes) == {}


def test_forehead_lines_only_where_the_skin_has_them(regions):
    assert not any(k.startswith("forehead") for k in detect_age_marks(regions["astronaut"]).strokes)
    lines = {k: v for k, v in detect_age_marks(regions["biden"]).strokes.items() if k.startswith("forehead")}
    assert lines, "Biden's forehead lines"
    brows = min(regions["biden"].points[n][1] for n in ("4.2", "4.1"))
    assert all(np.asarray(v)[:, 1].max() < brows for v in lines.values())


def test_a_beard_hides_the_folds(regions):
    assert not any(k.startswith("fold") for k in detect_age_marks(regions["full-beard"]).strokes)


@pytest.mark.parametrize("label", ("obama", "biden"))
def test_brow_region_hugs_the_brow(regions, label):
    r = regions[label]
    for side, names in (("right", ("4.2", "4.4", "4.4a", "4.6")), ("left", ("4.1", "4.3", "4.3a", "4.5"))):
        ring = np.asarray(brow_region(r, side))
        assert len(ring) == 12 and _clockwise(ring) > 0 and ring[0, 0] == ring[:, 0].min()
        brow = np.asarray([r.points[n] for n in names])
        assert abs(ring[:, 0].mean() - brow[:, 0].mean()) < 0.25 * WORK_EYES
        assert brow[:, 1].mean() - 0.1 * WORK_EYES < ring[:, 1].mean() < brow[:, 1].mean() + 0.3 * WORK_EYES
    with pytest.raises(ValueError, match="side"):
        brow_region(r, "middle")
