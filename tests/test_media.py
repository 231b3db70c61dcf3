"""The preview and the pages with the clip's sound (#13): H.264 + AAC, the sound beside, played in Chromium.

The clips are obama2s (AAC stereo) and variants made here with the ffmpeg binary
from its picture: a tone that switches from 300 Hz to 700 Hz at 1 s (so a
window's cut can be heard where it must be), no sound at all, and the tone
alone with no picture. Exports replay the session's real track of obama2s
pointed at each variant, so only the first test pays for dlib.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import resource
import struct
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from imaging import png_to_rgba
from players import BROWSER_TIMEOUT, JS_DIR, NODE_MODULES, require_chromium

from toonvec.cli import main
from toonvec.errors import ExportError, UsageError
from toonvec.formats import ffmpeg
from toonvec.tracker import save_track

RATE = 44_100
#: The tone's two pitches and when it switches, in seconds of the clip.
LOW, HIGH, SWITCH = 300.0, 700.0, 1.0
LOTTIE_WEB = NODE_MODULES / "lottie-web" / "build" / "player" / "lottie.min.js"


def _ffmpeg(*arguments: str) -> None:
    subprocess.run([ffmpeg.executable(), "-v", "error", "-nostdin", "-y", *arguments], check=True, timeout=120)


@pytest.fixture(scope="module")
def clips(obama_clip: Path, obama_track, tmp_path_factory) -> dict[str, Path]:
    """Clip variants, and a track file of the real track for each (name -> path; ``NAME.json`` the track)."""
    folder = tmp_path_factory.mktemp("clips")
    tone = f"aevalsrc='if(lt(t,{SWITCH}),sin(2*PI*{LOW}*t),sin(2*PI*{HIGH}*t))*0.5':s={RATE}:d=2.2"
    made = {"obama": obama_clip, "tone": folder / "tone.mp4", "silent": folder / "silent.mp4",
            "sound-only": folder / "sound-only.m4a", "pcm": folder / "pcm.mov"}
    _ffmpeg("-i", str(obama_clip), "-f", "lavfi", "-i", tone, "-map", "0:v", "-map", "1:a", "-c:v", "copy",
            "-c:a", "aac", "-shortest", str(made["tone"]))
    _ffmpeg("-i", str(made["tone"]), "-map", "0:v", "-map", "0:a", "-c:v", "copy", "-c:a", "pcm_s16le", str(made["pcm"]))
    _ffmpeg("-i", str(obama_clip), "-map", "0:v", "-c:v", "copy", str(made["silent"]))
    _ffmpeg("-f", "lavfi", "-i", tone, "-c:a", "aac", str(made["sound-only"]))
    for name in ("obama", "tone", "silent", "pcm"):
        track = dataclasses.replace(obama_track, clip=dataclasses.replace(obama_track.clip, path=str(made[name])))
        save_track(track, folder / f"{name}.json")
        made[f"{name}.json"] = folder / f"{name}.json"
    return made


def _export(*arguments: object) -> int:
    return main(["export", *map(str, arguments), "-q"])


def _pcm(path: Path) -> np.ndarray:
    """The first audio stream, decoded to mono float samples at RATE."""
    out = subprocess.run([ffmpeg.executable(), "-v", "error", "-nostdin", "-i", str(path), "-map", "0:a:0", "-ac", "1",
                          "-ar", str(RATE), "-f", "s16le", "-"], capture_output=True, check=True, timeout=120).stdout
    return np.frombuffer(out, np.int16).astype(np.float32) / 32768.0


def _frames(path: Path) -> int:
    capture = cv2.VideoCapture(str(path))
    count = 0
    while capture.read()[0]:
        count += 1
    capture.release()
    return count


def _pitch(samples: np.ndarray) -> float:
    spectrum = np.abs(np.fft.rfft(samples * np.hanning(len(samples))))
    return float(np.fft.rfftfreq(len(samples), 1 / RATE)[spectrum.argmax()])


def _switch_time(samples: np.ndarray) -> float:
    """When the tone goes from LOW to HIGH, to 10 ms."""
    block = RATE // 100
    for k in range(len(samples) // block - 1):
        if _pitch(samples[k * block:(k + 2) * block]) > (LOW + HIGH) / 2:
            return (k + 1) * block / RATE
    return float("inf")


def _top_boxes(path: Path) -> list[str]:
    """The MP4's top-level box types, in file order."""
    data, boxes, at = path.read_bytes(), [], 0
    while at + 8 <= len(data):
        size, kind = struct.unpack(">I4s", data[at:at + 8])
        size = struct.unpack(">Q", data[at + 8:at + 16])[0] if size == 1 else size or len(data) - at
        boxes.append(kind.decode("latin-1"))
        at += size
    return boxes


