"""Frame sequences, the MP4 preview and the registry: naming, streaming, atomic outputs."""

from __future__ import annotations

import dataclasses
import tracemalloc
from collections.abc import Iterator

import cv2
import numpy as np
import pytest
from imaging import png_to_rgba
from lxml import etree
from synthetic import drawing_at, talking_animation

from toonvec.contracts import DEFAULT_TOLERANCE, Animation, ExportReport
from toonvec.errors import ExportError, UsageError
from toonvec.formats.frames import export_png_frames, export_svg_frames
from toonvec.formats.raster import render_bgr, render_rgba
from toonvec.formats.registry import export, exporters, find_exporter
from toonvec.formats.video import PreviewOptions, export_mp4


def _failing(after: int) -> Animation:
    """An animation whose frames() breaks after ``after`` frames (a crash mid-export)."""
    good = talking_animation(after + 5)

    def frames() -> Iterator:
        for k, d in enumerate(good.frames()):
            if k == after:
                raise ExportError("boom", frame=k)
            yield d

    return dataclasses.replace(good, frames=frames)


def test_svg_frames_are_numbered_and_parse(tmp_path):
    report = export_svg_frames(talking_animation(12), tmp_path / "out")
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == [".toonvec-frames", *(f"frame_{k:05d}.svg" for k in range(12))]  # the marker first
    assert report.frames == 12 and report.bytes == sum(p.stat().st_size for p in (tmp_path / "out").glob("frame_*"))
    root = etree.parse(str(tmp_path / "out" / "frame_00005.svg"), etree.XMLParser(resolve_entities=False)).getroot()
    assert root.get("width") == "512"


def test_png_frames_show_their_frame(tmp_path):
    export_png_frames(talking_animation(60), tmp_path / "png")
    names = sorted(p.name for p in (tmp_path / "png").iterdir() if p.name != ".toonvec-frames")
    assert names[0] == "frame_00000.png" and names[-1] == "frame_00059.png" and len(names) == 60
    shown = png_to_rgba((tmp_path / "png" / "frame_00040.png").read_bytes())
    assert shown.shape == (512, 512, 4)
    differs = lambda f: np.abs(shown - render_rgba(drawing_at(f))).max(-1) > 0.1
    # frame 40 has the eyes shut: the PNG is that frame (to 8-bit rounding), not frame 0
    assert differs(40).sum() == 0 and differs(0).sum() > 500


def test_existing_folder_survives_a_failed_export(tmp_path):
    target = tmp_path / "frames"
    export_svg_frames(talking_animation(3), target)
    before = sorted(p.name for p in target.iterdir())
    with pytest.raises(ExportError, match="boom"):
        export_svg_frames(_failing(4), target)
    assert sorted(p.name for p in target.iterdir()) == before
    assert [p.name for p in tmp_path.iterdir()] == ["frames"]
    with pytest.raises(ExportError):
        export_png_frames(_failing(2), tmp_path / "new")
    assert not (tmp_path / "new").exists()


def _peak(frames: int, tmp_path, name: str) -> int:
    anim = talking_animation(frames)
    tracemalloc.start()
    try:
        export_svg_frames(anim, tmp_path / name)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_frame_export_streams(tmp_path):
    """Peak memory for 300 frames is that of 30: one drawing at a time.

    Holding the drawings would add ~90 KB per frame (24 MB more for 300 than
    for 30). A warm-up export takes one-time caches out of the comparison, and
    the lower of two runs is kept, since a garbage collection of an earlier
    test's objects can land in either (seen once: +1.9 MB). The bound, 1.5 MB,
    still catches a leak of 6 KB per frame.
    """
    _peak(3, tmp_path, "warm")
    small = min(_peak(30, tmp_path, f"a{k}") for k in range(2))
    large = min(_peak(300, tmp_path, f"b{k}") for k in range(2))
    print(f"peak traced memory: {small} B for 30 frames, {large} B for 300")
    assert large < small + 1_500_000, (small, large)


def test_mp4_preview(tmp_path):
    report = export_mp4(talking_animation(20), tmp_path / "a.mp4")
    cap = cv2.VideoCapture(str(tmp_path / "a.mp4"))
    frames = []
    while True:
        ok, image = cap.read()
        if not ok:
            break
        frames.append(image)
    cap.release()
    assert len(frames) == 20 == report.frames and frames[0].shape == (512, 512, 3)
    assert report.bytes == (tmp_path / "a.mp4").stat().st_size
    # lossy, but the same picture: compare with the reference and with another frame
    same = np.abs(frames[0].astype(float) - render_bgr(drawing_at(0, 20))).mean()
    other = np.abs(frames[0].astype(float) - frames[10]).mean()
    assert same < 6 and other > 1.5 * same, (same, other)


