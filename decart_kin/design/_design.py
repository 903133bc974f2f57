"""The parametric DecARt leg: a frozen, validated design built from its plain (TOML) structure.

The parameters, their units and ranges are the schema's
(:mod:`decart_kin.design._schema`); the TOML text is read and written by
:mod:`decart_kin.design._toml`. Loading collects every problem of a file and
raises one :class:`~decart_kin.errors.InvalidDesign` that names them all.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from ..conventions import ACTUATED_JOINTS, MOTORS
from ..errors import InvalidDesign
from ..paths import DEFAULT_DESIGN_PATH
from ..rods import RodGeometry, RodLinkage
from ..rods import _dimensions as rods_geometry
from ._schema import FIELD_MAP, FIELDS, FieldSpec, Geometry, JointRange, Masses, Motor
from ._toml import KNOWN_SECTIONS, format_toml, parse_toml

__all__ = [
    "DEFAULT_DESIGN_PATH",
    "FIELDS",
    "FIELD_MAP",
    "Design",
    "FieldSpec",
    "Geometry",
    "JointRange",
    "Masses",
    "Motor",
    "default_design",
    "dumps",
    "from_dict",
    "load",
    "loads",
    "to_dict",
]


@dataclass(frozen=True)
class Design:
    """A complete, validated DecARt leg design (SI units)."""

    name: str
    geometry: Geometry
    masses: Masses
    joints: Mapping[str, JointRange]
    motors: Mapping[str, Motor]
    #: Sections this module does not interpret, kept verbatim.
    extra: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    #: The ankle rod linkage (``[rods]``, see :mod:`decart_kin.rods`); None when the file has no such section.
    rods: RodGeometry | None = None

    # -- the paper's names -------------------------------------------------
    @property
    def l1(self) -> float:
        """Hip link length [m]."""
        return self.geometry.hip_link_length

    @property
    def l2(self) -> float:
        """Thigh (= shin) length [m]."""
        return self.geometry.thigh_length

    @property
    def l3(self) -> float:
        """Knee link length [m]."""
        return self.geometry.knee_link_length

    @property
    def l4(self) -> float:
        """Ankle height, ankle axes to sole [m]."""
        return self.geometry.ankle_height

    def leg_length(self, leg_length_angle: float) -> float:
        """Hip-pitch axis to ankle distance [m] at leg-length joint angle [rad]: l1 + l3 + 2 l2 cos(j3)."""
        return self.l1 + self.l3 + 2.0 * self.l2 * math.cos(leg_length_angle)

    @property
    def ankle_reach_m(self) -> tuple[float, float]:
        """(shortest, longest) hip-pitch-axis-to-ankle distance [m] over the leg-length range."""
        r = self.joints["leg_length"]
        lengths = (self.leg_length(r.lower), self.leg_length(r.upper))
        return (min(lengths), max(lengths))

    @property
    def linkage(self) -> RodLinkage | None:
        """The ankle rod linkage of this design (:mod:`decart_kin.rods`); None without a ``[rods]`` section."""
        if self.rods is None:
            return None
        j = self.joints
        return RodLinkage(
            geometry=self.rods,
            hip_link_length=self.l1,
            thigh_length=self.l2,
            knee_link_length=self.l3,
            leg_length_range=(j["leg_length"].lower, j["leg_length"].upper),
            ankle_roll_range=(j["ankle_roll"].lower, j["ankle_roll"].upper),
            ankle_pitch_range=(j["ankle_pitch"].lower, j["ankle_pitch"].upper),
            motor_effort=(self.motors["ankle_motor_a"].effort, self.motors["ankle_motor_b"].effort),
        )

    @property
    def link_masses(self) -> Masses:
        """Link masses [kg] with every motor's ``mass`` added to the link it sits on (what the URDF gets)."""
        from ..actuators import MOTOR_LINKS

        extra: dict[str, float] = {}
        for m, motor in self.motors.items():
            if motor.mass:
                key = f"{MOTOR_LINKS[m]}_mass"
                extra[key] = extra.get(key, 0.0) + motor.mass
        if not extra:
            return self.masses
        return dataclasses.replace(self.masses, **{k: getattr(self.masses, k) + v for k, v in extra.items()})

    @property
    def leg_mass_kg(self) -> float:
        """Total mass of the leg [kg]: every link, motors included."""
        m = self.link_masses
        return float(sum(getattr(m, f.name) for f in dataclasses.fields(m)))

    # -- flat key access ----------------------------------------------------
    def get(self, key: str) -> float:
        """Value of a flat key (see :data:`FIELDS`)."""
        if key not in FIELD_MAP:
            raise InvalidDesign([f"{key}: unknown key; valid keys: {', '.join(FIELD_MAP)}"])
        if "." not in key:
            section = self.geometry if hasattr(self.geometry, key) else self.masses
            return float(getattr(section, key))
        owner, attr = key.split(".", 1)
        if owner == rods_geometry.SECTION:
            if self.rods is None:
                raise InvalidDesign([f"{key}: this design has no [rods] section"])
            return float(getattr(self.rods, attr))
        table = self.joints if owner in self.joints else self.motors
        return float(getattr(table[owner], attr))

    def values(self) -> dict[str, float]:
        """Every flat key with its value."""
        return {f.key: self.get(f.key) for f in FIELDS if self.rods is not None or not f.key.startswith("rods.")}

    def with_values(self, changes: Mapping[str, float]) -> Design:
        """A new, validated design with some flat keys changed; raises InvalidDesign naming every bad one."""
        problems = [
            f"{k}: unknown key; run `decart export --list` for the valid keys" for k in changes if k not in FIELD_MAP
        ]
        if problems:
            raise InvalidDesign(problems, source="changes")
        data = to_dict(self)
        edited: dict[str, dict[str, Any]] = {}  # motors whose figures changed: their source no longer says them
        for key, value in changes.items():
            if "." not in key:
                section = "geometry" if key in data["geometry"] else "masses"
                data[section][key] = value
            else:
                owner, attr = key.split(".", 1)
                if owner == rods_geometry.SECTION:
                    if "rods" not in data:
                        raise InvalidDesign([f"{key}: this design has no [rods] section"], source="changes")
                    data["rods"][attr] = value
                    continue
                section = "joints" if owner in data["joints"] else "motors"
                data[section][owner][attr] = value
                if section == "motors" and attr in _MOTOR_FIGURES and value != getattr(self.motors[owner], attr):
                    edited.setdefault(owner, {})[attr] = value
        for owner in edited:
            _note_edit(data["motors"][owner], self.motors[owner])
        return from_dict(data, source="changes")

    def digest(self) -> str:
        """A short stable hash of the design's content (for caches and file names)."""
        cached = self.__dict__.get("_digest")
        if cached is None:
            cached = hashlib.sha256(dumps(self).encode()).hexdigest()[:16]
            object.__setattr__(self, "_digest", cached)
        return cached

    def __hash__(self) -> int:
        """The hash of the design's content (designs are cache keys)."""
        return hash(self.digest())