def test_the_preview_is_h264_with_the_clips_aac_for_the_whole_clip(clips, tmp_path):
    out = tmp_path / "preview.mp4"
    assert _export(clips["obama"], "-o", out, "--side-by-side") == 0
    streams = ffmpeg.probe(out)
    assert streams.video == ("h264",) and streams.audio == ("aac",) and streams.layouts == ("stereo",)
    text = subprocess.run([ffmpeg.executable(), "-hide_banner", "-i", str(out)], capture_output=True, text=True,
                          check=False).stderr  # ffmpeg with no output exits 1 after describing the file
    assert "yuv420p" in text
    boxes = _top_boxes(out)
    assert boxes.index("moov") < boxes.index("mdat"), boxes  # +faststart
    frames, fps = _frames(out), 30000 / 1001
    assert frames == 60
    audio = len(_pcm(out)) / RATE
    assert abs(audio - frames / fps) <= 1 / fps, (audio, frames / fps)


def test_a_window_cuts_the_sound_where_it_cuts_the_picture(clips, tmp_path):
    out = tmp_path / "window.mp4"
    assert _export(clips["tone.json"], "-o", out, "--start", "0.5", "--end", "1.5") == 0
    fps = 30000 / 1001
    frames = _frames(out)
    samples = _pcm(out)
    assert abs(len(samples) / RATE - frames / fps) <= 1 / fps, (len(samples) / RATE, frames / fps)
    first = 15 / fps  # the first frame at or after 0.5 s
    assert abs(_switch_time(samples) - (SWITCH - first)) <= 1 / fps
    assert abs(_pitch(samples[: RATE // 4]) - LOW) < 10 and abs(_pitch(samples[-RATE // 4:]) - HIGH) < 10


def test_a_sound_mp4_cannot_hold_is_encoded_to_aac(clips, tmp_path):
    out = tmp_path / "from-pcm.mp4"
    assert ffmpeg.probe(clips["pcm"]).audio == ("pcm_s16le",)
    assert _export(clips["pcm.json"], "-o", out) == 0
    assert ffmpeg.probe(out).audio == ("aac",)
    fps, samples = 30000 / 1001, _pcm(out)
    assert abs(len(samples) / RATE - 60 / fps) <= 1 / fps
    assert abs(_switch_time(samples) - SWITCH) <= 1 / fps


def test_a_sound_that_ends_before_the_picture_is_padded_to_it(clips, obama_track, tmp_path):
    """AAC from the clip's start is copied only when it lasts the window: copied packets are never
    padded, and a sound that stops at 1 s would have left the 2 s preview's second half without one."""
    clip, track = tmp_path / "short.mp4", tmp_path / "short.json"
    _ffmpeg("-i", str(clips["obama"]), "-f", "lavfi", "-i", f"sine=f={LOW}:d=1:sample_rate={RATE}", "-map", "0:v",
            "-map", "1:a", "-c:v", "copy", "-c:a", "aac", str(clip))
    assert ffmpeg.audio_seconds(clip, 3.0) == pytest.approx(1.0, abs=0.03)
    save_track(dataclasses.replace(obama_track, clip=dataclasses.replace(obama_track.clip, path=str(clip))), track)
    out = tmp_path / "preview.mp4"
    assert _export(track, "-o", out) == 0
    fps, samples = 30000 / 1001, _pcm(out)
    assert abs(len(samples) / RATE - 60 / fps) <= 1 / fps, len(samples) / RATE
    assert abs(_pitch(samples[: RATE // 2]) - LOW) < 10 and np.abs(samples[-RATE // 2:]).max() < 1e-3  # then silence


def test_no_audio_and_a_silent_clip_give_a_silent_preview(clips, tmp_path):
    assert _export(clips["tone.json"], "-o", tmp_path / "muted.mp4", "--no-audio") == 0
    assert _export(clips["silent.json"], "-o", tmp_path / "silent.mp4") == 0
    for name in ("muted.mp4", "silent.mp4"):
        streams = ffmpeg.probe(tmp_path / name)
        assert streams.video == ("h264",) and streams.audio == (), name
        assert _frames(tmp_path / name) == 60


def test_a_track_whose_clip_is_gone_warns_that_the_page_and_preview_are_silent(obama_track, tmp_path, capsys):
    """The sound of a track file's run comes from the clip it names: when that clip has moved, the
    preview and the page are still written, silent, and the summary says why."""
    track = tmp_path / "moved.json"
    save_track(dataclasses.replace(obama_track, clip=dataclasses.replace(obama_track.clip,
                                                                          path=str(tmp_path / "gone.mp4"))), track)
    for name in ("talk.html", "preview.mp4"):
        assert main(["export", str(track), "-o", str(tmp_path / name)]) == 0
        err = capsys.readouterr().err
        assert f"{name} has no sound" in err and "gone.mp4" in err, err
    assert ffmpeg.probe(tmp_path / "preview.mp4").audio == ()
    assert main(["export", str(track), "-o", str(tmp_path / "quiet.html"), "--no-audio"]) == 0
    assert "no sound" not in capsys.readouterr().err  # asked for: nothing to say


def test_audio_beside_a_lottie_has_its_timing(clips, tmp_path):
    out = tmp_path / "talk.json"
    assert _export(clips["tone.json"], "-o", out, "--audio", "--start", "0.5") == 0
    document = json.loads(out.read_text())
    duration = (document["op"] - document["ip"]) / document["fr"]
    samples = _pcm(tmp_path / "talk.m4a")
    assert ffmpeg.probe(tmp_path / "talk.m4a").audio == ("aac",)
    assert abs(len(samples) / RATE - duration) <= 1 / document["fr"], (len(samples) / RATE, duration)
    assert abs(_switch_time(samples) - (SWITCH - 15 / document["fr"])) <= 1 / document["fr"]


def test_the_sound_beside_is_an_output_like_any_other(clips, tmp_path, capsys):
    import shutil

    frames, beside = tmp_path / "frames", tmp_path / "frames.m4a"
    run = [clips["tone.json"], "-o", frames, "--audio", "--start", "1.2", "--format", "png-frames"]
    assert _export(*run) == 0
    assert beside.is_file() and len(list(frames.glob("frame_*.png"))) == 24
    kept = beside.read_bytes()
    shutil.rmtree(frames)
    capsys.readouterr()
    assert _export(*run) == UsageError.exit_code  # the sound is there: not replaced without --force
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "frames.m4a: already exists" in err[0], err
    assert not frames.exists() and beside.read_bytes() == kept
    assert _export(*run, "--force") == 0 and frames.is_dir()
    assert _export(clips["tone.json"], "-o", tmp_path / "page.html", "--audio", "--start", "1.2") == 0
    page = (tmp_path / "page.html").read_text()
    assert 'src="page.m4a"' in page and "base64" not in page and (tmp_path / "page.m4a").is_file()


def test_the_sound_beside_never_replaces_an_input(clips, tmp_path, capsys):
    clip = tmp_path / "talk.m4a"  # a video with sound, named like the sound an output would put beside it
    clip.write_bytes(clips["tone"].read_bytes())
    track = tmp_path / "t.json"
    data = json.loads(clips["tone.json"].read_text())
    data["clip"]["path"] = str(clip)
    track.write_text(json.dumps(data))
    before = clip.read_bytes()
    assert _export(track, "-o", tmp_path / "talk.svg", "--audio", "--force") == UsageError.exit_code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is or holds the input" in err[0] and "talk.m4a" in err[0]
    assert clip.read_bytes() == before and not (tmp_path / "talk.svg").exists()


def test_a_run_whose_sound_fails_leaves_no_output(clips, tmp_path):
    """The outputs of one run appear together: the Lottie is not kept when the sound beside it fails."""
    from toonvec.job import make_job
    from toonvec.pipeline import run

    clip = tmp_path / "clip.mp4"
    clip.write_bytes(clips["tone"].read_bytes())
    track = tmp_path / "t.json"
    data = json.loads(clips["tone.json"].read_text())
    data["clip"]["path"] = str(clip)
    track.write_text(json.dumps(data))
    job = make_job(track, tmp_path / "talk.json", audio=True)
    assert [o.path.name for o in job.outputs] == ["talk.json", "talk.m4a"]
    clip.write_bytes(clips["silent"].read_bytes())  # the sound is gone by the time it is written
    with pytest.raises(ExportError, match="no sound"):
        run(job)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clip.mp4", "t.json"]


def test_sound_asked_of_a_clip_without_any_is_refused(clips, tmp_path, capsys):
    assert _export(clips["silent.json"], "-o", tmp_path / "a.json", "--audio") == UsageError.exit_code
    assert _export(clips["silent.json"], "-o", tmp_path / "a.m4a") == UsageError.exit_code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("--audio needs a clip with sound" in line for line in err), err
    assert list(tmp_path.iterdir()) == []
    assert _export(clips["silent.json"], "-o", tmp_path / "silent.html") == 0  # a page without sound is fine
    assert "<audio" not in (tmp_path / "silent.html").read_text()


def test_a_sound_without_picture_is_a_voice(clips, tmp_path, capsys):
    """A sound file is the voice the face speaks with (#27): a tone is no speech, so the mouth rests,
    with one warning naming the file, and the preview carries the sound."""
    assert main(["export", str(clips["sound-only"]), "-o", str(tmp_path / "a.mp4")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    warnings = [line for line in err if "warning" in line]
    assert len(warnings) == 1 and "no speech heard in sound-only.m4a" in warnings[0], err
    assert [p.name for p in tmp_path.iterdir()] == ["a.mp4"]
    probe = subprocess.run([ffmpeg.executable(), "-hide_banner", "-i", str(tmp_path / "a.mp4")], capture_output=True, text=True)
    assert "Audio: aac" in probe.stderr and "Video: h264" in probe.stderr


@pytest.mark.parametrize(("target", "extra"), [("x.mp4", ()), ("x.html", ()), ("x.html", ("--audio",)),
                                             ("x.json", ("--audio",))])
def test_a_full_disk_is_an_error_and_leaves_nothing(clips, tmp_path, target, extra):
    """A file-size limit (as on a full disk): the encoder's failure is one line, exit 8, nothing left."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent)}
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(clips["tone.json"]), "-o",
                             str(tmp_path / target), *extra, "-q"], capture_output=True, text=True,
                            preexec_fn=limit, timeout=300, env=env, check=False)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == ExportError.exit_code and len(lines) == 1, result.stderr
    assert lines[0].startswith(f"toonvec: error: {tmp_path}"), lines
    assert list(tmp_path.iterdir()) == []


def _browser(items: list[dict], workdir: Path) -> dict:
    require_chromium()
    job = workdir / "media-job.json"
    job.write_text(json.dumps({"items": items}))
    result = subprocess.run(["node", str(JS_DIR / "media.js"), str(job)], cwd=JS_DIR, capture_output=True, text=True,
                            timeout=BROWSER_TIMEOUT, check=False)
    assert result.returncode == 0, result.stderr[-4000:]
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["errors"] == []
    return report


def test_chromium_plays_the_preview_and_the_pages_in_step(clips, tmp_path):
    fps = 30000 / 1001
    assert _export(clips["obama.json"], "-o", tmp_path / "preview.mp4") == 0
    assert _export(clips["obama.json"], "-o", tmp_path / "talk.html") == 0
    assert _export(clips["tone.json"], "-o", tmp_path / "beside.html", "--audio") == 0
    assert _export(clips["silent.json"], "-o", tmp_path / "silent.html") == 0
    assert _export(clips["obama.json"], "-o", tmp_path / "lottie.html", "--format", "lottie-html",
                   "--player-url", LOTTIE_WEB.as_uri()) == 0
    page = (tmp_path / "talk.html").read_text()
    assert not re.search(r"(src|href)=\"(https?:|//)", page)  # and media.js aborts any network request
    seeks = [0.5, 1.2]
    items = [{"kind": "video", "file": str(tmp_path / "preview.mp4")}]
    items += [{"kind": "page", "file": str(tmp_path / name), "seeks": seeks, "out": str(tmp_path / name[:-5])}
              for name in ("talk.html", "beside.html", "silent.html", "lottie.html")]
    video, talk, beside, silent, lottie = _browser(items, tmp_path)["results"]

    assert video["can"] == "probably" and video["readyState"] == 4, video  # HAVE_ENOUGH_DATA
    assert video["currentTime"] > 0.3 and video["audioBytes"] > 0 and video["videoBytes"] > 0, video
    assert (video["width"], video["height"]) == (512, 512)

    for result, clock in ((talk, "svgTime"), (beside, "svgTime"), (lottie, "playerTime")):
        states = {s["name"]: s for s in result["states"]}
        assert result["hasAudio"] and result["readyState"] == 4 and abs(result["duration"] - 60 / fps) <= 1 / fps
        assert states["loaded"][clock] == 0 and states["loaded"]["paused"]
        playing = states["playing"]
        assert not playing["paused"] and playing[clock] > 0.2 and abs(playing[clock] - playing["audio"]) <= 1 / fps
        paused, later = states["paused"], states["still paused"]
        assert paused["paused"] and later[clock] == paused[clock] and later["audio"] == paused["audio"]
        for t in seeks:
            assert abs(states[f"seek {t}"][clock] - t) <= 1 / fps, (result, t)
        assert abs(states["ended"][clock] - 59 / fps) <= 1 / fps
        if clock == "svgTime":
            assert states["playing"]["svgPaused"] is False and paused["svgPaused"] and states["ended"]["svgPaused"]
    assert talk["src"].startswith("data:audio/mp4;base64,") and beside["src"] == "beside.m4a"
    shots = [png_to_rgba((tmp_path / f"talk_{k}.png").read_bytes()) for k in range(len(seeks))]
    assert np.abs(shots[0] - shots[1]).max() > 0.5  # the drawing moved between the two seeks

    assert not silent["hasAudio"]
    assert silent["states"][1]["svgTime"] > silent["states"][0]["svgTime"] + 0.3  # it animates on its own


@pytest.mark.parametrize("group", [False, True])
def test_ctrl_c_mid_preview_leaves_nothing_and_no_encoder(clips, tmp_path, group):
    """SIGINT to toonvec alone (ffmpeg is stopped by it) or to the whole group, as a terminal sends it."""
    import signal
    import time

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent)}
    proc = subprocess.Popen([sys.executable, "-m", "toonvec", "export", str(clips["tone.json"]), "-o",
                             str(tmp_path / "x.mp4"), "--size", "1024", "-q"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, start_new_session=True)
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
    deadline, encoder = time.monotonic() + 120, None
    while time.monotonic() < deadline and encoder is None:
        assert proc.poll() is None, proc.communicate()
        pids = [int(p) for p in children.read_text().split()] if children.exists() else []
        encoder = next((p for p in pids if "ffmpeg" in Path(f"/proc/{p}/cmdline").read_bytes().decode(errors="replace")), None)
        time.sleep(0.05)
    assert encoder is not None, "ffmpeg never started"
    time.sleep(0.5)
    if group:
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert list(tmp_path.iterdir()) == []
    assert not Path(f"/proc/{encoder}").exists() or "ffmpeg" not in Path(f"/proc/{encoder}/cmdline").read_text(errors="replace")


def test_page_options_are_checked_before_any_work(clips, tmp_path, capsys):
    assert _export(clips["tone.json"], "-o", tmp_path / "a.html", "--format", "lottie-html") == UsageError.exit_code
    assert _export(clips["tone.json"], "-o", tmp_path / "a.html", "--format", "svg") == UsageError.exit_code
    assert _export(clips["tone.json"], "-o", tmp_path / "a.html", "--player-url", "x.js") == UsageError.exit_code
    assert _export(clips["tone.json"], "-o", tmp_path / "a.json", "--player-url", "x.js") == UsageError.exit_code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4 and "--player-url is needed by a lottie-html page" in err[0], err
    assert "ends in .html, which is html, but the format asked for is svg" in err[1]
    assert all("--player-url does not apply" in line for line in err[2:]), err
    assert list(tmp_path.iterdir()) == []


def test_the_page_holds_the_clips_own_sound(clips, tmp_path):
    """Embedded from the clip's start, the AAC is the clip's, packet for packet: the same samples decoded."""
    import base64

    assert _export(clips["obama.json"], "-o", tmp_path / "talk.html") == 0
    page = (tmp_path / "talk.html").read_text()
    found = re.search(r'<audio id="toonvec-audio" controls preload="auto" src="data:audio/mp4;base64,([A-Za-z0-9+/=]+)"',
                      page)
    assert found is not None
    sound = tmp_path / "embedded.m4a"
    sound.write_bytes(base64.b64decode(found[1]))
    assert ffmpeg.probe(sound).audio == ("aac",) and ffmpeg.probe(sound).layouts == ("stereo",)
    embedded, clip = _pcm(sound), _pcm(clips["obama"])
    assert abs(len(embedded) - len(clip)) <= RATE / 30
    n = min(len(embedded), len(clip))
    assert np.abs(embedded[:n] - clip[:n]).max() < 1e-3 and np.abs(clip[:n]).max() > 0.05


def test_the_lottie_page_holds_the_lottie_export(clips, tmp_path):
    assert _export(clips["obama.json"], "-o", tmp_path / "talk.json") == 0
    assert _export(clips["obama.json"], "-o", tmp_path / "talk.html", "--format", "lottie-html", "--player-url",
                   "lottie.min.js", "--no-audio") == 0
    page = (tmp_path / "talk.html").read_text()
    found = re.search(r'<script id="toonvec-lottie" type="application/json">(.*?)</script>', page, re.DOTALL)
    assert found is not None and "<" not in found[1]
    assert json.loads(found[1]) == json.loads((tmp_path / "talk.json").read_text())
    assert '<script src="lottie.min.js"></script>' in page and "<audio" not in page


def test_the_sound_alone_covers_the_animations_window(clips, tmp_path):
    import toonvec

    out = tmp_path / "voice.m4a"
    report = toonvec.export(clips["tone.json"], out, start=0.5, end=1.5)
    assert report.format == "m4a" and report.frames == 30  # clip frames 15-44
    assert ffmpeg.probe(out) is not None and ffmpeg.probe(out).video == () and ffmpeg.probe(out).audio == ("aac",)
    fps, samples = 30000 / 1001, _pcm(out)
    assert abs(len(samples) / RATE - report.duration) <= 1 / fps
    assert abs(_switch_time(samples) - (SWITCH - 15 / fps)) <= 1 / fps