def test_mp4_side_by_side(tmp_path):
    anim = talking_animation(6)
    sources = lambda: (np.full((240, 320, 3), 40 * k, np.uint8) for k in range(6))
    anim = dataclasses.replace(anim, source_frames=sources)
    export_mp4(anim, tmp_path / "b.mp4", PreviewOptions(side_by_side=True))
    cap = cv2.VideoCapture(str(tmp_path / "b.mp4"))
    ok, image = cap.read()
    cap.release()
    assert ok and image.shape == (512, 512 + 683 + 1, 3)
    with pytest.raises(ExportError, match="input frames"):
        export_mp4(talking_animation(3), tmp_path / "c.mp4", PreviewOptions(side_by_side=True))


def test_failed_mp4_leaves_nothing(tmp_path):
    with pytest.raises(ExportError):
        export_mp4(_failing(3), tmp_path / "x.mp4")
    assert list(tmp_path.iterdir()) == []


def test_registry_by_extension_and_name(tmp_path):
    table = exporters()
    assert list(table) == ["lottie", "dotlottie", "svg", "tgs", "mp4", "html", "lottie-html", "m4a", "cues", "cues-json",
                           "svg-frames", "png-frames"]
    assert exporters() is not table and exporters() == table
    with pytest.raises(TypeError):
        table["x"] = table["svg"]  # type: ignore[index]
    picks = {name: find_exporter(tmp_path / name).name for name in ("a.json", "a.SVG", "a.tgs", "a.mp4", "a.lottie", "frames")}
    assert picks == {"a.json": "lottie", "a.SVG": "svg", "a.tgs": "tgs", "a.mp4": "mp4", "a.lottie": "dotlottie",
                     "frames": "svg-frames"}
    (tmp_path / "dir.v1").mkdir()
    assert find_exporter(tmp_path / "dir.v1").name == "svg-frames"
    assert find_exporter(tmp_path / "frames", "png-frames").name == "png-frames"
    with pytest.raises(UsageError, match=".json"):
        find_exporter(tmp_path / "a.gif")
    with pytest.raises(UsageError, match="lottie"):
        find_exporter(tmp_path / "a.json", "gif")


def test_every_exporter_reports(tmp_path):
    anim = talking_animation(10)
    for name, exporter in exporters().items():
        if name in ("m4a", "cues", "cues-json"):
            continue  # the sound of a clip (tests/test_media.py) and the mouth's cues (tests/test_voice.py)
        target = tmp_path / (name if exporter.directory else f"out-{name}{exporter.extensions[0]}")
        options = {"player_url": "lottie.min.js"} if name == "lottie-html" else {}
        report = export(anim, target, format=name, progress=None, **options)
        assert isinstance(report, ExportReport) and report.format == name
        assert report.frames == 10 and report.duration == pytest.approx(10 / 30) and report.bytes > 0
        assert target.exists()
        with pytest.raises(dataclasses.FrozenInstanceError):
            report.bytes = 0  # type: ignore[misc]
        if name in ("lottie", "svg", "tgs", "html", "lottie-html"):
            assert report.keyframes_kept <= report.keyframes_total and report.max_error <= DEFAULT_TOLERANCE
            assert report.gzipped_bytes > 0


def test_an_option_reaches_only_the_formats_it_means_something_to(tmp_path):
    anim = talking_animation(4)
    assert export(anim, tmp_path / "a.json", tolerance=0.5).tolerance == 0.5
    for name, option in (("mp4", {"tolerance": 0.5}), ("svg-frames", {"tolerance": 0.5}), ("lottie", {"side_by_side": True})):
        with pytest.raises(UsageError, match=f"^{next(iter(option))} does not apply to the {name} format"):
            export(anim, tmp_path / "b", format=name, **option)
    assert not (tmp_path / "b").exists()


def test_progress_counts_frames(tmp_path):
    seen = []
    export(talking_animation(7), tmp_path / "a.json", progress=seen.append)
    export(talking_animation(7), tmp_path / "f", progress=seen.append)
    assert seen == [1] * 14