_MOTOR_FIGURES = {"effort": "N·m", "velocity": "rad/s", "mass": "kg"}


def _note_edit(table: dict[str, Any], before: Motor) -> None:
    """A motor table whose figures were changed by hand: its ``source`` says so, and no stale figure.

    The note it had described the figures before (e.g. "Unitree G1 hip pitch: 88 N·m, 32 rad/s"); it now
    gives the figures the design has and names where they started from (the note up to its first colon).
    A catalogue actuator is dropped: its figures are no longer the motor's.
    """
    figures = ", ".join(f"{k} {float(table[k]):g} {unit}" for k, unit in _MOTOR_FIGURES.items()
                        if k in table and not (k == "mass" and float(table[k]) == 0.0))
    origin = (before.actuator or before.source.split(":", 1)[0]).strip()
    table["source"] = f"edited: {figures}" + (f" (started from {origin})" if origin else "")
    table.pop("actuator", None)


# ---------------------------------------------------------------------------
# loading and validation


def _digits(value: int) -> int:
    """How many decimal digits an integer has, without converting it to text (which is capped at 4300 digits)."""
    return max(1, math.floor(math.log10(abs(value))) + 1) if value else 1


def _number(problems: list[str], key: str, value: Any) -> float | None:
    spec = FIELD_MAP[key]
    rng = f"valid range [{spec.lower:g}, {spec.upper:g}] {spec.unit}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        problems.append(f"{key}: {value!r} is not a number; {rng}")
        return None
    try:
        v = float(value)
    except OverflowError:  # an integer like 10**400 (TOML and JSON integers are unbounded)
        problems.append(f"{key}: an integer of {_digits(int(value))} digits is out of range; {rng}")
        return None
    if not math.isfinite(v) or not (spec.lower <= v <= spec.upper):
        problems.append(f"{key}: {v!r} is out of range; {rng}")
        return None
    return v


