"""The Walk tab: the tab's design walking live in MuJoCo (a worker process), pushed, charted.

:class:`WalkPanel` is the tab (:mod:`._panel`); the worker process and the server's limit on them
is :mod:`._worker`; the biped drawn from the plant's geoms is :mod:`._body`; the charts :mod:`._charts`.
"""

from ._panel import WalkPanel

__all__ = ["WalkPanel"]
