"""FAST jobs for :mod:`app.jobs`: a design's FAST as a picklable job function, and its typed result.

A :class:`FastJob` carries the design as its fields (:func:`design_fields`: the server's design is
already validated, so the worker rebuilds it in well under a millisecond instead of re-reading and
re-validating a design file, a dead-centre scan over the joint ranges of ~15 ms, and checks that the
rebuilt design has the server's digest) and, for a warm start, the FAST of a nearby design (``hint_s``:
same result as a cold search, fewer trials). It measures the time it spends in the worker
(:attr:`FastJobResult.compute_s`).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from decart_kin.design import Design
from decart_kin.errors import InvalidInput
from decart_kin.fast import FastParams, FastResult

from ._types import Progress


@dataclass(frozen=True)
class FastJobResult:
    """What a FAST job returns: the typed result and the design it is for."""

    result: FastResult
    design_digest: str
    serial: bool
    compute_s: float = 0.0  #: time spent rebuilding the design, building the leg and searching, in the worker [s]

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of the API (``FastResult.to_dict()`` plus ``serial`` and ``design_digest``)."""
        out = self.result.to_dict()
        out.setdefault("serial", self.serial)
        out["design_digest"] = self.design_digest
        return out


def fast_params(params: Mapping[str, Any] | None) -> FastParams:
    """:meth:`FastParams.from_mapping` (the one parser, shared with the CLI): errors name key, value and range."""
    return FastParams.from_mapping(params)


DesignFields = tuple[tuple[str, Any], ...]


def design_fields(design: Design) -> DesignFields:
    """A validated design as picklable ``(field, value)`` pairs (its read-only mappings as dicts)."""
    return tuple((f.name, dict(v) if isinstance(v := getattr(design, f.name), MappingProxyType) else v)
                 for f in dataclasses.fields(design))


def design_from_fields(fields: DesignFields, digest: str) -> Design:
    """The design of :func:`design_fields`, checked against ``digest`` (InvalidInput if it differs)."""
    values: dict[str, Any] = {k: MappingProxyType(v) if isinstance(v, dict) else v for k, v in fields}
    design = Design(**values)
    if design.digest() != digest:
        raise InvalidInput("the job's design did not survive the trip to the worker (digest differs)")
    return design


@dataclass(frozen=True)
class FastJob:
    """A picklable FAST job on a design the server validated (see the module docstring)."""

    design: DesignFields
    design_digest: str
    serial: bool
    params: FastParams
    hint_s: float | None = None  #: warm start: the FAST [s] of a nearby design (same result as a cold search)

    def __call__(self, progress: Progress, cancel: threading.Event) -> FastJobResult:
        """Run :func:`decart_kin.fast.fast_for_design` (in the worker process)."""
        from decart_kin.fast import fast_for_design

        t0 = time.perf_counter()
        design = design_from_fields(self.design, self.design_digest)
        res = fast_for_design(design, serial=self.serial, params=self.params, progress=progress, cancel=cancel,
                              hint_s=self.hint_s)
        return FastJobResult(result=res, design_digest=self.design_digest, serial=self.serial,
                             compute_s=time.perf_counter() - t0)


def fast_job(design: Design, serial: bool, params: Mapping[str, Any] | FastParams | None = None,
             hint_s: float | None = None) -> FastJob:
    """A FAST job on ``design``; bad or too costly parameters are refused here (InvalidInput), not in the worker."""
    from decart_kin.fast._params import check_work

    fp = params if isinstance(params, FastParams) else fast_params(params)
    check_work(fp)
    return FastJob(design=design_fields(design), design_digest=design.digest(), serial=serial, params=fp,
                   hint_s=hint_s)


__all__ = ["DesignFields", "FastJob", "FastJobResult", "design_fields", "design_from_fields", "fast_job", "fast_params"]
