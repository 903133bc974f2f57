"""The guided lesson's content: seven steps, each a camera view, the parts it highlights, its animation and text.

Plain data (no viser), read by the Teach tab (:mod:`app.scene.teach.lesson`) and by
``docs/teach.md`` (``python -m app.scene.teach.handout`` writes the handout, with the
numbers each step's animation shows computed for the default design).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..camera import Preset

Part = Literal[
    "serial_leg", "leg_axis", "ankle_path", "swing_arc", "gears", "four_bar", "length_motor", "pitch_motor",
    "ankle_motors", "rods", "serial_knee_path",
]
Clip = Literal["serial_swing", "axis_tour", "length_only", "pitch_only", "twin_swing", "rods_sweep", "fast_both"]
Plot = Literal["serial_speeds", "axis_follow", "length_sweep", "pitch_swing", "twin_speeds", "rod_margins",
               "fast_speeds"]


@dataclass(frozen=True)
class Step:
    """One lesson step.

    Attributes:
        key: a stable name (tests, screenshots: ``docs/screenshots/lesson_<n>_<key>.png``).
        title: the step's heading.
        view: the camera preset it sets.
        decart: whether DecARt is shown.
        serial: whether DecARt-S is shown beside it.
        parts: the parts it highlights.
        clip: the animation it plays.
        plot: the small chart it shows, if any.
        text: the paragraph (markdown).
        watch: one line: what to look at while it plays.
    """

    key: str
    title: str
    view: Preset
    decart: bool
    serial: bool
    parts: tuple[Part, ...]
    clip: Clip
    plot: Plot | None
    text: str
    watch: str


STEPS: tuple[Step, ...] = (
    Step(
        key="serial",
        title="A serial leg: the hip and the knee both work",
        view="side",
        decart=False,
        serial=True,
        parts=("serial_leg", "pitch_motor", "length_motor", "serial_knee_path"),
        clip="serial_swing",
        plot="serial_speeds",
        text=(
            "This is **DecARt-S**, a conventional *serial* leg: the thigh hangs from the hip-pitch motor and the "
            "shin from a knee joint (driven remotely by a motor at the hip). Turning the knee alone moves the "
            "ankle on a **circle about the knee** (the curved path), not toward the hip. So to swing the foot "
            "along a straight, level path, the hip-pitch motor **and** the knee motor must both turn, all "
            "through the swing."
        ),
        watch="Both motors (green: pitch, purple: knee) turn during the whole swing; the chart shows their speeds.",
    ),
    Step(
        key="leg_axis",
        title="DecARt's leg axis",
        view="side",
        decart=True,
        serial=False,
        parts=("leg_axis", "pitch_motor"),
        clip="axis_tour",
        plot="axis_follow",
        text=(
            "In **DecARt** the knee is geared and held by a parallel 4-bar, so the ankle always lies on one line: "
            "the **leg axis**, from the hip-pitch axis to the ankle (thin black line). However the leg is posed, "
            "the line passes through both; only its direction (set by the hip) and its length (set by the "
            "leg-length motor) change."
        ),
        watch="The black line always runs from the hip-pitch axis straight to the ankle.",
    ),
    Step(
        key="length_only",
        title="Only the leg-length motor turns: the leg is telescopic",
        view="side",
        decart=True,
        serial=False,
        parts=("length_motor", "gears", "four_bar", "ankle_path", "leg_axis"),
        clip="length_only",
        plot="length_sweep",
        text=(
            "Now **only the leg-length motor** turns (purple). The thigh turns one way; the two **knee gears** "
            "(which mesh at the knee link) make the shin turn the same amount the other way; the **4-bar** keeps "
            "the knee link parallel to the hip link. Result: the ankle **slides along the leg axis**, on the "
            "straight orange path, like a telescope: the leg changes length without changing direction."
        ),
        watch="The gears counter-rotate; the ankle stays on the orange line; its forward position stays 0 (chart).",
    ),
    Step(
        key="pitch_only",
        title="Only the leg-pitch motor turns: the leg swings at constant length",
        view="side",
        decart=True,
        serial=False,
        parts=("pitch_motor", "swing_arc", "leg_axis"),
        clip="pitch_only",
        plot="pitch_swing",
        text=(
            "Now **only the leg-pitch motor** turns (green). The whole leg swings about the hip-pitch axis as one "
            "rigid body: the length does not change, the ankle moves on the green arc. Swinging and lengthening "
            "are **decoupled**: each has its own motor, as on Cassie and Digit, but with a forward knee."
        ),
        watch="The leg length in the chart stays flat while the pitch angle swings.",
    ),
    Step(
        key="twin_swing",
        title="The same foot swing on both legs",
        view="side",
        decart=True,
        serial=True,
        parts=("pitch_motor", "length_motor"),
        clip="twin_swing",
        plot="twin_speeds",
        text=(
            "Both legs now move their sole along **the same swing** (30° behind to 30° ahead, foot flat), each by "
            "its own inverse kinematics. DecARt swings with its pitch motor and only trims its length; DecARt-S "
            "must **bend and stretch its knee** through the swing. The chart shows each motor's speed: the "
            "serial knee has to turn faster than DecARt's length motor, and its hip-pitch motor faster too."
        ),
        watch="Compare the purple curves: DecARt's length motor vs DecARt-S's knee motor.",
    ),
    Step(
        key="rods",
        title="The ankle rods: which set carries the torque",
        view="side",
        decart=True,
        serial=False,
        parts=("rods", "ankle_motors"),
        clip="rods_sweep",
        plot="rod_margins",
        text=(
            "Both ankle motors sit above the knee; rods carry their torque across the knee to the foot. Each "
            "stage has a **front** (blue) and a **rear** (red) rod, 90° apart on their cranks; the one farther "
            "from its dead centre carries the load, the other idles (grey). From **stretched** through "
            "**half-sitting** to **crouched**, the thigh stage hands the load from the front to the rear set; "
            "the two are never at a dead centre together. At full compaction the ankle still moves."
        ),
        watch="The rod colours switch along the sweep; the labels give each stage's margin to its dead centre.",
    ),
    Step(
        key="fast",
        title="FAST: when decoupling pays",
        view="side",
        decart=True,
        serial=True,
        parts=("pitch_motor",),
        clip="fast_both",
        plot="fast_speeds",
        text=(
            "FAST, the fastest achievable swing time, runs the swing of step 5 as fast as each leg's motors "
            "allow. With the default motors both legs are limited by the **leg-pitch motor's torque**, so "
            "DecARt is only slightly faster; decoupling pays once the serial knee's speed limit binds (a "
            "stronger pitch motor, or a slower knee motor). The numbers: the **FAST** tab (live, for this "
            "design) and `docs/fast_table.md` in the repository (the default design and its variants)."
        ),
        watch="Both legs replay the swing at its FAST duration, slowed down so you can follow it.",
    ),
)


def step_by_key(key: str) -> Step:
    """The step called ``key`` (KeyError naming the valid keys otherwise)."""
    for s in STEPS:
        if s.key == key:
            return s
    raise KeyError(f"lesson step {key!r}; valid: {', '.join(s.key for s in STEPS)}")


def screenshot_name(n: int, step: Step) -> str:
    """The file name of step ``n``'s screenshot (1-based) in ``docs/screenshots``."""
    return f"lesson_{n}_{step.key}.png"

