"""dotLottie (``.lottie``) of the real clip: the container, the slots, the themes, and three players.

The container is held to dotLottie 2.0 as dotlottie-rs reads it (manifest version "2", ``a/<id>.json``,
``t/<id>.json``, every entry deflated) and played by dotlottie-web (thorvg in WASM) in headless
Chromium on the docs' own page, docs/examples/recolour.html, whose buttons switch the theme with
the player's ``setTheme``. The animation inside is the plain ``.json`` Lottie byte for byte, which
carries ``sid``/``slots`` too (it validates against the lottie-spec schema); rlottie, which knows no
slots, and lottie-web, which applies them, both draw the model's colours, and lottie-web draws a
page's own slot values. Every capture is held to the OpenCV reference raster
(IoU >= 0.97 and colour agreement, tests/players.check_capture); a themed one to the reference
drawn in the theme's colours.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import zipfile

import pytest
from players import (
    BROWSER_TIMEOUT,
    JS_DIR,
    MIN_IOU,
    NODE_MODULES,
    agreement,
    check_capture,
    missing,
    png_file,
    require_chromium,
    rlottie_frame,
    run_browser,
    schema_errors,
)
from readers import lottie_drawing

from toonvec.formats.dotlottie import export_dotlottie
from toonvec.formats.lottie import export_lottie
from toonvec.formats.raster import render_rgba

CHECK_FRAMES = (0, 20, 45)
THEMED_FRAME = 20
PAGE = "docs/examples/recolour.html"
#: Share of a themed capture's pixels in the theme's colours (measured: 0.9985 greyscale, 0.9986 dark).
THEMED_COLOURS = 0.99


@pytest.fixture(scope="module")
def exported(obama_clip, tmp_path_factory):
    from toonvec.model import load_model
    from toonvec.pipeline import animation_from_track, load_source

    source = load_source(obama_clip)
    anim = animation_from_track(source, load_model("male"), size=512)
    folder = tmp_path_factory.mktemp("dotlottie")
    report = export_dotlottie(anim, folder / "talk.lottie")
    export_lottie(anim, folder / "talk.json")
    return anim, folder, report, source


def _archive(folder) -> dict[str, bytes]:
    with zipfile.ZipFile(folder / "talk.lottie") as archive:
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in archive.infolist())
        return {i.filename: archive.read(i) for i in archive.infolist()}


def _animation(folder) -> dict:
    entries = _archive(folder)
    (name,) = [n for n in entries if n.startswith("a/")]
    return json.loads(entries[name])


def _slotted_paints(doc: dict) -> dict[tuple[str, str], str]:
    """(shape name, "fl" | "st") -> sid, read from the document."""
    out = {}
    for part in doc["layers"][0]["shapes"]:
        for sub in part["it"][:-1]:
            for item in sub["it"]:
                if item["ty"] in ("fl", "st") and "sid" in item["c"]:
                    out[(sub["nm"], item["ty"])] = item["c"]["sid"]
    return out


def _without_slots(doc: dict) -> dict:
    doc = json.loads(json.dumps(doc))
    doc.pop("slots")
    for part in doc["layers"][0]["shapes"]:
        for sub in part["it"][:-1]:
            for item in sub["it"]:
                if item["ty"] in ("fl", "st"):
                    item["c"].pop("sid", None)
    return doc


def test_container_follows_dotlottie_2(exported):
    _, folder, report, _ = exported
    entries = _archive(folder)
    manifest = json.loads(entries["manifest.json"])
    assert next(iter(entries)) == "manifest.json"
    assert manifest["version"] == "2" and manifest["generator"].startswith("toonvec ")
    (animation,) = manifest["animations"]
    themes = [t["id"] for t in manifest["themes"]]
    assert themes == ["model", "greyscale", "dark-background"] == animation["themes"]
    assert sorted(entries) == sorted(["manifest.json", f"a/{animation['id']}.json", *(f"t/{t}.json" for t in themes)])
    assert report.format == "dotlottie" and report.bytes == (folder / "talk.lottie").stat().st_size
    assert report.bytes < 0.25 * (folder / "talk.json").stat().st_size  # deflated: 22 KB against 157 KB


def test_animation_is_the_plain_lottie_and_both_carry_slots(exported):
    _, folder, _, _ = exported
    entries = _archive(folder)
    (name,) = [n for n in entries if n.startswith("a/")]
    assert entries[name] == (folder / "talk.json").read_bytes()  # the .json is the same document
    doc = _animation(folder)
    assert schema_errors(doc) == []
    paints = _slotted_paints(doc)
    assert set(paints.values()) == set(doc["slots"])
    for want in ("skin", "hair", "brows", "iris", "lips", "clothes", "outline"):
        assert want in doc["slots"], want
    for part in doc["layers"][0]["shapes"]:  # a slot's default is the colour beside every sid
        for sub in part["it"][:-1]:
            for item in sub["it"]:
                if "sid" in item.get("c", {}):
                    assert doc["slots"][item["c"]["sid"]]["p"] == {"a": 0, "k": item["c"]["k"]}


def test_themes_set_every_slot(exported):
    _, folder, _, _ = exported
    entries = _archive(folder)
    doc = _animation(folder)
    ident = json.loads(entries["manifest.json"])["animations"][0]["id"]
    model = json.loads(entries["t/model.json"])
    for name in ("model", "greyscale", "dark-background"):
        rules = json.loads(entries[f"t/{name}.json"])["rules"]
        assert [r["id"] for r in rules] == list(doc["slots"])
        for rule in rules:
            assert rule["type"] == "Color" and rule["animations"] == [ident]
            assert len(rule["value"]) == 3 and all(0 <= c <= 1 for c in rule["value"])
    for rule in model["rules"]:
        assert rule["value"] == doc["slots"][rule["id"]]["p"]["k"][:3]
    grey = json.loads(entries["t/greyscale.json"])["rules"]
    assert all(max(r["value"]) - min(r["value"]) < 0.005 for r in grey)


def test_the_same_animation_gives_the_same_bytes(exported, tmp_path):
    anim, folder, _, _ = exported
    export_dotlottie(anim, tmp_path / "again.lottie")
    assert (tmp_path / "again.lottie").read_bytes() == (folder / "talk.lottie").read_bytes()


def test_players_without_slots_draw_the_default_colours(exported):
    """rlottie ignores sid/slots; lottie-web 5.13 applies slots (SlotManager): both show the model's colours."""
    _, folder, _, _ = exported
    doc = _animation(folder)
    (folder / "slotted.json").write_text(json.dumps(doc))
    plain = _without_slots(doc)
    run = run_browser({"web": {"kind": "lottie", "file": str(folder / "slotted.json"), "frames": list(CHECK_FRAMES)}},
                      folder / "lottie-web", 512, 512)
    assert run.errors == []
    failing: dict = {}
    for k, frame in enumerate(CHECK_FRAMES):
        shown = lottie_drawing(plain, frame)
        check_capture(failing, f"rlottie/{frame}", rlottie_frame(doc, frame, 512, 512), shown, whole=True)
        check_capture(failing, f"lottie-web/{frame}", png_file(run.captures["web"][k], 512, 512), shown, whole=True)
    assert not failing


