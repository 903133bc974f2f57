"""Glue to the parts of :mod:`decart_kin` that may not be installed yet (rods, DecARt-S, FAST).

Each accessor imports its module lazily and raises :class:`NotAvailable` with a
clear sentence when it is missing, so the API answers 503 and the scene shows a
"not available yet" note instead of failing.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any


class NotAvailable(RuntimeError):
    """A library feature the explorer uses is not part of this installation yet."""

    def __init__(self, feature: str, module: str):
        self.feature = feature
        self.module = module
        super().__init__(f"{feature} is not available yet: the module {module} is not installed in this build")


_FEATURES = {
    "rods": ("the ankle rod solver", "decart_kin.rods"),
    "serial": ("the DecARt-S serial twin", "decart_kin.serial"),
    "fast": ("the FAST swing metric", "decart_kin.fast"),
}


def _module(kind: str) -> ModuleType:
    feature, name = _FEATURES[kind]
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name and (exc.name == name or name.startswith(exc.name + ".")):
            raise NotAvailable(feature, name) from None
        raise


def available(kind: str) -> bool:
    """Whether ``kind`` ("rods", "serial" or "fast") can be used, and has the function the explorer calls."""
    attr = {"rods": "solve_rods", "serial": "serial_urdf_bytes", "fast": "fast_for_design"}[kind]
    try:
        return hasattr(_module(kind), attr)
    except (NotAvailable, ImportError):
        return False


def availability() -> dict[str, bool]:
    return {k: available(k) for k in _FEATURES}


def _attr(kind: str, attr: str) -> Any:
    mod = _module(kind)
    if not hasattr(mod, attr):
        feature, name = _FEATURES[kind]
        raise NotAvailable(feature, f"{name}.{attr}")
    return getattr(mod, attr)


def solve_rods(design, leg_length_angle: float, ankle_roll: float, ankle_pitch: float):
    """:func:`decart_kin.rods.solve_rods` (a ``RodState``)."""
    return _attr("rods", "solve_rods")(design, leg_length_angle, ankle_roll, ankle_pitch)


def serial_urdf_bytes(design) -> bytes:
    """:func:`decart_kin.serial.serial_urdf_bytes`: the DecARt-S URDF of ``design``."""
    return _attr("serial", "serial_urdf_bytes")(design)


def fast_for_design(design, *, serial: bool, params: dict | None, progress, cancel):
    """:func:`decart_kin.fast.fast_for_design` with optional parameter overrides (a ``FastResult``)."""
    fn = _attr("fast", "fast_for_design")
    kwargs: dict[str, Any] = {"serial": serial, "progress": progress, "cancel": cancel}
    if params:
        kwargs["params"] = fast_params(params)
    return fn(design, **kwargs)


def fast_params(params: dict):
    """``FastParams(**params)``; unknown or bad names raise InvalidInput naming the valid ones."""
    import dataclasses

    from decart_kin.errors import InvalidInput

    cls = _attr("fast", "FastParams")
    names = [f.name for f in dataclasses.fields(cls)] if dataclasses.is_dataclass(cls) else []
    unknown = [k for k in params if names and k not in names]
    if unknown:
        raise InvalidInput(f"params: unknown parameter(s) {', '.join(unknown)}; valid: {', '.join(names)}")
    try:
        return cls(**params)
    except TypeError as exc:
        raise InvalidInput(f"params: {exc}") from None


def jsonable(obj: Any) -> Any:
    """Plain JSON types from library results (numpy arrays and scalars become lists and floats)."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if v == v and abs(v) != float("inf") else None
    return obj
