"""Model files FAST reads (URDF, MJCF): bounded, entity-free reading and the checks of a loaded model.

Every refusal is an :class:`~decart_kin.errors.InvalidModelFile` (an ``InvalidInput``: CLI exit
status 2, HTTP 422) whose message names the file, the link or joint, the problem and the valid choices.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InvalidModelFile
from ..model_prescan import prescan

#: Largest model file FAST reads [bytes] (the peer models are 19-60 kB).
MAX_MODEL_BYTES = 4_000_000


def read_model_file(path: str | Path) -> tuple[Path, bytes, str]:
    """(path, bytes, kind ``urdf``/``mjcf``) of a model file, refused when too big or by :func:`prescan`.

    The pre-scan (:mod:`decart_kin.model_prescan`) refuses DTDs, entities, MJCF includes and generators,
    oversize trees and chains, and non-finite numbers before urdfdom or MuJoCo reads the file.
    """
    p = Path(path)
    if not p.is_file():
        raise InvalidModelFile(f"model file {str(path)!r} does not exist")
    size = p.stat().st_size
    if size > MAX_MODEL_BYTES:
        raise InvalidModelFile(f"model file {p.name!r} is {size} bytes; at most {MAX_MODEL_BYTES} are read")
    data = p.read_bytes()
    root = _root_tag(data)
    if root is not None:  # an element: the pre-scan names what is wrong (a DTD, entities, a bound, another root)
        prescan(data, p.name)  # before any C++ reader sees the file
    if root not in ("mujoco", "robot"):
        raise InvalidModelFile(f"model file {p.name!r} has root element {root!r}; FAST reads URDF (<robot>) "
                               f"or MJCF (<mujoco>)")
    return p, data, "mjcf" if root == "mujoco" else "urdf"


def _root_tag(data: bytes) -> str | None:
    """Name of the first element of an XML document (skipping the declaration and comments), linear time."""
    i, n = 0, len(data)
    while i < n:
        j = data.find(b"<", i)
        if j < 0:
            return None
        if data.startswith(b"<?", j):
            i = data.find(b"?>", j)
        elif data.startswith(b"<!--", j):
            i = data.find(b"-->", j)
        else:
            k = j + 1
            while k < n and k - j < 64 and (data[k:k + 1].isalnum() or data[k:k + 1] in b"_-:."):
                k += 1
            return data[j + 1:k].decode("ascii", errors="replace")
        if i < 0:
            return None
        i += 2
    return None


def check_inertias(model, source: str) -> None:
    """Refuse negative or non-finite masses, non-finite centres of mass and inertias that are not PSD."""
    import pinocchio as pin

    for j in range(model.njoints):
        inert = model.inertias[j]
        mass = float(inert.mass)
        name = model.names[j]
        body = next((f.name for f in model.frames if f.parentJoint == j and f.type == pin.BODY), name)
        where = f"{source}: body {body!r} (joint {name!r})"
        if not math.isfinite(mass):
            raise InvalidModelFile(f"{where} has mass {mass!r}; a finite mass >= 0 kg is needed")
        if mass < 0:
            raise InvalidModelFile(f"{where} has mass {mass:g} kg; masses must be >= 0 kg")
        I = np.asarray(inert.inertia)
        c = np.asarray(inert.lever)
        if not (np.all(np.isfinite(I)) and np.all(np.isfinite(c))):
            raise InvalidModelFile(f"{where} has a non-finite inertia or centre of mass; finite values needed")
        if np.linalg.eigvalsh(0.5 * (I + I.T)).min() < -1e-9 * max(1.0, float(np.abs(I).max())):
            raise InvalidModelFile(f"{where} has an inertia tensor that is not positive semi-definite")


def check_mass_matrix(model, q: np.ndarray, names: tuple[str, ...], source: str) -> None:
    """Refuse a leg whose mass matrix at ``q`` is not positive definite (a joint that moves no mass)."""
    import pinocchio as pin

    d = model.createData()
    M = np.array(pin.crba(model, d, q, pin.Convention.WORLD))
    M = 0.5 * (M + M.T)
    if not np.all(np.isfinite(M)):
        raise InvalidModelFile(f"{source}: the mass matrix is not finite (check the inertias)")
    diag = np.diag(M)
    for i, n in enumerate(names):
        if diag[i] <= 1e-12:
            raise InvalidModelFile(f"{source}: joint {n!r} moves no mass or inertia (mass matrix entry "
                                   f"{diag[i]:.3g}); every leg joint must carry a body with mass > 0")
    if np.linalg.eigvalsh(M).min() <= 1e-12 * max(1.0, float(diag.max())):
        raise InvalidModelFile(f"{source}: the leg's mass matrix is singular (bodies without mass or inertia)")


def check_urdf_inertials(data: bytes, source: str) -> None:
    """Refuse a URDF ``<inertial>`` with a mass < 0, a mass 0 with an inertia, or non-numeric / non-finite values.

    urdfdom drops an inertia it cannot parse (NaN, inf) with a printed warning and loads zeros, so
    the file is checked here first. A link without ``<inertial>``, or with mass 0 and a zero inertia (how
    ``decart`` writes its frame links, as :mod:`decart_kin.urdf._safe` accepts), is a massless frame link.
    The file has no DTD or entities (:func:`read_model_file` refused them).
    """
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise InvalidModelFile(f"cannot parse URDF {source!r}: {exc}") from None
    for link in root.iter("link"):
        name = link.get("name", "?")
        for inertial in link.findall("inertial"):
            mass = inertial.find("mass")
            text = None if mass is None else mass.get("value")
            m = _number(text)
            if m is None or not math.isfinite(m):
                raise InvalidModelFile(f"{source}: link {name!r} has mass {text!r}; a finite number > 0 kg is needed")
            inertia = inertial.find("inertia")
            values = []
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                raw = None if inertia is None else inertia.get(key)
                v = _number(raw)
                if v is None or not math.isfinite(v):
                    raise InvalidModelFile(f"{source}: link {name!r} has inertia {key}={raw!r}; finite numbers "
                                           f"are needed")
                values.append(v)
            if m < 0 or (m == 0 and any(values)):
                raise InvalidModelFile(f"{source}: link {name!r} has mass {m:g} kg; a body's mass must be > 0 kg "
                                       f"(a massless frame link has no <inertial>, or mass 0 with a zero inertia)")


def check_mjcf_bodies(spec, source: str) -> None:
    """Refuse MJCF bodies, joints and joint actuators whose numbers cannot make a model; each names the element.

    Bodies with an explicit inertial: a finite mass > 0, a finite ``diaginertia`` >= 0, a finite
    ``fullinertia`` when one is given (MuJoCo marks an unset one with a NaN first entry, so the common
    ``diaginertia`` form is accepted), a finite centre of mass and a finite, nonzero orientation. Joints: a
    finite ``range`` (lower < upper when limited), finite stiffness, damping and armature. Joint
    actuators: a finite, nonzero gear (a zero gear transmits no torque) and finite control/force ranges.
    """
    import mujoco

    for b in spec.bodies:
        if not b.explicitinertial:
            continue
        where = f"{source}: body {b.name!r}"
        mass = float(b.mass)
        if not math.isfinite(mass) or mass <= 0:
            raise InvalidModelFile(f"{where} has mass {mass:g} kg; a body's mass must be a finite number > 0 kg")
        diag = np.asarray(b.inertia, float)
        full = np.asarray(b.fullinertia, float)
        if not np.all(np.isfinite(diag)) or np.any(diag < 0):
            raise InvalidModelFile(f"{where} has diaginertia {diag.tolist()}; finite values >= 0 kg·m² are needed")
        if not math.isnan(full[0]) and not np.all(np.isfinite(full)):
            raise InvalidModelFile(f"{where} has fullinertia {full.tolist()}; finite values are needed [kg·m²]")
        if not np.all(np.isfinite(np.asarray(b.ipos, float))):
            raise InvalidModelFile(f"{where} has a non-finite centre of mass (inertial pos); finite values [m]")
        quat = np.asarray(b.iquat, float)
        if not np.all(np.isfinite(quat)) or not np.any(quat):
            raise InvalidModelFile(f"{where} has inertial quat {quat.tolist()}; a finite, nonzero quaternion")
    for j in spec.joints:
        where = f"{source}: joint {j.name!r}"
        rng = np.asarray(j.range, float)
        if not np.all(np.isfinite(rng)):
            raise InvalidModelFile(f"{where} has range {rng.tolist()}; a finite range is needed")
        if j.limited == mujoco.mjtLimited.mjLIMITED_TRUE and not rng[0] < rng[1]:
            raise InvalidModelFile(f"{where} is limited with range {rng.tolist()}; lower < upper is needed")
        for attr in ("stiffness", "damping", "armature", "springref", "ref", "frictionloss"):
            v = np.asarray(getattr(j, attr), float)
            if not np.all(np.isfinite(v)):
                raise InvalidModelFile(f"{where} has {attr} {v.tolist()}; a finite number is needed")
    for a in spec.actuators:
        if a.trntype != mujoco.mjtTrn.mjTRN_JOINT:
            continue
        where = f"{source}: actuator {a.name or a.target!r} of joint {a.target!r}"
        gear = float(a.gear[0])
        if not math.isfinite(gear) or gear == 0:
            raise InvalidModelFile(f"{where} has gear {gear:g}; a finite, nonzero gear is needed (a zero gear "
                                   f"transmits no torque)")
        for attr in ("ctrlrange", "forcerange"):
            v = np.asarray(getattr(a, attr), float)
            if not np.all(np.isfinite(v)):
                raise InvalidModelFile(f"{where} has {attr} {v.tolist()}; a finite range is needed")


def _number(text: str | None) -> float | None:
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return None
