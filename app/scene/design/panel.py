"""Design: sliders for the main design parameters; the leg regenerates live; refused values are explained.

Each slider spans its key's whole valid range (:data:`decart_kin.design.FIELDS`), so
every value the design accepts can be shown. Cross-field checks (the ankle rods'
dead centres, the leg must not fold shorter than 0.05 m) can still refuse a value:
the panel then names the changed field, its range and the broken condition in one
line at its top, searches the accepted value nearest the refused one, and keeps the
full list in a folded "details" section. The ankle-rod keys (``rods.*``) have their
own folder; "Set any key" accepts any key.
"""

from __future__ import annotations

import functools
import math
import threading
from typing import Any

import viser

from decart_kin.design import FIELD_MAP, FIELDS, MAX_DESIGN_BYTES, Design, default_design, dumps
from decart_kin.design.check import design_from_uploaded_urdf, loads_checked
from decart_kin.errors import InvalidDesign, UnreachableTarget

from ..events import DesignChanged, FastUpdated
from ..fast_text import summary_line
from ..refusal import Refusal, explain, nearest_accepted
from ..session import Session

#: The keys shown as sliders at the top (the others are in "Advanced" folders or "Set any key").
MAIN_KEYS = (
    "thigh_length", "hip_link_length", "knee_link_length", "ankle_height",
    "thigh_mass", "shin_mass", "foot_mass", "hip_link_mass",
    "leg_pitch_motor.effort", "leg_pitch_motor.velocity", "leg_length_motor.effort", "leg_length_motor.velocity",
    "leg_length.lower",
)
ROD_KEYS = tuple(f.key for f in FIELDS if f.key.startswith("rods."))


def slider_step(key: str) -> float:
    """The slider step of a key: fine enough to reach every value a designer types (mm, g, 0.1 N·m, 0.01 rad)."""
    unit = FIELD_MAP[key].unit
    return {"m": 0.001, "kg": 0.001, "N·m": 0.1, "rad/s": 0.1, "rad": 0.001}.get(unit, 0.001)


#: Units whose keys span decades (0.001–100 kg, 0.1–5000 N·m): their sliders cover a designer's range about the
#: default, ``DESIGNER_FACTOR`` below and above it; the number box still takes every valid value.
DESIGNER_UNITS = ("kg", "N·m", "rad/s")
DESIGNER_FACTOR = 5.0


#: The part of the valid range the design rules accept, for the default design, of the main sliders whose ends
#: are always refused (knee_link_length = 0, thigh_length = 0.05 m): found by bisecting ``Design.with_values``
#: (~0.3 s a call, too slow for a page), kept here and checked against the rules by
#: ``tests/scene/test_design_inputs.py``.
ACCEPTED_RANGE = {
    "thigh_length": (0.124, 1.0),
    "knee_link_length": (0.034, 0.441),
    "leg_length.lower": (-1.55, -0.001),
}


def slider_range(key: str) -> tuple[float, float, str]:
    """(lowest, highest, note) of ``key``'s slider, the note saying what lies beyond its ends.

    Keys in :data:`DESIGNER_UNITS` span ``default / DESIGNER_FACTOR`` to ``default × DESIGNER_FACTOR`` (within
    the valid range; a linear slider over the whole range put every default at its far left). Keys of
    :data:`ACCEPTED_RANGE` span the part the design rules accept; the others their valid range.
    """
    spec = FIELD_MAP[key]
    step, v, unit = slider_step(key), default_design().get(key), spec.unit
    if unit in DESIGNER_UNITS:
        lo = max(spec.lower, v / DESIGNER_FACTOR) if v > 0 else spec.lower
        hi = min(spec.upper, v * DESIGNER_FACTOR) if v > 0 else min(spec.upper, 10.0)
        lo, hi = math.floor(lo / step) * step, math.ceil(hi / step) * step
        return (round(max(lo, spec.lower), 6), round(min(hi, spec.upper), 6),
                f"Slider: a designer's range about the default {v:g} {unit}; the box takes any value in "
                f"[{spec.lower:g}, {spec.upper:g}] {unit}.")
    if key not in ACCEPTED_RANGE:
        return spec.lower, spec.upper, f"Valid range [{spec.lower:g}, {spec.upper:g}] {unit}."
    lo, hi = ACCEPTED_RANGE[key]
    refused = [f"below {lo:g}" if lo > spec.lower else "", f"above {hi:g}" if hi < spec.upper else ""]
    return (lo, hi, f"Valid range [{spec.lower:g}, {spec.upper:g}] {unit}; "
                    f"{' and '.join(r for r in refused if r)} {unit} the design rules refuse (default design).")