def _dotlottie_web(folder, steps: list[dict]) -> tuple[list, dict]:
    require_chromium()
    if not (NODE_MODULES / "@lottiefiles" / "dotlottie-web").is_dir():
        missing("tests/js/node_modules/@lottiefiles/dotlottie-web is missing (run 'npm ci' in tests/js)")
    from conftest import REPO_ROOT

    job = {"width": 512, "height": 512, "scale": 2, "page": str(REPO_ROOT / PAGE),
           "items": [{"file": str(folder / "talk.lottie"), "steps": steps, "out": str(folder / "dl")}]}
    (folder / "dl-job.json").write_text(json.dumps(job))
    result = subprocess.run(["node", str(JS_DIR / "dotlottie.js"), str(folder / "dl-job.json")], cwd=JS_DIR,
                            capture_output=True, text=True, timeout=BROWSER_TIMEOUT, check=False)
    assert result.returncode == 0, result.stderr[-4000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    return [png_file(p, 512, 512) for p in report["written"]], report


def _in_theme(drawing, paints: dict, colours: dict):
    """The drawing with each slotted paint in the theme's colour."""
    shapes = []
    for s in drawing.shapes:
        fill = colours.get(paints.get((s.name, "fl")), s.fill)
        stroke = colours.get(paints.get((s.name, "st")), s.stroke)
        shapes.append(dataclasses.replace(s, fill=fill, stroke=stroke))
    return dataclasses.replace(drawing, shapes=tuple(shapes))


def test_dotlottie_web_plays_it_and_the_page_switches_themes(exported):
    _, folder, _, _ = exported
    doc = _animation(folder)
    plain = _without_slots(doc)
    entries = _archive(folder)
    steps = [{"frame": f} for f in CHECK_FRAMES]
    themes = ["greyscale", "dark-background", "model"]
    steps += [{"frame": THEMED_FRAME, "click": t} for t in themes]
    captures, report = _dotlottie_web(folder, steps)
    assert report["errors"] == []
    assert report["themes"] == [None] * len(CHECK_FRAMES) + themes
    failing: dict = {}
    for frame, capture in zip(CHECK_FRAMES, captures):
        check_capture(failing, f"default/{frame}", capture, lottie_drawing(plain, frame), whole=True)
    assert not failing
    paints = _slotted_paints(doc)
    untouched = render_rgba(lottie_drawing(plain, THEMED_FRAME))
    for name, capture in zip(themes, captures[len(CHECK_FRAMES):]):
        rules = json.loads(entries[f"t/{name}.json"])["rules"]
        colours = {r["id"]: "#" + "".join(f"{round(c * 255):02x}" for c in r["value"]) for r in rules}
        themed = render_rgba(_in_theme(lottie_drawing(plain, THEMED_FRAME), paints, colours))
        assert agreement(capture, themed) >= MIN_IOU, name
        assert _same_colour(capture, themed) >= THEMED_COLOURS, name
        if name != "model":
            assert _same_colour(capture, untouched) < 0.8, name  # the colours did change
        else:
            assert _same_colour(capture, untouched) >= THEMED_COLOURS


def _same_colour(capture, reference) -> float:
    """Share of the pixels inked in either that are within 0.1 in every channel, both over white.

    (check_capture's palette snapping is too coarse for a greyscale theme, whose greys lie close.)"""
    def over_white(rgba):
        return rgba[..., :3] * rgba[..., 3:4] + (1.0 - rgba[..., 3:4])

    inked = (capture[..., 3] > 0.5) | (reference[..., 3] > 0.5)
    return float((abs(over_white(capture) - over_white(reference)).max(-1) < 0.1)[inked].mean())


def test_the_command_writes_a_lottie(obama_clip, exported, tmp_path):
    _, folder, _, _ = exported
    out = tmp_path / "talk.lottie"
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(obama_clip), "-o", str(out), "-q"],
                            capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    assert out.read_bytes() == (folder / "talk.lottie").read_bytes()


