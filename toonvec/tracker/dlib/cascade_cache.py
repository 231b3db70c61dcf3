"""The landmark predictor's arrays, kept in the user's cache: dlib's 99 MB file is read once.

dlib deserialises its file in 1.0-1.3 s, holding the interpreter lock throughout, on every run;
:mod:`dlibfile` converts it in about 2 s, once. The arrays are kept as an uncompressed ``.npz``
(one per model file, named by a hash of the file's size and its first and last MiB, so a copy
of the same file finds the same cache and an edited one does not), read back in some 30 ms.
Not memory-mapped: the predictor reads 7,500 leaves scattered over 65 MB per face, and from a
file's 4 KB pages (one TLB miss each, dear in a virtual machine) that took 10 ms a face instead
of 4 ms from memory, where numpy asks for huge pages. Written to a
temporary file and renamed, so a reader sees a whole cache or none; a cache that cannot be read
is made again, one that cannot be written is passed over (the arrays are used from memory).
"""

from __future__ import annotations

import hashlib
import os
import struct
import zipfile
from dataclasses import fields
from pathlib import Path

import numpy as np

from toonvec.tracker.dlib.cachefile import keep_cached
from toonvec.tracker.dlib.dlibfile import CascadeArrays, read_cascade

#: Changes when the arrays kept change (their names, types or layout).
FORMAT = 1
#: Bytes hashed from each end of the model file to name its cache.
_ENDS = 1 << 20


def cache_file(model_path: str, folder: Path) -> Path:
    """Where the arrays of the model at ``model_path`` are kept in ``folder``."""
    digest = hashlib.blake2b(f"{FORMAT}:".encode(), digest_size=12)
    with open(model_path, "rb") as handle:
        size = os.fstat(handle.fileno()).st_size
        digest.update(str(size).encode())
        digest.update(handle.read(_ENDS))
        if size > _ENDS:
            handle.seek(max(_ENDS, size - _ENDS))
            digest.update(handle.read(_ENDS))
    return folder / f"shape_predictor-{digest.hexdigest()}.npz"


def load_cascade(model_path: str, folder: Path | None) -> CascadeArrays:
    """The cascade of the dlib model at ``model_path``: from the cache in ``folder`` if it holds
    it, else read from the model (and kept there if it can be). Raises
    :class:`~toonvec.tracker.dlib.dlibfile.DlibFileError` for a file the reader does not know."""
    cached = None
    if folder is not None:
        try:
            cached = cache_file(model_path, folder)
        except OSError:
            cached = None  # the model cannot be read: read_cascade says so below
        if cached is not None:
            arrays = read_cache(cached)
            if arrays is not None:
                return arrays
    arrays = read_cascade(model_path)
    if cached is not None:
        write_cache(arrays, cached)
    return arrays


def write_cache(arrays: CascadeArrays, path: Path) -> bool:
    """Keep ``arrays`` at ``path`` (whole or not at all); False when the folder is not writable."""
    def write(temporary: str) -> None:
        with open(temporary, "wb") as stream:  # a file, not a name: savez would add ".npz" to one
            np.savez(stream, **{field.name: getattr(arrays, field.name) for field in fields(arrays)})

    return keep_cached(path, write)


def read_cache(path: Path) -> CascadeArrays | None:
    """The arrays kept at ``path``; None when there are none or they do not make a cascade (cut
    short, written by another version, not ours)."""
    try:
        members = _members(path)
    except (OSError, ValueError, zipfile.BadZipFile, struct.error):
        return None
    names = [field.name for field in fields(CascadeArrays)]
    if sorted(members) != sorted(names):
        return None
    arrays = CascadeArrays(**{name: members[name] for name in names})
    return arrays if _consistent(arrays) else None


def _members(path: Path) -> dict[str, np.ndarray]:
    """Every array of an uncompressed ``.npz``, read straight from where it lies in the zip file
    (``np.load`` takes 0.18 s over the same, checking the zip's CRCs)."""
    out: dict[str, np.ndarray] = {}
    with open(path, "rb") as handle, zipfile.ZipFile(handle) as archive:
        for info in archive.infolist():
            if info.compress_type != zipfile.ZIP_STORED or not info.filename.endswith(".npy"):
                raise ValueError("not an uncompressed npz")
            handle.seek(info.header_offset)
            local = handle.read(30)
            if local[:4] != b"PK\x03\x04":
                raise ValueError("a damaged zip member")
            name_length, extra_length = struct.unpack("<HH", local[26:30])
            start = info.header_offset + 30 + name_length + extra_length
            handle.seek(start)
            version = np.lib.format.read_magic(handle)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
            elif version == (2, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
            else:
                raise ValueError("an npy version this reader does not know")
            if dtype.hasobject or fortran:
                raise ValueError("not a plain array")
            offset = handle.tell()
            count = int(np.prod(shape))
            if offset - start + count * dtype.itemsize != info.file_size:
                raise ValueError("an array's size does not match its member")
            array = np.empty(shape, dtype)
            if handle.readinto(memoryview(array.reshape(-1)).cast("B")) != array.nbytes:
                raise ValueError("an array is cut short")
            out[info.filename[:-4]] = array
    return out


def _consistent(arrays: CascadeArrays) -> bool:
    """Whether the arrays make a cascade the predictor can run without reading out of bounds."""
    try:
        levels, trees, splits = arrays.thresholds.shape
        points = arrays.initial_shape.shape[0]
        pixels = arrays.anchors.shape[1]
        shapes_ok = (arrays.initial_shape.shape == (points, 2)
                     and arrays.split_pixels.shape == (levels, trees, splits, 2)
                     and arrays.leaves.shape == (levels, trees, splits + 1, points, 2)
                     and arrays.anchors.shape == (levels, pixels)
                     and arrays.deltas.shape == (levels, pixels, 2))
    except (ValueError, IndexError):
        return False
    types_ok = (arrays.initial_shape.dtype == np.float32 and arrays.thresholds.dtype == np.float32
                and arrays.leaves.dtype == np.float32 and arrays.deltas.dtype == np.float32
                and arrays.split_pixels.dtype == np.int16 and arrays.anchors.dtype == np.int16)
    if not (shapes_ok and types_ok) or min(levels, trees, splits, points, pixels) < 1:
        return False
    return bool(0 <= arrays.split_pixels.min() and arrays.split_pixels.max() < pixels
                and 0 <= arrays.anchors.min() and arrays.anchors.max() < points)