class DesignPanel:
    """Sliders of the main and rod keys, "Set any key", load / publish / reset, the live FAST line."""

    def __init__(self, s: Session):
        """Add the panel's controls to the current GUI container of ``s``."""
        self.s = s
        self._own: str | None = None  # digest of the design this panel is setting (None: none)
        g = s.gui
        self._sync = False
        self.refusals = 0  #: refused changes so far (for tests)
        self.last_refusal: Refusal | None = None
        self._bound_job = 0
        g.add_markdown("Change the leg; it regenerates live. With **Live** on in the FAST tab, FAST re-runs. "
                       "Number boxes apply on Enter or when you leave them.")
        #: One line of FAST results (from the session's FAST events), visible while the sliders move.
        self.fast_line = g.add_markdown("FAST: –")
        #: The one place where a change is confirmed or refused.
        self.message = g.add_markdown("")
        with g.add_folder("Details of the last refusal", expand_by_default=False, visible=False) as self.f_details:
            self.details = g.add_markdown("")
        self.sliders: dict[str, viser.GuiSliderHandle[float]] = {}
        for key in MAIN_KEYS:
            self._add_slider(key)
        with g.add_folder("Advanced: ankle rods (rods.*)", expand_by_default=False):
            for key in ROD_KEYS:
                self._add_slider(key)
        with g.add_folder("Set any key", expand_by_default=False):
            self.key_text = g.add_text("key = value", "thigh_length = 0.3", hint="any key of `decart export --list`")
            self.key_apply = g.add_button("Apply")
            self.key_apply.on_click(lambda _: self._apply_text())
        self.upload = g.add_upload_button("Load a design file (.toml or exported .urdf)", icon=None)
        self.upload.on_upload(lambda _: self._on_upload())
        self.publish = g.add_button("Make this the server's design (/api/design)")
        self.publish.on_click(lambda _: self._publish())
        self.reset = g.add_button("Reset to the default design")
        self.reset.on_click(lambda _: self._reset())
        s.events.subscribe(DesignChanged, lambda e: self.on_design(e.design))
        s.events.subscribe(FastUpdated, self._on_fast)

    def _add_slider(self, key: str) -> None:
        spec = FIELD_MAP[key]
        if key in MAIN_KEYS:
            lo, hi, note = slider_range(key)
        else:
            lo, hi, note = spec.lower, spec.upper, f"Valid range [{spec.lower:g}, {spec.upper:g}] {spec.unit}."
        v = self.s.design.get(key)
        lo, hi = min(lo, v), max(hi, v)
        sl = self.s.gui.add_slider(f"{key} [{spec.unit}]", lo, hi, slider_step(key), v,
                                   hint=f"{spec.doc}. {note}", marks=((lo, f"{lo:g}"), (hi, f"{hi:g}")))
        sl.on_update(functools.partial(self._on_slider_event, key))
        self.sliders[key] = sl

    def _on_fast(self, e: FastUpdated) -> None:
        self.fast_line.content = summary_line(e)

    def _ok(self, text: str) -> None:
        self.message.content = f"OK: {text}"
        self.f_details.visible = False

    def _on_slider_event(self, key: str, event: Any) -> None:
        self._on_slider(key, event.target)

    def _on_slider(self, key: str, handle: Any) -> None:
        with self.s.lock:
            if self._sync:
                return
            value = float(handle.value)
            self.apply(key, value)

    def apply(self, key: str, value: float) -> bool:
        """Change one key of the tab's design; a refusal is explained and the design (and slider) stay."""
        with self.s.lock:
            try:
                new = self.s.design.with_values({key: value})
            except InvalidDesign as exc:
                self._refuse(key, value, exc)
                return False
            if not self._set(new):
                self._slider_back(key)
                return False
            self._ok(f"{key} = {value:g} {FIELD_MAP[key].unit}" if key in FIELD_MAP else f"{key} = {value:g}")
            return True

    def _slider_back(self, key: str) -> None:
        """The slider of ``key`` goes back to the design's value."""
        sl = self.sliders.get(key)
        if sl is not None:
            self._sync = True
            try:
                sl.value = self.s.design.get(key)  # type: ignore[misc]  # viser's setter
            finally:
                self._sync = False

    def _set(self, new: Design) -> bool:
        """Show ``new``; should it have no pose to show, say so and keep the design (the session is unchanged)."""
        self._own = new.digest()  # the design change this panel makes (another panel's gets its own message)
        try:
            self.s.set_design(new)
        except UnreachableTarget as exc:
            self.message.content = f"**Refused; the design is unchanged.** It has no pose the leg can show: {exc}"
            self.f_details.visible = False
            return False
        return True

    def _refuse(self, key: str, value: float, exc: InvalidDesign) -> None:
        r = explain(key, value, exc)
        self.refusals += 1
        self.last_refusal = r
        self._show_refusal(r, bound=None, searching=not r.out_of_range and key in FIELD_MAP)
        self._slider_back(key)
        if not r.out_of_range and key in FIELD_MAP:
            self._bound_job += 1
            job, design = self._bound_job, self.s.design
            threading.Thread(target=self._find_bound, args=(job, design, r), daemon=True,
                             name="decart-refusal-bound").start()

    def _find_bound(self, job: int, design: Design, r: Refusal) -> None:
        bound = nearest_accepted(design, r.key, r.value)
        with self.s.lock:
            if job == self._bound_job and not self.s.closed and self.s.design is design:
                self._show_refusal(r, bound=bound, searching=False)

    def _show_refusal(self, r: Refusal, bound: float | None, searching: bool) -> None:
        lines = [f"**Refused; the design is unchanged.** {r.summary}"]
        if bound is not None:
            unit = f" {FIELD_MAP[r.key].unit}"
            side = "≥" if r.value < self.s.design.get(r.key) else "≤"
            lines.append(f"**Keep {r.key} {side} {bound:.4g}{unit}** (the accepted value nearest {r.value:g}{unit}, "
                         f"searched from the current {self.s.design.get(r.key):g}{unit}).")
        elif searching:
            lines.append(f"Searching the accepted value of {r.key} nearest {r.value:g}…")
        if r.other_keys:
            where = " (folder *Advanced: ankle rods*)" if any(k.startswith("rods.") for k in r.other_keys) else ""
            lines.append("Or change: " + ", ".join(f"`{k}`" for k in r.other_keys) + where + ".")
        self.message.content = "  \n".join(lines)
        self.details.content = r.details
        self.f_details.visible = True

    def _apply_text(self) -> None:
        text = self.key_text.value
        if "=" not in text:
            self.message.content = "Refused: write `key = value`, e.g. `thigh_length = 0.3`."
            return
        key, _, raw = (p.strip() for p in text.partition("="))
        try:
            value = float(raw)
        except ValueError:
            spec = FIELD_MAP.get(key)
            rng = f"; valid range [{spec.lower:g}, {spec.upper:g}] {spec.unit}" if spec else ""
            self.message.content = f"Refused: {key}: {raw!r} is not a number{rng}"
            return
        self.apply(key, value)

    def _on_upload(self) -> None:
        f = self.upload.value
        if f is not None:
            self.load_file(f.name, f.content)

    def load_file(self, name: str, data: bytes) -> bool:
        """Load an uploaded design file (TOML or exported URDF) into this tab; False (and why) if refused.

        The design is checked completely (:func:`decart_kin.design.check.check_design`; a URDF's body must
        be the URDF of the design its comment records) before it replaces the tab's design, so a file the
        server could not store never reaches the tab's live FAST.
        """
        try:
            if len(data) > MAX_DESIGN_BYTES:
                raise InvalidDesign([f"<file>: {len(data)} bytes; design files up to {MAX_DESIGN_BYTES} bytes"], name)
            if data.lstrip()[:1] == b"<":
                new = design_from_uploaded_urdf(data, source=name)
            else:
                new = loads_checked(data.decode("utf-8", errors="replace"), source=name)
        except InvalidDesign as exc:
            self.message.content = "**Refused; the design is unchanged.** " + "; ".join(exc.problems[:3])
            self.details.content = "\n".join(f"- {p}" for p in exc.problems)
            self.f_details.visible = True
            return False
        if not self._set(new):
            return False
        self._ok(f"Loaded {name!r}.")
        return True

    def _publish(self) -> None:
        self.s.state.replace_from_text(dumps(self.s.design))
        self._ok("The REST API (`/api/design`, `/api/urdf`) now serves this design.")

    def _reset(self) -> None:
        self.s.set_design(default_design())
        self._ok("Default design.")

    def on_design(self, design: Design) -> None:
        """Show the new design's values on the sliders (without re-applying them).

        A design set elsewhere (a Study point loaded, the A/B tab) replaces this panel's last confirmation,
        which spoke of the design before it.
        """
        if design.digest() != self._own:
            self.message.content = (f"Design {design.digest()[:8]} set outside this panel (e.g. a Study point "
                                    "loaded); the sliders show its values.")
            self.f_details.visible = False
        self._own = None
        self._sync = True
        try:
            for key, sl in self.sliders.items():
                v = design.get(key)
                if not sl.min <= v <= sl.max:  # a typed value beyond the slider's range: the slider reaches it
                    sl.min, sl.max = min(sl.min, v), max(sl.max, v)
                sl.value = v  # type: ignore[misc]  # viser's setter
        finally:
            self._sync = False
