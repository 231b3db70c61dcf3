"""A hat or cap drawn as a hat (#25), on the portrait set fetched with pip.

Grace Hopper (matplotlib's sample photo) wears a navy cap; no one else in the set wears a hat,
and several have what a colour-only cue took for one (a straight fringe, a bald crown lighter than
the temples' hair, dark hair over a lit forehead). The detector must find the cap AND stay
silent on every other head.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import toonvec
from toonvec.model import load_model
from toonvec.portrait.hat import detect_hat, measure_brim
from toonvec.portrait.photo import find_face
from toonvec.portrait.segment import Regions, segment


@pytest.fixture(scope="module")
def regions(portraits) -> dict[str, Regions]:
    out = {}
    for label, path in portraits.items():
        sitting = find_face(path)
        out[label] = segment(sitting.image, sitting.points, sitting.roll)
    return out


def test_the_cap_is_found_and_no_bare_head_has_one(regions):
    found = {label for label, r in regions.items() if detect_hat(r) is not None}
    assert found == {"grace-hopper"}


def test_each_cue_alone_would_not_do(regions):
    """Every cue fires on some bare head, so none of them alone is the detector."""
    measures = {label: found[0] for label, r in regions.items() if (found := measure_brim(r)) is not None}
    bare = {k: m for k, m in measures.items() if k != "grace-hopper"}
    assert measures["grace-hopper"].is_hat
    assert min(m.rms for m in bare.values()) < 0.07  # the astronaut's fringe is nearly as straight
    assert min(m.smoother for m in bare.values()) < 0.4  # a bald crown is as smooth as cloth
    assert max(m.colour_distance for m in bare.values()) > 60  # a lit scalp against dark temples


def test_the_cap_is_drawn_as_a_hat_over_the_hair(portraits, tmp_path):
    model, report = toonvec.build_model(portraits["grace-hopper"], tmp_path / "me.json")
    assert "hat" in report.parts
    hats = [e for e in model.extras if e.part == "hat"]
    assert [(e.layer, e.follow, e.kind) for e in hats] == [("front", "head", "fill")]
    hat = np.asarray(hats[0].points)
    hair = np.asarray(next(e for e in model.extras if e.name == "hair-silhouette").points)
    brows = max(model.points[n][1] for n in ("4.4", "4.3"))
    unit = model.inter_ocular
    assert hat[:, 1].max() < brows  # the brim over the brows, not over the eyes
    assert hat[:, 1].min() <= hair[:, 1].min() + 0.02 * unit  # the hat covers the hair's top
    assert np.ptp(hat[:, 0]) > 1.5 * unit  # as wide as the head
    fill = model.style["hat"].fill
    lab = cv2.cvtColor(np.array([[[int(fill[i:i + 2], 16) for i in (5, 3, 1)]]], np.uint8), cv2.COLOR_BGR2LAB)[0, 0]
    assert lab[0] < 60  # a navy cap is dark
    back = load_model(tmp_path / "me.json")
    assert [e.name for e in back.extras if e.part == "hat"] == ["hat-crown"]


def test_a_bare_head_gets_no_hat_part(portraits, tmp_path):
    model, report = toonvec.build_model(portraits["astronaut"], tmp_path / "me.json")
    assert "hat" not in report.parts and "hat" not in model.style