@pytest.mark.parametrize("model", ["female", "samples/rigs/gradient-face.svg", "samples/rigs/animator-face.svg"])
def test_other_models_keep_their_colours_by_default(exported, model, tmp_path):
    """A built-in with a fringe, and two artists' rigs (one painted with gradients, which keep their
    colours): the slotted animation is the plain one plus slots, and rlottie (which ignores slots) and
    lottie-web (which applies them) draw it pixel for pixel as the plain one."""
    from conftest import REPO_ROOT

    from toonvec.model import load_model
    from toonvec.pipeline import animation_from_track

    source = exported[3]
    name = str(REPO_ROOT / model) if model.endswith(".svg") else model
    anim = animation_from_track(source, load_model(name), size=512)
    export_dotlottie(anim, tmp_path / "talk.lottie")
    export_lottie(anim, tmp_path / "talk.json")
    doc = json.loads((tmp_path / "talk.json").read_text())
    assert doc == _animation(tmp_path)
    assert schema_errors(doc) == []
    plain = _without_slots(doc)
    assert set(_slotted_paints(doc).values()) == set(doc["slots"]) != set()
    shown = rlottie_frame(doc, THEMED_FRAME, 512, 512)
    assert abs(shown - rlottie_frame(plain, THEMED_FRAME, 512, 512)).max() == 0  # the slots change nothing
    (tmp_path / "plain.json").write_text(json.dumps(plain))
    run = run_browser({name: {"kind": "lottie", "file": str(tmp_path / f"{name}.json"), "frames": [THEMED_FRAME]}
                       for name in ("talk", "plain")}, tmp_path / "web", 512, 512)
    assert run.errors == []
    web = [png_file(run.captures[name][0], 512, 512) for name in ("talk", "plain")]
    assert abs(web[0] - web[1]).max() == 0  # the slots' defaults are the colours (that lottie-web applies
    # a changed slot is test_a_page_recolours_the_plain_json_through_its_slots)
    if model == "female":  # (the test reader knows no gradients: the rigs' reference is their own Lottie's)
        failing: dict = {}
        check_capture(failing, f"{model}/rlottie", shown, lottie_drawing(plain, THEMED_FRAME), whole=True)
        assert not failing


def test_a_page_recolours_the_plain_json_through_its_slots(exported):
    """lottie-web reads ``slots`` when it loads the document: a page that sets the skin's slot before
    ``loadAnimation`` gets a skin of that colour (rlottie, which ignores slots, keeps the model's)."""
    _, folder, _, _ = exported
    doc = json.loads((folder / "talk.json").read_text())
    green = [0.1, 0.8, 0.2, 1]
    doc["slots"]["skin"]["p"]["k"] = green
    (folder / "green.json").write_text(json.dumps(doc))
    run = run_browser({"green": {"kind": "lottie", "file": str(folder / "green.json"), "frames": [THEMED_FRAME]}},
                      folder / "green-web", 512, 512)
    assert run.errors == []
    capture = png_file(run.captures["green"][0], 512, 512)
    plain = _without_slots(doc)
    colours = {"skin": "#" + "".join(f"{round(c * 255):02x}" for c in green[:3])}
    themed = render_rgba(_in_theme(lottie_drawing(plain, THEMED_FRAME), _slotted_paints(doc), colours))
    assert _same_colour(capture, themed) >= THEMED_COLOURS
    assert _same_colour(capture, render_rgba(lottie_drawing(plain, THEMED_FRAME))) < 0.8  # the skin did change
    assert abs(rlottie_frame(doc, THEMED_FRAME, 512, 512) - rlottie_frame(plain, THEMED_FRAME, 512, 512)).max() == 0
