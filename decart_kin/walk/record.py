"""``decart walk --record FILE``: a walking run's trajectory in an ``.npz`` file, written and read back.

The file is a plain NumPy ``.npz`` (compressed; read with ``allow_pickle=False``, so opening one runs
no code). It holds the trajectory arrays the simulation keeps with ``record=True``
(``WalkResult.extra["record"]``: time, plant qpos, torso position, CoM, ALIP state, footsteps, ...)
and one JSON document, ``meta``: the format version, the robot, the seed, the plant's timestep, the
control rate, the configuration (speed, duration, pushes, terrain), the design (its TOML text and
digest, for DecARt and DecARt-S) and the run's result (the ``--json`` object). A reader needs nothing
else to replay or plot the run (examples/walk_figures.py).
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from ..errors import InvalidInput
from .config import WalkConfig, WalkResult

#: The file format's version (``meta["format"]``).
FORMAT: Final = "decart-walk-record/1"
#: Largest record file read back [bytes] (a 120 s run at 1 kHz of a 40-coordinate plant is ~40 MB raw).
MAX_READ_BYTES: Final = 512 * 1024**2
#: Most arrays a record file may hold.
MAX_ARRAYS: Final = 256


@dataclass(frozen=True)
class Record:
    """A recorded walking run: its metadata and its trajectory arrays.

    Attributes:
        meta: format, robot, seed, timestep_s, control_hz, config, design (TOML or None), design_digest, result.
        arrays: name -> array (``t`` [s] first; see the simulation for the rest).
    """

    meta: dict[str, Any]
    arrays: dict[str, np.ndarray]

    @property
    def seed(self) -> int:
        """The run's seed."""
        return int(self.meta["seed"])

    @property
    def timestep_s(self) -> float:
        """The plant's timestep [s]."""
        return float(self.meta["timestep_s"])

    @property
    def robot(self) -> str:
        """The robot that walked (``decart``, ``decart_s``, ``g1``)."""
        return str(self.meta["robot"])


def config_json(config: WalkConfig) -> dict[str, Any]:
    """The configuration as JSON (pushes as objects, the terrain as ``flat`` or ``rough:H``)."""
    return {"speed_mps": config.speed_mps, "duration_s": config.duration_s, "seed": config.seed,
            "pushes": [asdict(p) for p in config.pushes], "terrain": str(config.terrain)}


def write_record(path: str | Path, result: WalkResult, config: WalkConfig, robot: str,
                 design_toml: str | None = None, design_digest: str | None = None) -> Path:
    """Write ``result.extra["record"]`` and the run's metadata to ``path`` (``.npz``); returns the path.

    Raises:
        InvalidInput: the result holds no record (simulate without ``record=True``), or an array name is
            not a plain identifier.
    """
    arrays = result.extra.get("record")
    if not isinstance(arrays, Mapping) or not arrays:
        raise InvalidInput("the run kept no trajectory (simulate(..., record=True) fills result.extra['record'])")
    out: dict[str, np.ndarray] = {}
    for name, value in arrays.items():
        if not str(name).isidentifier() or name == "meta":
            raise InvalidInput(f"record array name {name!r}: expected a Python identifier other than 'meta'")
        a = np.asarray(value)
        if a.dtype == object:
            raise InvalidInput(f"record array {name!r} holds Python objects; expected numbers")
        out[str(name)] = a
    meta = {"format": FORMAT, "robot": robot, "seed": config.seed, "timestep_s": result.timestep_s,
            "control_hz": result.control_hz, "config": config_json(config), "design": design_toml,
            "design_digest": design_digest, "result": result.to_json()}
    text = json.dumps(meta, sort_keys=True, allow_nan=False)
    path = Path(path)
    if path.suffix != ".npz":
        raise InvalidInput(f"record file {str(path)!r}: expected a name ending in .npz")
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as f:
        out["meta"] = np.frombuffer(text.encode(), dtype=np.uint8)
        np.savez_compressed(f, **out)  # type: ignore[arg-type]
    return path


def read_record(path: str | Path) -> Record:
    """Read a file of :func:`write_record` back (no pickles; bounded in size and number of arrays).

    Raises:
        InvalidInput: not a readable record file (names the file and what is wrong).
    """
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InvalidInput(f"record file {str(path)!r}: cannot read it ({exc.strerror})") from None
    if size > MAX_READ_BYTES:
        raise InvalidInput(f"record file {str(path)!r}: {size} bytes; at most {MAX_READ_BYTES} are read")
    try:
        with np.load(path, allow_pickle=False) as z:
            names = list(z.files)
            if len(names) > MAX_ARRAYS or "meta" not in names:
                raise InvalidInput(f"record file {str(path)!r}: not a walk record (needs 'meta', at most "
                                   f"{MAX_ARRAYS} arrays; has {len(names)})")
            meta = json.loads(bytes(z["meta"]).decode())
            arrays = {n: z[n] for n in names if n != "meta"}
    except (OSError, ValueError, zipfile.BadZipFile, UnicodeDecodeError) as exc:
        raise InvalidInput(f"record file {str(path)!r}: not a readable .npz walk record ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else None
        raise InvalidInput(f"record file {str(path)!r}: format {got!r}; expected {FORMAT!r}")
    return Record(meta=meta, arrays=arrays)


__all__ = ["FORMAT", "Record", "config_json", "read_record", "write_record"]
