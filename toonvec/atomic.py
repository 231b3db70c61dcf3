"""Outputs appear whole or not at all, and never replace what the user did not ask to replace.

Everything toonvec writes goes to a temporary sibling first, is flushed to disk
(fsync), and is renamed into place only when complete, so an error, a signal
or a full disk never leaves a half-written file, and an existing file survives
a failed run.

Creation is exclusive: a target that did not exist when the write began is
linked into place (``link`` fails if anything has appeared there since, a
concurrent run's output or a dangling symlink alike) and is never replaced. A
target that did exist is replaced only because the caller checked it first
(:func:`check_output_path`, which wants ``--force``).

A frame folder carries a marker file, :data:`FOLDER_MARK`. An existing folder
is replaced only when it holds nothing but a previous toonvec output (the
marker and frame files), and only after the new folder is complete.
"""

from __future__ import annotations

import errno
import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from .errors import ExportError, ToonvecError, UsageError
from .native import is_native

#: The file that marks a folder as a toonvec frame sequence (and says what is in it).
FOLDER_MARK = ".toonvec-frames"
#: What a marked folder may hold besides its marker.
_FRAME_FILE = re.compile(r"frame_\d{5,}\.(svg|png)")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot sync a directory; the data itself is synced
    finally:
        os.close(fd)


def _prefix(target: Path) -> str:
    """Temporary names start like the target's (hidden), or plainly when the name is not UTF-8,
    so the libraries that write through them (OpenCV) can take the path."""
    return f".{target.name}." if is_native(target.name) else ".toonvec."


def _parent(target: Path) -> Path:
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ExportError("the output folder does not exist", path=folder)
    return folder


def _place_file(tmp: Path, target: Path, *, existed: bool) -> None:
    """Put ``tmp`` at ``target``: replace what existed at the start, else create exclusively."""
    if existed:
        os.replace(tmp, target)
        return
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise ExportError("appeared while toonvec was writing it (another run?); it was not replaced",
                          path=target) from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
            raise
        # No hard links here (some FUSE and FAT mounts): check, then rename.
        if os.path.lexists(target):
            raise ExportError("appeared while toonvec was writing it (another run?); it was not replaced",
                              path=target) from None
        os.replace(tmp, target)
    else:
        tmp.unlink()


@contextmanager
def atomic_path(target: str | os.PathLike[str], *, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; move it onto ``target`` once complete."""
    target = Path(target)
    folder = _parent(target)
    existed = os.path.lexists(target)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=_prefix(target), suffix=suffix or target.suffix or ".tmp", dir=folder)
    except OSError as exc:
        raise ExportError(f"cannot write here: {exc.strerror or exc}", path=target) from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the user's usual mode
        _fsync(tmp)
        _place_file(tmp, target, existed=existed)
        _fsync_dir(folder)
    except OSError as exc:
        raise ExportError(f"cannot write: {exc.strerror or exc}", path=target) from None
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes_atomic(target: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``target`` all at once."""
    with atomic_path(target) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(data)


def write_durably(path: Path, data: bytes) -> int:
    """Write a new file inside a folder that is itself placed atomically; synced. Returns its size."""
    try:
        with open(path, "xb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
    except OSError as exc:
        raise ExportError(f"cannot write: {exc.strerror or exc}", path=path) from None
    return len(data)


def is_toonvec_folder(folder: Path) -> bool:
    """Whether ``folder`` holds nothing but a frame sequence toonvec wrote (or nothing at all)."""
    entries = list(os.scandir(folder))
    if not entries:
        return True
    names = {entry.name for entry in entries}
    return FOLDER_MARK in names and all(
        entry.is_file(follow_symlinks=False) and (entry.name == FOLDER_MARK or _FRAME_FILE.fullmatch(entry.name))
        for entry in entries
    )


@contextmanager
def atomic_dir(target: str | os.PathLike[str], *, mark: dict[str, object] | None = None) -> Iterator[Path]:
    """Yield a temporary folder beside ``target``; it becomes ``target`` once complete.

    The folder gets the marker file, with ``mark`` as its JSON content as it
    stands when the body is done (so a writer may add its final counts). An
    existing ``target`` is replaced only if it is a toonvec folder, and only
    once the new one is complete.
    """
    target = Path(target)
    folder = _parent(target)
    existed = os.path.lexists(target)
    if existed and not (target.is_dir() and not target.is_symlink() and is_toonvec_folder(target)):
        raise ExportError("exists and is not a frame folder toonvec wrote; it was left alone", path=target)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=_prefix(target), dir=folder))
    except OSError as exc:
        raise ExportError(f"cannot write here: {exc.strerror or exc}", path=target) from None
    try:
        with _named_as(target, tmp):
            yield tmp
        marker = json.dumps({"toonvec": "frames", **(mark or {})}, sort_keys=True).encode("utf-8")
        write_durably(tmp / FOLDER_MARK, marker)
        _fsync_dir(tmp)
        try:
            os.chmod(tmp, 0o777 & ~_umask())
        except OSError as exc:
            raise ExportError(f"cannot write: {exc.strerror or exc}", path=target) from None
        _place_dir(tmp, target, existed=existed)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


