"""Download file names: the design's name and digest, so two downloads of different designs never share a name."""

from __future__ import annotations

from typing import Literal

from decart_kin.design import Design, dumps
from decart_kin.mjcf import mjcf_bytes
from decart_kin.models import design_urdf_bytes, serial_urdf_bytes

#: What can be downloaded: DecARt's URDF, DecARt-S's URDF, DecARt's or DecARt-S's MJCF, the design file, and the
#: walking biped of either (MJCF plant or floating-base URDF, :mod:`decart_kin.biped`).
FileKind = Literal[
    "urdf", "serial", "mjcf", "serial_mjcf", "design",
    "biped_mjcf", "serial_biped_mjcf", "biped_urdf", "serial_biped_urdf",
]
_BIPED_KINDS = {"biped_mjcf": ("decart", "mjcf"), "serial_biped_mjcf": ("serial", "mjcf"),
                "biped_urdf": ("decart", "urdf"), "serial_biped_urdf": ("serial", "urdf")}


def safe_stem(name: str) -> str:
    """``name`` with anything but letters, digits, ``-``, ``_`` and ``.`` replaced by ``_`` (at most 64 characters)."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)[:64] or "design"


def file_name(design: Design, kind: FileKind) -> str:
    """E.g. ``decart_default_3f2a9c1e.urdf``, ``…_s_3f2a9c1e.urdf`` (DecARt-S), ``….xml`` (MJCF), ``….toml``."""
    stem, tag = safe_stem(design.name), design.digest()[:8]
    return {"urdf": f"{stem}_{tag}.urdf", "serial": f"{stem}_s_{tag}.urdf", "mjcf": f"{stem}_{tag}.xml",
            "serial_mjcf": f"{stem}_s_{tag}.xml", "design": f"{stem}_{tag}.toml",
            "biped_mjcf": f"{stem}_biped_{tag}.xml", "serial_biped_mjcf": f"{stem}_s_biped_{tag}.xml",
            "biped_urdf": f"{stem}_biped_{tag}.urdf", "serial_biped_urdf": f"{stem}_s_biped_{tag}.urdf"}[kind]


def model_file(design: Design, kind: FileKind) -> tuple[str, bytes]:
    """(file name, bytes) of ``design`` as ``kind``: what the Export tab and ``GET /api/model`` send."""
    if kind == "urdf":
        data = design_urdf_bytes(design)
    elif kind == "serial":
        data = serial_urdf_bytes(design)
    elif kind == "mjcf":
        data = mjcf_bytes(design, "decart")
    elif kind == "serial_mjcf":
        data = mjcf_bytes(design, "serial")
    elif kind == "design":
        data = dumps(design).encode()
    elif kind in _BIPED_KINDS:
        from decart_kin.biped import biped_mjcf_bytes, biped_urdf_bytes

        variant, fmt = _BIPED_KINDS[kind]
        data = biped_mjcf_bytes(design, variant) if fmt == "mjcf" else biped_urdf_bytes(design, variant)
    else:
        raise ValueError(f"file kind {kind!r} is not one of urdf, serial, mjcf, serial_mjcf, design, "
                         f"{', '.join(_BIPED_KINDS)}")
    return file_name(design, kind), data
