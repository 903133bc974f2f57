"""The lesson as a handout (``docs/teach.md``): each step's text, what to watch, and its numbers for a design.

Every number is computed here from the step's clip (:mod:`app.scene.teach.clips`) for
the design given (the default one for the committed handout); the explorer shows the
same figures live.
"""

from __future__ import annotations

import sys

import numpy as np

from decart_kin.design import Design, default_design

from .clips import ClipData, build_clip
from .steps import STEPS, Step, screenshot_name


def _peak(c: ClipData, label: str) -> float:
    for s in c.series:
        if s.label == label:
            return float(np.abs(s.values).max())
    raise KeyError(label)


def step_numbers(design: Design, step: Step) -> str:
    """One or two sentences of figures for ``step``, computed from its clip (markdown)."""
    c = build_clip(design, step.clip)
    if step.clip == "serial_swing":
        return (f"Peak speeds over the {c.duration_s:.1f} s swing: hip pitch {_peak(c, 'hip pitch motor'):.2f} rad/s, "
                f"knee {_peak(c, 'knee (leg-length motor)'):.2f} rad/s.")
    if step.clip == "length_only":
        x = next(s for s in c.series if s.label.startswith("ankle x")).values
        d = next(s for s in c.series if s.label.startswith("hip-to-ankle")).values
        return (f"The hip-to-ankle distance runs from {d.min():.1f} to {d.max():.1f} cm while the ankle's forward "
                f"position stays within {np.abs(x).max():.1e} mm of the axis.")
    if step.clip == "pitch_only":
        d = next(s for s in c.series if s.label.startswith("hip-to-ankle")).values
        p = next(s for s in c.series if s.label.startswith("leg pitch")).values
        return (f"The leg pitch swings ±{np.abs(p).max():.0f}°; the hip-to-ankle distance changes by "
                f"{10 * (d.max() - d.min()):.1e} mm.")
    if step.clip == "twin_swing":
        dl, sk = _peak(c, "DecARt length"), _peak(c, "DecARt-S knee")
        return (f"Peak speeds over the {c.duration_s:.1f} s swing: DecARt pitch {_peak(c, 'DecARt pitch'):.2f}, "
                f"length {dl:.2f}; DecARt-S pitch {_peak(c, 'DecARt-S pitch'):.2f}, knee {sk:.2f} rad/s "
                f"(the serial knee {sk / dl:.1f}× DecARt's length motor).")
    if step.clip == "rods_sweep":
        from decart_kin.rods import solve_rods

        q = c.q_decart
        if q is None:  # pragma: no cover - the rods clip always moves DecARt
            return ""
        st = solve_rods(design, q[:, 3], q[:, 4], q[:, 5])
        front = np.asarray(st.active_set("thigh"))[:, 0] == "front"
        switch = np.flatnonzero(front[:-1] != front[1:])
        at = f" at leg_length ≈ {q[switch[0] + 1, 3]:.2f} rad" if len(switch) else ""
        m = np.degrees(st.dead_centre_margin[:, :2])
        both = float(np.min(np.max(m, axis=1)))
        return (f"The thigh stage switches from the front to the rear set{at}; along the sweep the loaded rod of "
                f"each pair keeps at least {both:.0f}° from its dead centre.")
    return ""


def handout(design: Design | None = None) -> str:
    """The whole handout (markdown)."""
    d = design or default_design()
    out = [
        "# Teaching the quasi-telescopic leg: the lesson handout",
        "",
        "Open the explorer (`decart serve`, then http://127.0.0.1:8000), go to the **Teach** tab and press "
        "**Next**. Each step sets the camera, highlights the parts it talks about, plays its animation (use "
        "play/pause, the time scrubber and the speed box) and shows a small chart. The figures below were "
        "computed for the default design by `python -m app.scene.teach.handout` (which writes this file); the "
        "explorer shows the same figures live for the design being edited.",
        "",
        "Colours: motors by role (green: leg-pitch / swing, purple: leg-length, teal: ankle motors, grey-brown: "
        "hip yaw and roll); black thin line: the leg axis; wide dashed orange: the ankle's path when only the "
        "leg-length motor turns; rods blue (front, loaded), red (rear, loaded), grey (idle).",
        "",
    ]
    for n, step in enumerate(STEPS, start=1):
        out += [
            f"## Step {n}. {step.title}",
            "",
            f"![step {n}](screenshots/{screenshot_name(n, step)})",
            "",
            step.text,
            "",
            f"*Watch:* {step.watch}",
            "",
        ]
        numbers = step_numbers(d, step)
        if numbers:
            out += [f"*Figures:* {numbers}", ""]
    out += [
        "## After the lesson: the capability views",
        "",
        "The **Capability** box of the Teach tab draws, at the current pose and for both legs side by side, the "
        "foot's velocity ellipsoid (every foot velocity the motors' speed limits allow, through the Jacobian of "
        "the actuated joints), its force polytope (every foot force the torque limits can hold, |Jᵀf| ≤ τmax) "
        "and the reachable foot region (foot flat, ankle ranges included). For DecARt the push along the leg "
        "axis is held by the leg-length motor alone, and a push across it loads that motor not at all; "
        "DecARt-S's knee feels both.",
        "",
    ]
    return "\n".join(out)



def main() -> int:  # pragma: no cover - writes the handout
    """Print the handout (``python -m app.scene.teach.handout > docs/teach.md``)."""
    sys.stdout.write(handout())
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