def _motor(problems: list[str], m: str, t: Mapping[str, Any]) -> Motor | None:
    """One ``[motors.M]`` table: free numbers, or ``actuator = "name"`` from the catalogue.

    With an actuator its figures are taken (figures also given must agree); ``mass`` [kg] defaults to
    the catalogue's, else 0.
    """
    from ..actuators import load_catalogue
    from ..errors import InvalidInput

    for k in t:
        if k not in ("effort", "velocity", "source", "mass", "actuator"):
            problems.append(f"{m}.{k}: unknown field; valid fields: effort, velocity, source, mass, actuator")
    name = t.get("actuator", "")
    src = t.get("source", "")
    if not isinstance(name, str) or not isinstance(src, str):
        problems.append(f"{m}.actuator and {m}.source: must be strings")
        return None
    given = {k: t[k] for k in ("effort", "velocity", "mass") if k in t}
    if name:
        try:
            a = load_catalogue()[name]
        except InvalidInput as exc:
            problems.append(f"{m}.actuator: {exc}")
            return None
        figures = {"effort": a.torque_nm, "velocity": a.speed_radps, "mass": a.mass_kg}
        for k, v in given.items():
            if figures[k] is not None and v != figures[k]:
                problems.append(f"{m}.{k}: {v!r} differs from actuator {name!r}'s {figures[k]!r}; "
                                f"remove {m}.{k} or the actuator")
        if figures["mass"] is None and "mass" not in given:
            problems.append(f"{m}.mass: the mass of actuator {name!r} is not public; give {m}.mass [kg] "
                            "(0 = counted in the link masses)")
        given = {**{k: v for k, v in figures.items() if v is not None}, **given}
        src = src or f"catalogue actuator {a.name}: {a.label} (figures and sources: decart_kin/data/actuators.toml)"
    elif "effort" not in given or "velocity" not in given:
        problems.append(f"{m}: [motors.{m}] needs effort [N·m] and velocity [rad/s], or actuator = NAME "
                        "from the catalogue (`decart study --list-actuators`)")
        return None
    eff = _number(problems, f"{m}.effort", given.get("effort"))
    vel = _number(problems, f"{m}.velocity", given.get("velocity"))
    mass = _number(problems, f"{m}.mass", given.get("mass", 0.0))
    if eff is None or vel is None or mass is None:
        return None
    return Motor(eff, vel, src, mass, name)


