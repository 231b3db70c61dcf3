"""Batch export: many clips on all cores or on a Dask cluster, the same bytes as one at a time.

The batch is four real clips (the shared clip, the sample, and a copy of each under the same
names in another folder) and one corrupt clip; windows are short (``--end 1``) so the real
tracker runs on every clip without making the suite slow.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import toonvec
from toonvec.batch import ExportJob, ExportResult, worker_counts
from toonvec.cli.batch import exit_code, expand_sources, output_names
from toonvec.errors import ClipError, NoFaceError, OptionError, UsageError

WINDOW = ["--end", "1"]
#: What each clip of the batch is written as, in the order given.
NAMES = ["obama2s.json", "talking.json", "obama2s-2.json", "talking-2.json"]


def toonvec_cli(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run([sys.executable, "-m", "toonvec", *args], check=False, capture_output=True, text=True,
                          timeout=timeout, env=env)


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory, obama_clip: Path, repo_root: Path) -> dict[str, object]:
    """The clips, a list file naming two of them, and each clip exported on its own."""
    root = tmp_path_factory.mktemp("batch")
    sample = repo_root / "samples" / "talking.mp4"
    copies = root / "copies"
    copies.mkdir()
    shutil.copy(obama_clip, copies / "obama2s.mp4")
    shutil.copy(sample, copies / "talking.mp4")
    corrupt = root / "corrupt.mp4"
    corrupt.write_bytes(obama_clip.read_bytes()[:40_000])  # the header is there, the frames are not
    listing = root / "clips.txt"
    listing.write_text(f"# the batch's last clip\n\n{corrupt}\n", encoding="utf-8")
    sources = [obama_clip, sample, copies / "obama2s.mp4", copies / "talking.mp4"]
    singles = []
    for k, source in enumerate(sources):
        report = toonvec.export(source, root / f"single{k}.json", end=1.0)
        singles.append(Path(report.path).read_bytes())
    arguments = [str(obama_clip), str(sample), str(copies), f"@{listing}"]
    return {"root": root, "arguments": arguments, "singles": singles, "corrupt": corrupt}


def _check_batch(result: subprocess.CompletedProcess, out: Path, batch: dict[str, object], *,
                 only_toonvec: bool = True) -> None:
    """Four outputs byte for byte the single exports; the corrupt clip failed alone, on one line.

    ``only_toonvec``: nothing but toonvec's own lines on stderr (a Dask client may log its own).
    """
    assert result.returncode == ClipError.exit_code, result.stderr  # the only failure's code
    assert sorted(p.name for p in out.iterdir()) == sorted(NAMES), result.stderr  # nothing else, nothing temporary
    for name, single in zip(NAMES, batch["singles"]):  # type: ignore[call-overload]
        assert (out / name).read_bytes() == single, name
    errors = [line for line in result.stderr.splitlines() if line.startswith("toonvec: error:")]
    assert len(errors) == 1 and "corrupt.mp4" in errors[0], result.stderr
    table = result.stderr.splitlines()
    if only_toonvec:
        assert "Traceback" not in result.stderr
        assert table[-1] == "4 of 5 clips written, 1 failed", result.stderr
    assert "4 of 5 clips written, 1 failed" in table, result.stderr
    assert any("corrupt.mp4" in line and "failed: ClipError (exit 3)" in line for line in table)
    assert sum(" ok" in line for line in table) == 4


def test_a_batch_on_two_processes_writes_the_bytes_of_single_exports(batch: dict[str, object]) -> None:
    out = batch["root"] / "out"  # type: ignore[operator]
    result = toonvec_cli("export", *batch["arguments"], "-o", str(out), *WINDOW, "--jobs", "2")  # type: ignore[misc]
    _check_batch(result, out, batch)


def test_the_same_batch_on_a_dask_cluster_writes_the_same_bytes(batch: dict[str, object]) -> None:
    distributed = pytest.importorskip("distributed")
    out = batch["root"] / "dask"  # type: ignore[operator]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        result = toonvec_cli("export", *batch["arguments"], "-o", str(out), *WINDOW,  # type: ignore[misc]
                             "--dask", cluster.scheduler_address)
        with distributed.Client(cluster) as client:
            counts = client.run(worker_counts)
    _check_batch(result, out, batch, only_toonvec=False)
    # Each worker loaded dlib's models once (its plugin), and its clips tracked with them.
    assert [loads for loads, _ in counts.values()] == [1, 1], counts
    assert sum(clips for _, clips in counts.values()) == 4, counts  # the corrupt clip never got that far


def test_export_many_yields_every_result_and_the_error_of_a_bad_clip(batch: dict[str, object]) -> None:
    """From Python, on a thread pool (no worker state: each clip loads its tracker, as export does)."""
    from concurrent.futures import ThreadPoolExecutor

    root: Path = batch["root"]  # type: ignore[assignment]
    jobs = [ExportJob(root / "copies" / "talking.mp4", root / "api" / "talking.json", options={"end": 1.0}),
            ExportJob(batch["corrupt"], root / "api" / "corrupt.json"),  # type: ignore[arg-type]
            ExportJob(root / "copies" / "talking.mp4", root / "api" / "x.json", options={"end": -1.0})]
    (root / "api").mkdir()
    with ThreadPoolExecutor(2) as pool:
        results = list(toonvec.export_many(jobs, executor=pool))
    assert {id(r.job) for r in results} == {id(j) for j in jobs}  # the caller's own jobs come back
    by_output = {Path(r.job.output).name: r for r in results}  # type: ignore[arg-type]
    assert by_output["talking.json"].ok and (root / "api" / "talking.json").read_bytes() == batch["singles"][3]  # type: ignore[index]
    assert isinstance(by_output["corrupt.json"].error, ClipError)
    assert isinstance(by_output["x.json"].error, OptionError) and by_output["x.json"].error.option == "end"
    assert sorted(p.name for p in (root / "api").iterdir()) == ["talking.json"]


def test_a_job_that_writes_the_sound_beside_is_written(obama_track, tmp_path: Path) -> None:
    """``audio=True`` makes two outputs (the Lottie and OUT.m4a): the job is still one result, ok."""
    from concurrent.futures import ThreadPoolExecutor

    from toonvec.cli.batch import table
    from toonvec.tracker import save_track

    track = tmp_path / "obama2s.track.json"
    save_track(obama_track, track)
    jobs = [ExportJob(track, tmp_path / "out" / "talk.json", options={"audio": True, "end": 0.5})]
    (tmp_path / "out").mkdir()
    with ThreadPoolExecutor(1) as pool:
        (result,) = toonvec.export_many(jobs, executor=pool)
    assert result.ok, result.error
    assert Path(result.report.path).name == "talk.json" and [Path(b.path).name for b in result.beside] == ["talk.m4a"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["talk.json", "talk.m4a"]
    assert "talk.json + talk.m4a" in table([result])[1] and table([result])[1].endswith("ok")


def test_a_worker_loads_the_tracker_once_for_all_its_clips(batch: dict[str, object]) -> None:
    """A process pool of one's own, with toonvec's initializer: three clips, one model load."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from toonvec.batch import start_worker

    root: Path = batch["root"]  # type: ignore[assignment]
    (root / "own").mkdir()
    clip = root / "copies" / "talking.mp4"
    jobs = [ExportJob(clip, root / "own" / f"{k}.json", options={"end": 0.3}) for k in range(3)]
    context = multiprocessing.get_context("forkserver")
    with ProcessPoolExecutor(1, mp_context=context, initializer=start_worker) as pool:
        results = list(toonvec.export_many(jobs, executor=pool))
        assert pool.submit(worker_counts).result() == (1, 3)  # one load, three clips tracked with it
    assert all(r.ok for r in results), [str(r.error) for r in results]
    assert len({(root / "own" / f"{k}.json").read_bytes() for k in range(3)}) == 1


