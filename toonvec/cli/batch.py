"""``toonvec export A.mp4 B.mp4 DIR @LIST.txt -o OUTDIR``: many clips, one output each.

The sources are expanded and named here (nothing is read but a list file and a folder's
names); each clip is then a job of :func:`toonvec.batch.export_many`, on a local process
pool (``--jobs``) or a Dask cluster (``--dask``). One progress bar for the batch, a failed
clip's one line as it fails, a table at the end; the exit code is 0 when every clip was
written, else the error tree's code when every failure was of one kind, else 1.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from ..batch import ExportJob, ExportResult, export_many
from ..errors import OptionError, UsageError

#: What a folder given as a source contributes (not recursive): its videos and track files.
CLIP_SUFFIXES = frozenset({".mp4", ".m4v", ".mov", ".mkv", ".avi", ".webm", ".mpg", ".mpeg", ".gif"})
#: Largest list file (``@LIST.txt``) read.
MAX_LIST_BYTES = 1 << 20


def is_batch(args: argparse.Namespace) -> bool:
    """Several sources, a folder of clips, a list file, or a batch flag."""
    return (len(args.source) > 1 or args.jobs is not None or args.dask is not None
            or any(text.startswith("@") or folder_clips(text) for text in args.source))


def folder_clips(text: str) -> list[Path]:
    """The clips a source folder holds, sorted (none for anything else: a folder named like a track
    file, or one without clips, is a source like any other and fails as a clip would)."""
    from ..clip import is_sequence_pattern
    from ..job import is_track_file

    if is_sequence_pattern(text) or is_track_file(text) or not os.path.isdir(text):
        return []
    try:
        return sorted(p for p in Path(text).iterdir() if not p.name.startswith(".") and _is_clip_name(p))
    except OSError:
        return []


def expand_sources(arguments: Sequence[str]) -> list[Path]:
    """Every clip named: the paths as given, a folder's clips (sorted), a list file's lines
    (blank lines and ``#`` comments skipped; paths as if typed here, so a folder listed gives its
    clips too); each clip once."""
    found: list[Path] = []
    for text in arguments:
        for path in _listed(Path(text[1:])) if text.startswith("@") else [Path(text)]:
            found.extend(folder_clips(os.fspath(path)) or [path])
    seen: set[str] = set()
    unique = []
    for path in found:
        key = os.path.realpath(path)
        if key not in seen:
            seen.add(key)
            unique.append(path)
    return unique


def _is_clip_name(path: Path) -> bool:
    return path.is_file() and (path.suffix.lower() in CLIP_SUFFIXES or path.name.lower().endswith(".track.json"))


def _listed(listing: Path) -> list[Path]:
    from ..jsonio import read_bounded

    data = read_bounded(listing, max_bytes=MAX_LIST_BYTES, error=UsageError, what="list of clips")
    lines = data.decode("utf-8", "surrogateescape").splitlines()
    paths = [Path(line.strip()) for line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not paths:
        raise UsageError("lists no clips (one path a line)", path=listing)
    return paths


def output_names(sources: Sequence[Path], folder: Path | None, format: str | None, *,
                 audio: bool = False) -> list[Path]:
    """One output per source: its default name (``talk.mp4`` -> ``talk.json``) in ``folder``, or
    beside the source without one. Names that would collide (the same stem twice, compared
    without case) get ``-2``, ``-3`` ... before the extension, in the order given; so does a name
    that is another clip of the batch (``x.mov`` -> ``x.mp4`` beside a source ``x.mp4``), or
    whose sound beside it (``audio``) would be: each job guards only its own inputs."""
    from ..formats.audio import EXTENSION
    from ..formats.registry import exporters
    from ..job import default_output

    def key(path: Path) -> str:
        return os.path.normcase(os.path.realpath(path)).casefold()

    def keys(path: Path) -> set[str]:
        if not audio or exporter.name in ("mp4", "m4a"):  # as job.plan_sound places the sound
            return {key(path)}
        return {key(path), key(path.with_name(path.name + EXTENSION) if exporter.directory
                               else path.with_suffix(EXTENSION))}

    exporter = exporters()[format or "lottie"]
    inputs = {key(source) for source in sources}
    taken: set[str] = set()
    names = []
    for source in sources:
        target = default_output(source, exporter.extensions, exporter.directory)
        if folder is not None:
            target = folder / target.name
        extension = "" if exporter.directory else exporter.extensions[0]
        stem = target.name[: len(target.name) - len(extension)]
        number = 1
        while keys(target) & (taken | inputs):
            number += 1
            target = target.with_name(f"{stem}-{number}{extension}")
        taken |= keys(target)
        names.append(target)
    return names


def exit_code(results: Sequence[ExportResult]) -> int:
    """0 when all were written; the failures' code when they share one; else 1."""
    codes = {r.error.exit_code for r in results if r.error is not None}
    return 0 if not codes else codes.pop() if len(codes) == 1 else 1