def from_dict(data: Mapping[str, Any], source: str = "design") -> Design:
    """Build a validated :class:`Design` from the TOML structure; collects every problem."""
    problems: list[str] = []
    if not isinstance(data, Mapping):
        raise InvalidDesign(["<root>: expected a table"], source)
    name = data.get("name", "decart_leg")
    if not isinstance(name, str) or not name:
        problems.append(f"name: {name!r} must be a non-empty string")
        name = "decart_leg"

    def section(sec: str) -> Mapping[str, Any]:
        value = data.get(sec, {})
        if not isinstance(value, Mapping):
            problems.append(f"{sec}: expected a table, got {type(value).__name__}")
            return {}
        return value

    def flat(cls: type, sec: str) -> dict[str, Any]:  # a None value comes with a problem
        table = section(sec)
        names = [f.name for f in dataclasses.fields(cls)]
        for k in table:
            if k not in names:
                problems.append(f"{sec}.{k}: unknown field; valid fields: {', '.join(names)}")
        out: dict[str, Any] = {}
        for n in names:
            if n not in table:
                problems.append(f"{n}: missing from [{sec}]")
                continue
            out[n] = _number(problems, n, table[n])
        return out

    geo = flat(Geometry, "geometry")
    mas = flat(Masses, "masses")

    joints_t = section("joints")
    joints: dict[str, JointRange] = {}
    for k in joints_t:
        if k not in ACTUATED_JOINTS:
            problems.append(f"joints.{k}: unknown joint; valid joints: {', '.join(ACTUATED_JOINTS)}")
    for j in ACTUATED_JOINTS:
        t = joints_t.get(j)
        if not isinstance(t, Mapping):
            problems.append(f"{j}: missing [joints.{j}] table with lower and upper [rad]")
            continue
        lo = _number(problems, f"{j}.lower", t.get("lower"))
        hi = _number(problems, f"{j}.upper", t.get("upper"))
        if lo is not None and hi is not None:
            if lo >= hi:
                problems.append(f"{j}.lower: {lo!r} must be below {j}.upper = {hi!r}")
            joints[j] = JointRange(lo, hi)

    motors_t = section("motors")
    motors: dict[str, Motor] = {}
    for k in motors_t:
        if k not in MOTORS:
            problems.append(f"motors.{k}: unknown motor; valid motors: {', '.join(MOTORS)}")
    for m in MOTORS:
        t = motors_t.get(m)
        if not isinstance(t, Mapping):
            problems.append(f"{m}: missing [motors.{m}] table with effort [N·m] and velocity [rad/s]")
            continue
        motor = _motor(problems, m, t)
        if motor is not None:
            motors[m] = motor

    if not problems:
        # Cross-field checks: the leg must keep a positive length over the leg-length range.
        lo = joints["leg_length"].lower
        shortest = geo["hip_link_length"] + geo["knee_link_length"] + 2 * geo["thigh_length"] * math.cos(lo)
        if shortest <= 0.05:
            problems.append(
                f"leg_length.lower: {lo!r} folds the leg to {shortest:.3f} m between hip and ankle; "
                "it must stay above 0.05 m (raise leg_length.lower or lengthen hip_link_length/knee_link_length)"
            )
    rods = None
    if rods_geometry.SECTION in data:
        rods = rods_geometry.parse(data[rods_geometry.SECTION], problems)
    if problems:
        raise InvalidDesign(problems, source)
    extra = {k: v for k, v in data.items() if k not in KNOWN_SECTIONS}
    design = Design(
        name=name,
        geometry=Geometry(**geo),
        masses=Masses(**mas),
        joints=MappingProxyType(joints),
        motors=MappingProxyType(motors),
        extra=MappingProxyType(extra),
        rods=rods,
    )
    if design.linkage is not None:
        # Loop closure and dead centres over the joint ranges.
        problems = design.linkage.check()
        if problems:
            raise InvalidDesign(problems, source)
    return design


def loads(text: str, source: str = "design") -> Design:
    """Parse a design from TOML text."""
    return from_dict(parse_toml(text, source), source)


def load(path: str | Path | None = None) -> Design:
    """Load and validate a design file (default: the shipped ``decart.toml``)."""
    p = Path(path) if path is not None else DEFAULT_DESIGN_PATH
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InvalidDesign([f"<file>: cannot read {str(p)!r}: {exc.strerror}"], str(p)) from None
    return loads(text, source=str(p))


_DEFAULT: Design | None = None


def default_design() -> Design:
    """The shipped default design (loaded once)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load()
    return _DEFAULT


def to_dict(design: Design) -> dict[str, Any]:
    """The TOML structure of a design (plain dicts, JSON-serialisable)."""
    out: dict[str, Any] = {"schema": 1, "name": design.name}
    out["geometry"] = dataclasses.asdict(design.geometry)
    out["masses"] = dataclasses.asdict(design.masses)
    out["joints"] = {j: dataclasses.asdict(r) for j, r in design.joints.items()}
    # mass and actuator only when set, so that designs without them keep their text (and digest).
    out["motors"] = {m: {k: x for k, x in dataclasses.asdict(v).items()
                         if not ((k == "mass" and x == 0.0) or (k == "actuator" and x == ""))}
                     for m, v in design.motors.items()}
    if design.rods is not None:
        out[rods_geometry.SECTION] = dataclasses.asdict(design.rods)
    for k, v in design.extra.items():
        out[k] = _plain(v)
    return out


def _plain(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def dumps(design: Design) -> str:
    """Write a design as TOML text with units; ``loads(dumps(d)) == d``."""
    return format_toml(to_dict(design))