def test_ctrl_c_stops_the_workers_and_leaves_nothing(obama_clip: Path, tmp_path: Path) -> None:
    copy = tmp_path / "again.mp4"
    shutil.copy(obama_clip, copy)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "toonvec", "export", str(obama_clip), str(copy), "-o", str(out), "--jobs", "2",
         "--format", "png-frames", "--size", "512"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 300
    # Wait until a worker writes frames into its temporary folder; then interrupt the parent alone.
    while time.monotonic() < deadline and not (out.is_dir() and any(p.name.startswith(".") for p in out.iterdir())):
        time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines() == ["toonvec: interrupted; no partial output was left"]
    assert not out.exists() or not any(out.iterdir()), list(out.iterdir())


def test_sources_expand_and_names_stay_apart(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for name in ("a/talk.mp4", "a/Talk.MOV", "a/notes.txt", "a/.hidden.mp4", "b/talk.mp4", "b/talk.track.json"):
        (tmp_path / name).write_bytes(b"x")
    listing = tmp_path / "list.txt"
    listing.write_text(f"{tmp_path / 'b' / 'talk.mp4'}\n# a comment\n\n{tmp_path / 'a' / 'talk.mp4'}\n")
    sources = expand_sources([str(tmp_path / "a"), f"@{listing}", str(tmp_path / "b" / "talk.track.json")])
    assert [p.relative_to(tmp_path).as_posix() for p in sources] == [
        "a/Talk.MOV", "a/talk.mp4", "b/talk.mp4", "b/talk.track.json"]  # a clip listed twice runs once
    listing.write_text(f"{tmp_path / 'a'}\n")  # a folder listed, as if typed: its clips
    assert [p.name for p in expand_sources([f"@{listing}"])] == ["Talk.MOV", "talk.mp4"]
    names = [p.name for p in output_names(sources, tmp_path / "out", None)]
    assert names == ["Talk.json", "talk-2.json", "talk-3.json", "talk-4.json"]  # no two alike, even by case
    assert [p.name for p in output_names(sources[:1], None, "svg-frames")] == ["Talk_frames"]
    # No output is another clip of the batch (with --force, x.mov's preview would overwrite x.mp4),
    # nor is the sound written beside one.
    clips = [tmp_path / "a" / "x.mov", tmp_path / "a" / "x.mp4"]
    assert [p.name for p in output_names(clips, None, "mp4")] == ["x-2.mp4", "x.toon.mp4"]
    clips = [tmp_path / "a" / "x.mov", tmp_path / "a" / "x.m4a"]  # a video may be named .m4a
    assert [p.name for p in output_names(clips, None, "lottie", audio=True)] == ["x-2.json", "x-3.json"]
    assert [p.name for p in output_names(clips, None, "lottie")] == ["x.json", "x-2.json"]


def test_the_exit_code_is_the_failures_own_when_they_agree() -> None:
    job = ExportJob("a.mp4")
    ok = ExportResult(job, report=None)
    clip, face = ExportResult(job, error=ClipError("x")), ExportResult(job, error=NoFaceError("y"))
    assert exit_code([ok, ok]) == 0
    assert exit_code([ok, clip, clip]) == ClipError.exit_code
    assert exit_code([clip, face]) == 1


def test_bad_batch_arguments_are_one_line(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    (tmp_path / "file").write_text("x")
    os.mkfifo(tmp_path / "fifo")
    for args, code, words in (
        ([str(tmp_path / "empty")], 3, "is a directory"),  # a folder without clips is no batch: a bad clip
        ([str(tmp_path / "empty"), "--jobs", "1", "-q"], 3, "is a directory"),  # in a batch, the same line
        ([f"@{tmp_path / 'missing.txt'}"], 2, "no such list of clips"),
        ([f"@{tmp_path / 'fifo'}"], 2, "not a regular file"),  # opened without blocking
        (["a.mp4", "b.mp4", "-o", str(tmp_path / "file")], 2, "is not a folder"),
        (["a.mp4", "b.mp4", "--jobs", "0"], 2, "--jobs must be"),
        (["a.mp4", "b.mp4", "-o", str(tmp_path / "no" / "out")], 8, "the output folder does not exist"),
    ):
        result = toonvec_cli("export", *args)
        assert result.returncode == code, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0], result.stderr
    assert not (tmp_path / "no").exists()  # OUTDIR is made in a folder that is there, or not at all


def test_export_many_refuses_bad_arguments_at_the_call() -> None:
    """Before any result is asked for: a generator that raised only on its first result would let a
    caller think the batch had started."""
    from concurrent.futures import ThreadPoolExecutor

    with pytest.raises(UsageError, match="workers must be"):
        toonvec.export_many(["a.mp4"], workers=0)
    with ThreadPoolExecutor(1) as pool, pytest.raises(UsageError, match="its own workers"):
        toonvec.export_many(["a.mp4"], executor=pool, workers=2)