def run_batch(args: argparse.Namespace, options: dict[str, Any]) -> int:
    """Export every source of ``args`` into ``args.output`` (a folder); returns the exit code."""
    from ..progress import Progress
    from . import printable

    folder = None if args.output is None else Path(args.output)
    jobs = batch_jobs(args, options, folder)
    created = folder is not None and not os.path.lexists(folder)
    if folder is not None and created:
        make_folder(folder)
    results: dict[int, ExportResult] = {}
    index = {id(job): k for k, job in enumerate(jobs)}  # a result carries the very job it was given
    try:
        with _executor(args.dask) as executor, contextlib.closing(
                export_many(jobs, executor=executor, workers=args.jobs)) as stream, Progress(
                len(jobs), not args.quiet, "clips") as bar:
            frames = 0
            bar.update(0)  # the bar from the start, not from the first clip done
            for result in stream:
                results[index[id(result.job)]] = result
                if bar.enabled:
                    sys.stderr.write("\r\x1b[K")  # a line said now starts where the bar was
                frames += _tell(result, quiet=args.quiet)
                bar.label = f"clips ({frames} frames)"
                bar.update()
    finally:
        if folder is not None and created and not any(folder.iterdir()):
            folder.rmdir()  # nothing was written: leave no trace of the batch
    ordered = [results[k] for k in sorted(results)]
    if not args.quiet:
        for line in table(ordered):
            print(printable(line), file=sys.stderr)
    return exit_code(ordered)


def make_folder(folder: Path) -> None:
    """OUTDIR, made in a folder that exists (as a single export's output must be), so that removing
    it leaves no trace; a folder that cannot be made is one line naming it."""
    from ..errors import ExportError

    try:
        folder.mkdir()
    except FileNotFoundError:
        raise ExportError("the output folder does not exist", path=folder.parent) from None
    except OSError as exc:
        raise ExportError(f"cannot make the output folder: {exc.strerror or exc}", path=folder) from None


def batch_jobs(args: argparse.Namespace, options: dict[str, Any], folder: Path | None) -> list[ExportJob]:
    """One job per source, checked as far as can be without reading a clip."""
    from ..formats.registry import exporters
    from ..job import check_size, check_window

    if args.jobs is not None and not 1 <= args.jobs <= 256:
        raise OptionError("jobs", "from 1 to 256 worker processes", args.jobs)
    if args.jobs is not None and args.dask is not None:
        raise UsageError("--jobs is for this machine; a Dask cluster has as many workers as were started there")
    check_window(options["start"], options["end"])  # said once, not once per clip
    check_size(options["size"])
    if folder is not None and os.path.lexists(folder) and not folder.is_dir():
        raise UsageError("exists and is not a folder; a batch writes one output per clip into a folder", path=folder)
    if folder is not None and not os.path.lexists(folder) and any(
            folder.suffix.lower() in e.extensions for e in exporters().values()):
        raise UsageError("looks like a file; a batch writes one output per clip into a folder (-o OUTDIR)",
                         path=folder)
    sources = expand_sources(args.source)
    outputs = output_names(sources, folder, options["format"], audio=bool(options.get("audio")))
    options = dict(options)
    format, model = options.pop("format"), options.pop("model")
    if args.dask is not None:  # the paths must mean the same on the workers: shared storage, absolute paths
        sources, outputs = [Path(os.path.abspath(p)) for p in sources], [Path(os.path.abspath(p)) for p in outputs]
        model = os.path.abspath(model) if os.path.exists(model) else model
    return [ExportJob(s, o, format=format, model=model, options=options) for s, o in zip(sources, outputs)]


def _tell(result: ExportResult, *, quiet: bool) -> int:
    """Say how a clip ended (its error always, its warnings unless quiet); the frames it wrote."""
    from . import flag, say

    if result.error is not None:
        if isinstance(result.error, OptionError):
            result.error.option = flag(result.error.option)
        say("error: ", str(result.error))
        return 0
    assert result.report is not None
    if not quiet:
        for message in result.report.warnings:
            say("warning: ", message)  # it names the clip
    return result.report.frames


@contextlib.contextmanager
def _executor(address: str | None) -> Iterator[Any]:
    if address is None:
        yield None
        return
    try:
        from ..cluster import dask_executor
    except ImportError:
        raise UsageError("--dask needs Dask's distributed package: pip install 'toonvec[dask]'") from None
    with dask_executor(address) as executor:
        yield executor


def table(results: Sequence[ExportResult]) -> list[str]:
    """The batch's summary: clip, output, frames, size, time, status."""
    from . import size_text

    rows = [("clip", "output", "frames", "size", "time", "status")]
    for r in results:
        if r.report is not None:
            output = " + ".join([r.report.path, *(Path(b.path).name for b in r.beside)])  # out/talk.json + talk.m4a
            rows.append((os.fspath(r.job.source), output, str(r.report.frames), size_text(r.report.bytes),
                         f"{r.seconds:.1f} s", "ok"))
        else:
            error = r.error
            status = f"failed: {type(error).__name__} (exit {error.exit_code})" if error is not None else "failed"
            rows.append((os.fspath(r.job.source), os.fspath(r.job.output or "-"), "-", "-", f"{r.seconds:.1f} s",
                         status))
    widths = [max(len(row[c]) for row in rows) for c in range(len(rows[0]))]
    right = {2, 3, 4}
    failed = sum(r.error is not None for r in results)
    lines = ["  ".join(cell.rjust(w) if c in right else cell.ljust(w) for c, (cell, w) in enumerate(zip(row, widths)))
             .rstrip() for row in rows]
    lines.append(f"{len(results) - failed} of {len(results)} clips written" + (f", {failed} failed" if failed else ""))
    return lines
