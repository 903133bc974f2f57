"""``GET/PUT /api/design``: the server's current design (validated; a failed PUT keeps the previous one)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field, model_validator

from decart_kin.design import FIELDS, MAX_DESIGN_BYTES, Design, dumps
from decart_kin.design.check import check_design, loads_checked

from ..files import file_name
from .deps import State
from .errors import BadInput
from .types import StrictFinite

router = APIRouter(tags=["design"])


class FieldInfo(BaseModel):
    """One design parameter: its flat key, unit, valid range and meaning."""
    key: str
    unit: str
    lower: float
    upper: float
    doc: str


class DesignOut(BaseModel):
    """The current design: name, digest, every flat key's value and the TOML text."""
    name: str
    digest: str
    values: dict[str, float] = Field(description="every flat key with its value (SI units)")
    fields: list[FieldInfo] = Field(description="every key with its unit and valid range")
    toml: str = Field(description="the design file")


def _exactly_one(schema: dict[str, Any]) -> None:
    """The schema states what :meth:`DesignUpdate._one_of` checks: ``values`` or ``toml``, the other absent or null."""
    schema["oneOf"] = [
        {"required": ["values"], "properties": {"values": {"type": "object"}, "toml": {"type": "null"}}},
        {"required": ["toml"], "properties": {"toml": {"type": "string"}, "values": {"type": "null"}}},
    ]


#: The flat design keys a client may change, each with its valid range (the schema of ``values``).
_VALUE_KEYS: dict[str, Any] = {f.key: {"type": "number", "minimum": f.lower, "maximum": f.upper, "description": f.unit}
               for f in FIELDS}


class DesignUpdate(BaseModel):
    """Either some flat keys to change, or a whole design file (TOML text); not both."""

    model_config = ConfigDict(extra="forbid", json_schema_extra=_exactly_one)

    values: dict[str, StrictFinite] | None = Field(
        None, examples=[{"thigh_length": 0.3}],
        description="flat design keys to change, each within its range (the changed design is then checked as a "
                    "whole: rods that lock or collide are refused)",
        json_schema_extra={"anyOf": [{"type": "object", "properties": _VALUE_KEYS, "additionalProperties": False},
                                     {"type": "null"}]})
    toml: str | None = Field(None, max_length=MAX_DESIGN_BYTES, description="a complete design file (TOML)")

    @model_validator(mode="after")
    def _one_of(self) -> DesignUpdate:
        if (self.values is None) == (self.toml is None):
            raise ValueError("give exactly one of 'values' (flat keys to change) or 'toml' (a design file)")
        return self


def design_out(design: Design) -> DesignOut:
    """The API view of a design."""
    return DesignOut(
        name=design.name,
        digest=design.digest(),
        values=design.values(),
        fields=[FieldInfo(key=f.key, unit=f.unit, lower=f.lower, upper=f.upper, doc=f.doc) for f in FIELDS],
        toml=dumps(design),
    )


def posted_design(base: Design, update: DesignUpdate) -> Design:
    """The design an update describes, validated (not stored)."""
    if update.toml is not None:
        if len(update.toml.encode("utf-8", "surrogatepass")) > MAX_DESIGN_BYTES:
            raise BadInput("toml", f"the design file is larger than {MAX_DESIGN_BYTES} bytes", status_code=413,
                           limit=MAX_DESIGN_BYTES)
        return loads_checked(update.toml, source="posted design")
    new = base.with_values(update.values or {})
    check_design(new, source="posted design")
    return new


@router.get("/design", response_model=DesignOut)
def get_design(state: State) -> DesignOut:
    """The current design: values, valid ranges and the design file text."""
    return design_out(state.design)


@router.put("/design", response_model=DesignOut)
def put_design(update: DesignUpdate, state: State) -> DesignOut:
    """Change the current design. 422 listing every bad field with its valid range; the old design stays."""
    if update.toml is not None:
        if len(update.toml.encode("utf-8", "surrogatepass")) > MAX_DESIGN_BYTES:
            raise BadInput("toml", f"the design file is larger than {MAX_DESIGN_BYTES} bytes", status_code=413,
                           limit=MAX_DESIGN_BYTES)
        return design_out(state.replace_from_text(update.toml))
    return design_out(state.update_values(update.values or {}))


@router.post("/design/reset", response_model=DesignOut)
def reset_design(state: State) -> DesignOut:
    """Go back to the shipped default design."""
    return design_out(state.reset())


@router.get("/design/file", response_class=Response, responses={200: {"content": {"application/toml": {}}}})
def design_file(state: State) -> Response:
    """The current design as a design file (TOML), for ``decart --design FILE``."""
    d = state.design
    return Response(
        dumps(d),
        media_type="application/toml",
        headers={"Content-Disposition": f'attachment; filename="{file_name(d, "design")}"'},
    )
