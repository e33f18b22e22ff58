"""A forked child's result sent back without the objects the parent holds already, and its large arrays
without the pipe.

A child forked to post-process runs (a suite case's metrics) returns a result that refers to the runs'
trajectories, tens of megabytes each, which the parent has: `dumps` writes each object of `shared`
(the parent's, by ``id`` as the child inherited them) as its key only, and `loads` puts the parent's own
object back in its place.  The arrays the child made (a pair's samples on a common grid: hundreds of
megabytes for a 60-s case) go out of band (pickle protocol 5) into a `Spill`, an unnamed file that the
parent opened before the fork, and the parent reads them back in one pass: never pushed through the pipe
in 64 kB pieces (where a 700 MB result took ~5 s to send and read), never left on disk, and no file
descriptor kept per result.  A spill folder that is full sends the arrays through the pipe instead.
Everything else is pickled as usual.
"""

from __future__ import annotations

import io
import os
import pickle
import tempfile
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

#: Buffers at least this large go into the spill file; smaller ones stay in the pickle.
SPILL_MIN_BYTES = 1 << 20
_ALIGN = 64  # each buffer starts on a cache line (and any dtype's alignment)


def _spill_file():
    """An unnamed file in memory-backed /dev/shm when it is there, has room (Docker's default is 64 MB) and
    takes files (a read-only mount does not, whatever os.access tells root), else in the temporary folder."""
    try:
        if (st := os.statvfs("/dev/shm")).f_bavail * st.f_frsize >= 4 << 30:
            return tempfile.TemporaryFile(dir="/dev/shm")
    except OSError:
        pass
    return tempfile.TemporaryFile()


class Spill:
    """An unnamed temporary file, opened by the parent before it forks the child that fills it (so nothing
    is left behind whatever happens to the child); `close` it once the result is loaded."""

    def __init__(self) -> None:
        self._file = _spill_file()
        self._end = 0

    def write(self, data: memoryview) -> tuple[int, int]:
        """Append `data` (the child's side); its (offset, length) in the file."""
        offset = -(-self._end // _ALIGN) * _ALIGN
        fd, view, done = self._file.fileno(), data, 0  # a PickleBuffer's raw(): contiguous bytes
        while done < view.nbytes:
            done += os.pwrite(fd, view[done:], offset + done)
        self._end = offset + view.nbytes
        return offset, view.nbytes

    def views(self, spans: list[tuple[int, int]]) -> list[memoryview]:
        """The buffers at `spans` (the parent's side): the file read into memory of this process, once."""
        if not spans:
            return []
        fd = self._file.fileno()
        whole = memoryview(np.empty(os.fstat(fd).st_size, dtype=np.uint8))  # not zeroed: every byte is read
        done = 0
        while done < whole.nbytes:
            got = os.preadv(fd, [whole[done:]], done)
            if got == 0:
                raise EOFError(f"spill file ends at {done} of {whole.nbytes} bytes")
            done += got
        return [whole[offset:offset + length] for offset, length in spans]

    def close(self) -> None:
        self._file.close()


@dataclass
class Sent:
    """What `dumps` returns: the pickle and where its out-of-band buffers are in the spill file."""

    data: bytes
    spans: list[tuple[int, int]] = field(default_factory=list)


class _Pickler(pickle.Pickler):
    def __init__(self, file, keys: Mapping[int, str], buffer_callback=None):
        super().__init__(file, protocol=5, buffer_callback=buffer_callback)
        self._keys = keys

    def persistent_id(self, obj: Any) -> str | None:
        return self._keys.get(id(obj))


class _Unpickler(pickle.Unpickler):
    def __init__(self, file, objects: Mapping[str, Any], buffers):
        super().__init__(file, buffers=buffers)
        self._objects = objects

    def persistent_load(self, key: str) -> Any:
        return self._objects[key]


def dumps(obj: Any, shared: Mapping[str, Any], spill: Spill | None = None) -> Sent:
    """`obj` pickled, each object of `shared` (key -> object, as inherited from the parent) by its key, and
    with `spill` each buffer of at least `SPILL_MIN_BYTES` written there instead."""
    spans: list[tuple[int, int]] = []

    def out_of_band(buf: pickle.PickleBuffer) -> bool:
        raw = buf.raw()
        if raw.nbytes < SPILL_MIN_BYTES:
            return True
        spans.append(spill.write(raw))
        return False

    out, keys = io.BytesIO(), {id(v): k for k, v in shared.items()}
    try:
        _Pickler(out, keys, out_of_band if spill is not None else None).dump(obj)
    except OSError:  # the spill folder is full: everything in the pickle
        if spill is None:
            raise
        return dumps(obj, shared)
    return Sent(out.getvalue(), spans)


def loads(sent: Sent, shared: Mapping[str, Any], spill: Spill | None = None) -> Any:
    """The object `dumps` wrote, with the parent's objects of `shared` in their places and its large
    arrays read back from `spill`."""
    return _Unpickler(io.BytesIO(sent.data), shared, spill.views(sent.spans) if spill is not None else None).load()
