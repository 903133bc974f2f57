"""viser's web client page with the explorer's input fix added (served at ``/viser/`` by :mod:`app.viser_relay`).

The page is viser's bundled client (``viser/client/build/index.html``, one file)
with :file:`app/static/commit_inputs.js` added to its head: number boxes apply a
typed value once, on Enter, Tab or blur, instead of on every keystroke; and
:file:`app/static/explorer.css` at the end of its head (the panel's tabs on one row).
viser's own port (which serves the stock client) is one browsers refuse to open
(:mod:`app.viser_port`), so this page is the only client a browser gets.
"""

from __future__ import annotations

import functools
from pathlib import Path

import viser

CLIENT_INDEX = Path(viser.__file__).resolve().parent / "client" / "build" / "index.html"
_INJECT = '<script src="/static/commit_inputs.js"></script>'
_STYLE = '<link rel="stylesheet" href="/static/explorer.css">'


@functools.lru_cache(maxsize=1)
def client_html() -> str:
    """Viser's client page with the input script first in its head and the explorer's styles last."""
    html = CLIENT_INDEX.read_text(encoding="utf-8")
    head, end = html.find("<head>"), html.find("</head>")
    if head < 0 or end < head:
        raise RuntimeError(f"{CLIENT_INDEX} has no <head>: cannot add the explorer's script")
    at = head + len("<head>")
    return html[:at] + _INJECT + html[at:end] + _STYLE + html[end:]
