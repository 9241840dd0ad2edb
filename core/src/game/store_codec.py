"""How values are written into the run store's columns and read back, exactly.

- Checkpoint states (the generator state and the search's counters) are JSON text
  (:func:`dump_state`, :func:`load_state`), exact: Python ints of any size stay ints (numpy's
  generator state holds 128-bit integers), numpy scalars become Python numbers, and arrays and
  tuples are tagged (``{"__ndarray__": dtype, "shape": [...], "data": [...]}``,
  ``{"__tuple__": [...]}``), so ``load_state(dump_state(s))`` gives back equal values
  (arrays with their dtype and shape, tuples as tuples). A value without an exact JSON form
  (a set, an object) is a :class:`TypeError` when writing, never a lossy approximation.
- Nothing is ever unpickled or executed: loading builds plain data only, and an array may only
  be of a numeric dtype (no object arrays). A decoded state is checked by
  :func:`state_problem` before a search resumes from it.
- Behaviours are float32 blobs (:func:`blob`, :func:`unblob`); a blob that is not a whole
  number of float32 values is a one-line :class:`~game.errors.StoreError`.
- JSON columns (genomes, parents, features, summaries, meta values) are decoded by
  :func:`decode_json`, which calls text that is not JSON a damaged store.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from .errors import StoreError
from .store_sqlite import damaged

#: the generators a checkpoint's ``rng`` may name (numpy's; default_rng makes PCG64)
BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")
_COUNTERS = ("evaluations", "invalid", "bootstrap", "inserts", "next_id")


def blob(array: np.ndarray) -> bytes:
    """A behaviour as a float32 blob."""
    return np.ascontiguousarray(array, dtype=np.float32).tobytes()


def unblob(data: bytes, where: Any = "the run store") -> np.ndarray:
    """A float32 blob back as a 1-D array; :class:`StoreError` for a blob that is none."""
    if not isinstance(data, bytes | memoryview) or len(data) % 4:
        size = len(data) if isinstance(data, bytes | str) else type(data).__name__
        raise StoreError(f"{where}: the store is damaged (a behaviour holds {size} bytes, not "
                         "float32 values); restore it from a copy or run again")
    return np.frombuffer(data, dtype=np.float32).copy()


def decode_json(text: Any, where: Any, what: str) -> Any:
    """The JSON text ``text`` of the store ``where`` decoded; :func:`damaged` ("``what`` is
    not valid JSON") when it is not JSON text."""
    try:
        return json.loads(text)
    except (TypeError, ValueError):
        raise damaged(where, f"{what} is not valid JSON") from None


# -- checkpoint state as JSON (exact) ------------------------------------------------------

def _plain(value: Any) -> Any:
    """``value`` as JSON data, exactly: big ints stay ints, arrays and tuples are tagged."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        return {"__ndarray__": value.dtype.str, "shape": list(value.shape),
                "data": [_plain(v) for v in value.ravel().tolist()]}
    if isinstance(value, tuple):
        return {"__tuple__": [_plain(v) for v in value]}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise TypeError(f"checkpoint state keys must be strings: {list(value)[:5]}")
        if "__ndarray__" in value or "__tuple__" in value:
            raise TypeError("checkpoint state uses a reserved key (__ndarray__, __tuple__)")
        return {k: _plain(v) for k, v in value.items()}
    raise TypeError(f"checkpoint state holds a {type(value).__name__}, which has no exact JSON "
                    "form")


def _unplain(d: dict[str, Any]) -> Any:
    """The inverse of :func:`_plain` for one JSON object (numeric arrays only)."""
    if "__ndarray__" in d:
        dtype = np.dtype(d["__ndarray__"])
        if dtype.kind not in "biufc" or dtype.itemsize > 16:  # numbers only: no objects
            raise ValueError(f"an array of dtype {dtype} in a checkpoint")
        return np.array(d["data"], dtype=dtype).reshape(d["shape"])
    if "__tuple__" in d:
        return tuple(d["__tuple__"])
    return d


def dump_state(state: dict[str, Any]) -> str:
    """A checkpoint state (the generator state and counters) as JSON text, exactly."""
    return json.dumps(_plain(state), sort_keys=True)


def load_state(text: str) -> dict[str, Any]:
    """The inverse of :func:`dump_state` (plain data only: nothing is executed)."""
    return json.loads(text, object_hook=_unplain)


def state_problem(state: Any) -> str | None:
    """What is wrong with a decoded checkpoint state (None: a search can resume from it)."""
    if not isinstance(state, dict):
        return "is not a JSON object"
    for key in _COUNTERS:
        value = state.get(key)
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            return f"has no valid counter {key!r}"
    reasons, timings = state.get("invalid_reasons"), state.get("timings")
    if not isinstance(reasons, dict) or not all(
            isinstance(v, int) and not isinstance(v, bool) for v in reasons.values()):
        return "has no valid invalid_reasons"
    if not isinstance(timings, dict) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in timings.values()):
        return "has no valid timings"
    rng = state.get("rng")
    if not isinstance(rng, dict) or rng.get("bit_generator") not in BIT_GENERATORS:
        return f"names no known random generator (one of {', '.join(BIT_GENERATORS)})"
    try:
        getattr(np.random, rng["bit_generator"])().state = rng
    except (TypeError, ValueError, KeyError, OverflowError) as exc:
        return f"holds a random generator state that numpy refuses ({exc})"
    return None
