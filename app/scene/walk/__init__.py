"""The Walk tab: the tab's design walking live in MuJoCo (a worker process), pushed, charted.

:class:`WalkPanel` is the tab (:mod:`._panel`); the worker process and the server's limit on them
is :mod:`._worker`; the biped drawn from the plant's geoms is :mod:`._body`; the charts :mod:`._charts`.

``WalkPanel`` is imported on first use: a spawned worker imports :mod:`._worker` through this
package and should not pay for viser and the scene it never draws (about 1.4 s of CPU a start).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ._panel import WalkPanel


def __getattr__(name: str) -> Any:
    """``WalkPanel``, imported when first asked for."""
    if name == "WalkPanel":
        from ._panel import WalkPanel

        return WalkPanel
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["WalkPanel"]
