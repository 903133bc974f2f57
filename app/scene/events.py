"""The typed events of one tab's session, and the small bus that delivers them.

Panels never call each other: each subscribes to the events it draws from and
publishes what it produces, on its session's :class:`EventBus`
(``session.events``). Handlers run synchronously, in the publishing thread, in
subscription order; events are published with the session lock held.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, TypeVar

from decart_kin.design import Design

if TYPE_CHECKING:
    from decart_kin.fast import FastResult

    from .target import PoseUpdate

LegName = Literal["DecARt", "DecARt-S"]
LEGS: tuple[LegName, LegName] = ("DecARt", "DecARt-S")


@dataclass(frozen=True)
class Event:
    """Base class of the session events."""


@dataclass(frozen=True)
class DesignChanged(Event):
    """The tab's design was replaced (already validated); the leg was rebuilt from it."""

    design: Design


@dataclass(frozen=True)
class PoseChanged(Event):
    """The leg was posed (every slider move, gizmo drag, animation frame)."""

    update: PoseUpdate


@dataclass(frozen=True)
class FastUpdated(Event):
    """A FAST run of the tab made progress: a leg started, advanced, finished or failed.

    Attributes:
        run: the run number (increasing per tab; a newer run supersedes older ones).
        design_digest: digest of the design the run is for.
        results: each leg's result, None until that leg is done.
        status: each leg's status text ("queued", "42 %", "done", "failed", "cancelled").
        progress: overall fraction done, 0..1.
        message: the latest line about the run (trial tried, warning).
        trials: each leg's trial lines so far, in the order tried (e.g. "T = 0.250 s passed").
    """

    run: int
    design_digest: str
    results: Mapping[LegName, FastResult | None]
    status: Mapping[LegName, str]
    progress: float
    message: str
    trials: Mapping[LegName, tuple[str, ...]] = field(default_factory=dict)


@dataclass(frozen=True)
class FastFinished(FastUpdated):
    """Every leg of a FAST run is done, failed or cancelled (published once per run, after its last update)."""


@dataclass(frozen=True)
class FastWanted(Event):
    """A panel needs FAST of both legs for the tab's current design (the FAST panel runs it unless it has it).

    Attributes:
        design_digest: the design it is wanted for.
        after_design_change: True when asked because the design just changed (a live FAST re-runs by itself).
    """

    design_digest: str
    after_design_change: bool = False


AnimationOwner = Literal["teach_motor", "teach_twin", "fast_replay", "lesson"]


@dataclass(frozen=True)
class AnimationFrame(Event):
    """One frame of the session's animation was drawn.

    Attributes:
        owner: who started the animation.
        frame: frames drawn so far by this animation (1 for the first).
        serial_joints: DecARt-S actuated joint name -> angle [rad] for this frame, when the animation
            drives DecARt-S too (a view showing DecARt-S poses it from this), else None.
    """

    owner: AnimationOwner
    frame: int
    serial_joints: Mapping[str, float] | None = None


@dataclass(frozen=True)
class AnimationStopped(Event):
    """The session's animation ended: stopped, replaced by another one, or finished."""

    owner: AnimationOwner
    finished: bool  #: True when it ran to its end, False when it was stopped or replaced


@dataclass(frozen=True)
class LessonFocus(Event):
    """A lesson step stresses these parts (``app.scene.teach.steps.Part`` names); empty: no step is shown."""

    parts: tuple[str, ...]


@dataclass(frozen=True)
class SessionClosed(Event):
    """The tab closed: panels cancel their jobs and timers."""


E = TypeVar("E", bound=Event)


class EventBus:
    """Subscribers per event type; :meth:`publish` calls the handlers of the event's type and its bases."""

    def __init__(self) -> None:
        """An empty bus."""
        self._handlers: dict[type[Event], list[Callable[[Event], None]]] = {}
        self._lock = threading.Lock()

    def subscribe(self, kind: type[E], handler: Callable[[E], None]) -> None:
        """Call ``handler(event)`` for every published event of type ``kind`` (or a subclass of it)."""
        with self._lock:
            self._handlers.setdefault(kind, []).append(handler)  # type: ignore[arg-type]

    def publish(self, event: Event) -> None:
        """Deliver ``event`` to the handlers of its type and of each of its base event types."""
        with self._lock:
            handlers = [h for k in type(event).__mro__ for h in self._handlers.get(k, ())]
        for handler in handlers:
            handler(event)
