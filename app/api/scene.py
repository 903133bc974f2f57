"""``GET /api/scene``: what each open explorer tab shows (pose, rods, FAST results); read-only."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any

from fastapi import APIRouter, Request
from pydantic import BaseModel, Field

from decart_kin.jsonable import jsonable

from ..jobs import FastJobResult

if TYPE_CHECKING:  # the scene imports the API's limits: no import at run time
    from ..scene.server import TabSnapshot

log = logging.getLogger("decart.api")
router = APIRouter(tags=["scene"])


class ReplayOut(BaseModel):
    """The FAST swing replay of a tab."""

    playing: bool
    frames: int = Field(description="frames drawn by the current replay")


class TeachOut(BaseModel):
    """The Teach tab's DecARt-S beside DecARt."""

    serial_shown: bool
    twin_frames: int = Field(description="frames of the twin swing drawn")
    lesson_step: int = Field(default=0, description="the Teach lesson step shown (0: none)")
    labels: list[str] = Field(default_factory=list, description="the 3D part labels shown")


class WalkOut(BaseModel):
    """The Walk tab's live walk (positions in the simulation's world frame: x forward, y left, z up)."""

    state: str = Field(description="idle, starting, walking, stopped, finished, fell or failed")
    running: bool = Field(description="a walking process of the tab runs")
    t_s: float | None = Field(default=None, description="simulated time of the newest frame drawn [s]")
    torso_pos: list[float] | None = Field(default=None, description="torso position at that frame [m]")
    frames: int = Field(default=0, description="frames received from the simulation")
    real_time_factor: float | None = Field(default=None, description="simulated s per wall s, last 3 s")
    frames_drawn_per_s: float | None = Field(default=None, description="poses sent to the browser per wall s")
    speed_cmd_mps: float | None = Field(default=None, description="commanded speed at that frame [m/s]")
    serial: list[dict[str, Any]] = Field(default_factory=list, description="DecARt-S beside: its t_s, torso_pos")
    push: dict[str, Any] | None = Field(default=None, description="the latest push and its outcome")
    result: dict[str, Any] | None = Field(default=None, description="the run's `decart walk --json` when done")
    status: str = Field(default="", description="the tab's status line")
    replay: dict[str, Any] | None = Field(default=None, description="the replay of the last walk")
    search: dict[str, Any] | None = Field(default=None, description="the tab's walking-limit searches")


class TabOut(BaseModel):
    """One open explorer tab."""

    client_id: int
    design_digest: str
    q: list[float] | None = Field(description="actuated joints [rad]")
    reached: dict[str, float] | None = Field(description="the sole pose the leg is at (x, y, height [m]; rpy [rad])")
    requested: dict[str, float] | None = Field(description="the sole pose asked for")
    reachable: bool | None
    message: str
    rods: dict[str, Any] | None = Field(description="the rod linkage at the pose (as POST /api/rods)")
    fast: dict[str, dict[str, Any] | None] = Field(description="each leg's FAST result of the latest run")
    fast_replay: ReplayOut
    teach: TeachOut
    clamped: list[str] = Field(description="joints clamped to their range at the pose (joint mode)")
    design_values: dict[str, float] = Field(description="every flat key of the tab's design")
    design_changes: int = Field(description="designs set in the tab since it opened")
    refusals: int = Field(description="design changes the Design tab refused")
    design_message: str = Field(description="the Design tab's last confirmation or refusal")
    error: str | None = Field(default=None, description="why this tab could not be read (its other fields empty)")
    camera: dict[str, list[float]] | None = Field(
        default=None, description="the browser's camera as it last reported it: position and look_at [m]")
    walk: WalkOut | None = Field(default=None, description="the Walk tab's live walk")


class SceneOut(BaseModel):
    """The 3D explorer's port and its tabs."""

    viser_port: int | None
    sessions: list[TabOut]


def _broken(client_id: int, error: str) -> TabOut:
    """A tab that could not be read or described: its error, every other field empty (the snapshot's defaults)."""
    from ..scene.server import TabSnapshot

    return _tab_out(TabSnapshot(client_id=client_id, error=error))


def _tab_out(t: TabSnapshot) -> TabOut:
    u = t.pose
    fast: dict[str, dict[str, Any] | None] = {}
    for leg, r in t.fast.items():
        fast[leg] = None if r is None else jsonable(
            FastJobResult(r, design_digest=t.fast_run_digest, serial=leg == "DecARt-S").to_dict())
    return TabOut(
        client_id=t.client_id,
        design_digest=t.design_digest,
        q=None if u is None else list(u.q),
        reached=None if u is None else u.reached.as_dict(),
        requested=None if u is None else u.requested.as_dict(),
        reachable=None if u is None else u.reachable,
        message="" if u is None else u.message,
        rods=None if t.rods is None else jsonable(t.rods.to_dict()),
        fast=fast,
        fast_replay=ReplayOut(playing=t.replay_playing, frames=t.replay_frames),
        teach=TeachOut(serial_shown=t.serial_shown, twin_frames=t.twin_frames, lesson_step=t.lesson_step,
                       labels=list(t.labels)),
        clamped=[] if u is None else list(u.clamped),
        design_values=t.design_values,
        design_changes=t.design_changes,
        refusals=t.refusals,
        design_message=t.design_message,
        error=t.error,
        camera=None if t.camera is None else {"position": list(t.camera[0]), "look_at": list(t.camera[1])},
        walk=None if t.walk is None else WalkOut(**jsonable(t.walk)),
    )


@router.get("/scene", response_model=SceneOut)
def scene(request: Request) -> SceneOut:
    """The explorer tabs connected now, each with its joint angles, sole pose and reachability."""
    explorer = getattr(request.app.state, "scene", None)
    if explorer is None:
        return SceneOut(viser_port=None, sessions=[])
    tabs = []
    for t in explorer.snapshot():
        try:
            tabs.append(_tab_out(t) if t.error is None else _broken(t.client_id, t.error))
        except Exception as exc:  # one tab's state never makes the route fail for everyone
            log.exception("describing tab %s failed", t.client_id)
            tabs.append(_broken(t.client_id, f"this tab could not be described: {type(exc).__name__}"))
    return SceneOut(viser_port=explorer.port, sessions=tabs)