@contextmanager
def _named_as(target: Path, private: Path) -> Iterator[None]:
    """Errors about anything under ``private`` name the same place under ``target``: the user
    knows the output, not the temporary name it is written under."""
    try:
        yield
    except ToonvecError as exc:
        prefix = os.fspath(private)
        if exc.path is not None and (exc.path == prefix or exc.path.startswith(prefix + os.sep)):
            exc.path = os.fspath(target) + exc.path[len(prefix):]
        raise


def _place_dir(tmp: Path, target: Path, *, existed: bool) -> None:
    """Put folder ``tmp`` at ``target``: replace a toonvec folder that existed at the start, else
    create; anything else found there is left alone. The old folder goes only once the new is in."""
    folder = _parent(target)
    old: Path | None = None
    try:
        if os.path.lexists(target):
            if not existed or target.is_symlink() or not is_toonvec_folder(target):
                raise ExportError("changed while toonvec was writing it; it was left alone", path=target)
            old = Path(tempfile.mkdtemp(prefix=f"{_prefix(target)}old.", dir=folder))
            os.rmdir(old)
            os.replace(target, old)
        os.rename(tmp, target)
        _fsync_dir(folder)
    except BaseException as exc:  # a signal between the two renames must not lose the old folder
        if old is not None and not os.path.lexists(target):
            os.replace(old, target)
            old = None
        if isinstance(exc, OSError):
            raise ExportError(f"cannot write: {exc.strerror or exc}", path=target) from None
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


@contextmanager
def placed(target: str | os.PathLike[str], *, replace: bool, directory: bool) -> Iterator[Path]:
    """A private name beside ``target`` for a writer to fill; moved onto ``target`` once it is done.

    The decision to replace is the caller's, made when it checked the output
    (``replace``: it existed and ``--force`` was given), not the writer's, made
    later: a file that appears at ``target`` in between (another run) makes this
    fail and stays as it was.
    """
    target = Path(target)
    folder = _parent(target)
    try:
        if directory:
            tmp = Path(tempfile.mkdtemp(prefix=_prefix(target), dir=folder))
        else:
            fd, name = tempfile.mkstemp(prefix=_prefix(target), suffix=target.suffix or ".tmp", dir=folder)
            os.close(fd)
            tmp = Path(name)
    except OSError as exc:
        raise ExportError(f"cannot write here: {exc.strerror or exc}", path=target) from None
    try:
        with _named_as(target, tmp):
            yield tmp
        if directory:
            _place_dir(tmp, target, existed=replace)
        else:
            try:
                _place_file(tmp, target, existed=replace)
                _fsync_dir(folder)
            except OSError as exc:
                raise ExportError(f"cannot write: {exc.strerror or exc}", path=target) from None
    finally:
        if tmp.is_dir() and not tmp.is_symlink():
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            tmp.unlink(missing_ok=True)


def sequence_files(pattern: str) -> list[Path]:
    """The files an image-sequence pattern such as ``frames/%04d.png`` names (existing ones)."""
    folder = Path(pattern).parent if str(Path(pattern).parent) else Path(".")
    spec = re.compile(r"%0?\d*d")
    name = Path(pattern).name
    pieces = spec.split(name)
    if len(pieces) != 2 or not folder.is_dir():
        return []
    regex = re.compile(re.escape(pieces[0]) + r"\d+" + re.escape(pieces[1]))
    return [folder / entry.name for entry in os.scandir(folder) if regex.fullmatch(entry.name)]


def _identity(path: Path) -> tuple[int, int] | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_dev, st.st_ino)


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def check_output_path(output: Path, *, force: bool, inputs: Sequence[Path] | Iterable[Path] = ()) -> None:
    """Refuse an output that is, holds or would replace an input, or anything existing without ``--force``.

    Inputs are compared by their real paths (symlinks resolved) and by file
    identity (hard links), so no spelling of a path lets an output destroy
    the clip, a frame of an image sequence, a track file or a model file.
    """
    real_output = Path(os.path.realpath(output))
    output_id = _identity(output)
    for source in inputs:
        if not os.path.lexists(source):
            continue
        real_source = Path(os.path.realpath(source))
        if _inside(real_source, real_output) or (output_id is not None and output_id == _identity(source)):
            what = "the input" if real_source == real_output or output_id == _identity(source) else "an input"
            raise UsageError(f"the output is or holds {what} ({source}); choose another output path", path=output)
    if os.path.lexists(output) and not force:
        raise UsageError("already exists; pass --force to overwrite it", path=output)
