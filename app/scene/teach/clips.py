"""The lesson's animations as sampled joint trajectories, with the series of their small charts (no viser).

A :class:`ClipData` holds sample times and, per sample, DecARt's six actuated joints
and/or DecARt-S's six joints [rad]; a frame at time t takes the sample at or before t
(``index_at``), so a frame always shows exactly one sample's pose and every overlay is
drawn from that same pose. The chart series are computed from the same samples
(forward kinematics, central differences, the rod solver), never typed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from decart_kin.design import Design
from decart_kin.kinematics import forward_kinematics
from decart_kin.poses import named_poses
from decart_kin.sole import standing_pose

from .steps import Clip

SWING_S = 1.5  #: the twin swing's duration [s] (slow enough to follow; FAST's is ~0.2 s)
SAMPLES = 91


@dataclass(frozen=True)
class Series:
    """One chart line: label, unit and values (one per sample)."""

    label: str
    values: np.ndarray


@dataclass(frozen=True)
class ClipData:
    """A sampled animation.

    Attributes:
        name: the clip's kind.
        t_s: (n,) sample times [s], increasing from 0.
        q_decart: (n, 6) DecARt joints [rad] (ACTUATED_JOINTS order), or None when DecARt does not move.
        q_serial: (n, 6) DecARt-S joints [rad] (SERIAL_ACTUATED_JOINTS order), or None.
        chart_title: the chart's title (with units).
        series: the chart's lines over ``t_s``.
        notes: (n,) a short caption per sample ('' when none), e.g. the named pose passed.
    """

    name: Clip
    t_s: np.ndarray
    q_decart: np.ndarray | None
    q_serial: np.ndarray | None
    chart_title: str = ""
    series: tuple[Series, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def duration_s(self) -> float:
        """The clip's length [s]."""
        return float(self.t_s[-1])

    def index_at(self, t_s: float) -> int:
        """The sample shown at time ``t_s`` [s] (the last one at or before it, clamped to the clip)."""
        k = int(np.searchsorted(self.t_s, t_s, side="right")) - 1
        return min(max(k, 0), len(self.t_s) - 1)


def _stand(design: Design) -> np.ndarray:
    """The explorer's standing pose (:func:`~app.scene.target.standing_pose`)."""
    return np.array(standing_pose(design)[1])


def _twin(design: Design, duration_s: float = SWING_S):
    from decart_kin.twin_swing import twin_swing

    return twin_swing(design, duration_s=duration_s, samples=SAMPLES)


def serial_swing(design: Design) -> ClipData:
    """DecARt-S alone on the swing; chart: its leg-pitch and knee speeds."""
    tw = _twin(design)
    js = list(tw.joints_serial)
    return ClipData(
        name="serial_swing", t_s=tw.t_s, q_decart=None, q_serial=tw.q_serial,
        chart_title="DecARt-S motor speed [rad/s] vs time [s]",
        series=(Series("hip pitch motor", tw.qd_serial[:, js.index("leg_pitch")]),
                Series("knee (leg-length motor)", tw.qd_serial[:, js.index("knee")])),
    )


def axis_tour(design: Design) -> ClipData:
    """DecARt through pitch and length together (a Lissajous in joint space) to show the axis follow."""
    q0 = _stand(design)
    t = np.linspace(0.0, 6.0, 181)
    r = design.joints["leg_length"]
    q = np.repeat(q0[None], len(t), 0)
    q[:, 2] = 0.45 * np.sin(2 * math.pi * t / 6.0)
    mid, amp = 0.5 * (r.lower + r.upper), 0.45 * (r.upper - r.lower)
    q[:, 3] = mid + amp * np.sin(4 * math.pi * t / 6.0)
    q[:, 5] = np.clip(q[:, 3] - q[:, 2], design.joints["ankle_pitch"].lower, design.joints["ankle_pitch"].upper)
    fk = forward_kinematics(design, q)
    ankle = fk.ankle_m  # in the hip frame: its direction from the hip is the leg axis' (x forward, z up)
    return ClipData(
        name="axis_tour", t_s=t, q_decart=q, q_serial=None,
        chart_title=("leg pitch and the ankle's direction from the hip [deg] vs time [s]: one line, the "
                     "ankle stays on the leg axis"),
        series=(Series("leg pitch (motor) [deg]", np.degrees(q[:, 2])),
                Series("ankle direction from the hip [deg]", np.degrees(np.arctan2(-ankle[:, 0], -ankle[:, 2])))),
    )


