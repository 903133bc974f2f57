"""The colours of the 3D scene and the charts, in one place (RGB 0..255 for the scene, hex for charts)."""

from __future__ import annotations

RGB = tuple[int, int, int]

FRONT_BLUE: RGB = (30, 100, 230)  #: a front ankle rod carrying the load
REAR_RED: RGB = (220, 40, 40)  #: a rear ankle rod carrying the load
INACTIVE_GREY: RGB = (150, 150, 150)  #: an idle rod
AXIS_BLACK: RGB = (20, 20, 20)  #: the leg axis (Teach)
LOCUS_ORANGE: RGB = (240, 150, 0)  #: the ankle's path while only the length motor turns (Teach)
UNREACHABLE_RED: RGB = (230, 30, 30)  #: the ball marking a target out of reach
GHOST_RGB: RGB = (120, 160, 210)  #: a pinned design drawn beside the current one

#: Chart strokes (uPlot takes CSS colours).
REFERENCE_STROKE = "#111111"
TRIAL_STROKES = ("#1e64e6", "#8a5cf6", "#0ea5a4", "#d97706", "#64748b", "#db2777")
PASS_STROKE = "#15803d"
FAIL_STROKE = "#dc2626"
LIMIT_STROKE = "#6b7280"
CURSOR_STROKE = "#f97316"  #: a chart's time cursor (the playhead), orange: no chart line is

# Teach: the lesson, labels, knee, motors and capability views
HIGHLIGHT_RGB: RGB = (255, 190, 0)  #: the parts a lesson step talks about
GEAR_STEEL: RGB = (120, 130, 145)  #: the knee gear pair
FOUR_BAR_GOLD: RGB = (200, 160, 20)  #: the 4-bar's parallelogram outline
AXIS_WIDTH_M = 0.004  #: the leg axis: thin black
LOCUS_WIDTH_M = 0.018  #: the ankle path: wide orange, so it reads apart from the axis it lies on
SWING_ARC_RGB: RGB = (40, 150, 90)  #: the ankle's arc while only the pitch motor turns
#: Motors by role.
MOTOR_ROLE_RGB: dict[str, RGB] = {
    "swing": (40, 160, 80),  #: leg-pitch motor (the swing)
    "length": (150, 60, 200),  #: leg-length motor (DecARt) / knee motor (DecARt-S)
    "ankle": (0, 150, 170),  #: the two ankle motors
    "hip": (120, 110, 100),  #: hip yaw and roll motors
}
JOINT_AXIS_RGB: RGB = (230, 60, 140)  #: joint axes on demand
ELLIPSOID_RGB: RGB = (60, 140, 240)  #: velocity ellipsoid
POLYTOPE_RGB: RGB = (240, 110, 40)  #: force polytope
REACH_DECART_RGB: RGB = (90, 90, 220)  #: reachable foot region, DecARt
REACH_SERIAL_RGB: RGB = (200, 90, 40)  #: reachable foot region, DecARt-S
#: Lesson chart lines: pitch green, length/knee purple (DecARt-S dashed); rods blue/red.
LESSON_STROKES = ("#16a34a", "#7c3aed", "#16a34a", "#7c3aed")
ROD_STROKES = ("#1e64e6", "#dc2828")
