"""A forked child's result sent back without the objects the parent holds already.

A child forked to post-process runs (a suite case's metrics) returns a result that refers to the runs'
trajectories, tens of megabytes each, which the parent has: `dumps` writes each object of `shared`
(the parent's, by ``id`` as the child inherited them) as its key only, and `loads` puts the parent's own
object back in its place.  Everything else is pickled as usual.
"""

from __future__ import annotations

import io
import pickle
from typing import Any, Mapping


class _Pickler(pickle.Pickler):
    def __init__(self, file, keys: Mapping[int, str]):
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self._keys = keys

    def persistent_id(self, obj: Any) -> str | None:
        return self._keys.get(id(obj))


class _Unpickler(pickle.Unpickler):
    def __init__(self, file, objects: Mapping[str, Any]):
        super().__init__(file)
        self._objects = objects

    def persistent_load(self, key: str) -> Any:
        return self._objects[key]


def dumps(obj: Any, shared: Mapping[str, Any]) -> bytes:
    """`obj` pickled, each object of `shared` (key -> object, as inherited from the parent) by its key."""
    buf = io.BytesIO()
    _Pickler(buf, {id(v): k for k, v in shared.items()}).dump(obj)
    return buf.getvalue()


def loads(data: bytes, shared: Mapping[str, Any]) -> Any:
    """The object `dumps` wrote, with the parent's objects of `shared` in their places."""
    return _Unpickler(io.BytesIO(data), shared).load()