def length_only(design: Design) -> ClipData:
    """Only the leg-length joint moves, stretched to compacted and back; chart: ankle forward position and length."""
    q0 = _stand(design)
    r = design.joints["leg_length"]
    t = np.linspace(0.0, 6.0, 181)
    lo, hi = r.lower + 0.02, r.upper
    q = np.repeat(q0[None], len(t), 0)
    q[:, 3] = lo + (hi - lo) * 0.5 * (1 + np.cos(2 * math.pi * t / 6.0))
    fk = forward_kinematics(design, q)
    return ClipData(
        name="length_only", t_s=t, q_decart=q, q_serial=None,
        chart_title="ankle: forward x [mm] and distance from the hip [cm] vs time [s]",
        series=(Series("ankle x (forward) [mm]", 1000 * fk.ankle_m[:, 0]),
                Series("hip-to-ankle distance [cm]", 100 * np.linalg.norm(fk.ankle_m, axis=-1))),
    )


def pitch_only(design: Design) -> ClipData:
    """Only the leg-pitch joint moves; chart: the pitch angle and the hip-to-ankle distance (constant)."""
    q0 = _stand(design)
    r = design.joints["leg_pitch"]
    amp = min(0.5, r.upper - q0[2], q0[2] - r.lower)
    t = np.linspace(0.0, 6.0, 181)
    q = np.repeat(q0[None], len(t), 0)
    q[:, 2] = q0[2] + amp * np.sin(2 * math.pi * t / 3.0)
    fk = forward_kinematics(design, q)
    return ClipData(
        name="pitch_only", t_s=t, q_decart=q, q_serial=None,
        chart_title="leg pitch [deg] and hip-to-ankle distance [cm] vs time [s]",
        series=(Series("leg pitch [deg]", np.degrees(q[:, 2])),
                Series("hip-to-ankle distance [cm]", 100 * np.linalg.norm(fk.ankle_m, axis=-1))),
    )


def twin(design: Design, duration_s: float = SWING_S, name: Clip = "twin_swing") -> ClipData:
    """Both legs on the same sole swing; chart: each leg's pitch and length/knee motor speeds."""
    tw = _twin(design, duration_s)
    jd, js = list(tw.joints_decart), list(tw.joints_serial)
    return ClipData(
        name=name, t_s=tw.t_s, q_decart=tw.q_decart, q_serial=tw.q_serial,
        chart_title="motor speed [rad/s] vs time [s]",
        series=(Series("DecARt pitch", tw.qd_decart[:, jd.index("leg_pitch")]),
                Series("DecARt length", tw.qd_decart[:, jd.index("leg_length")]),
                Series("DecARt-S pitch", tw.qd_serial[:, js.index("leg_pitch")]),
                Series("DecARt-S knee", tw.qd_serial[:, js.index("knee")])),
    )


def rods_sweep(design: Design) -> ClipData:
    """Stretched -> half-sitting -> crouched -> ankle moved at full compaction and back; chart: thigh margins."""
    from decart_kin.rods import solve_rods

    poses: dict[str, np.ndarray] = {p.name: np.array(p.joints, dtype=float) for p in named_poses(design)}
    order = ["stretched", "half_sitting", "crouched", "compacted_ankle_moved", "crouched", "stretched"]
    per_leg = 40
    qs, notes = [], []
    for a, b in zip(order[:-1], order[1:], strict=True):
        for k in range(per_leg):
            s = 0.5 * (1 - math.cos(math.pi * k / per_leg))
            qs.append((1 - s) * poses[a] + s * poses[b])
            notes.append(a.replace("_", " ") if k == 0 else "")
    qs.append(poses[order[-1]])
    notes.append(order[-1])
    q = np.array(qs)
    t = np.linspace(0.0, 10.0, len(q))
    st = solve_rods(design, q[:, 3], q[:, 4], q[:, 5])
    return ClipData(
        name="rods_sweep", t_s=t, q_decart=q, q_serial=None,
        chart_title="thigh rods (motor A): margin to dead centre [deg] vs time [s]",
        series=(Series("front rod", np.degrees(st.dead_centre_margin[:, 0])),
                Series("rear rod", np.degrees(st.dead_centre_margin[:, 1]))),
        notes=tuple(notes),
    )


def build_clip(design: Design, clip: Clip, fast_s: float | None = None) -> ClipData:
    """The samples of ``clip`` for ``design`` (``fast_s``: the FAST duration to replay ``fast_both`` at)."""
    if clip == "serial_swing":
        return serial_swing(design)
    if clip == "axis_tour":
        return axis_tour(design)
    if clip == "length_only":
        return length_only(design)
    if clip == "pitch_only":
        return pitch_only(design)
    if clip == "twin_swing":
        return twin(design)
    if clip == "rods_sweep":
        return rods_sweep(design)
    return twin(design, duration_s=fast_s or SWING_S, name="fast_both")
