"""The import graph (``python -m tools.imports``): the library has no cycles and never imports the app."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

from tools.imports import ROOT, build_graph


def test_no_cycle_and_no_upward_import():
    graph = build_graph()
    assert "decart_kin.design" in graph.edges and "decart_kin.rods" in graph.edges["decart_kin.design._design"]
    assert "app.scene.session" in graph.edges  # both packages are read
    assert graph.cycles() == []
    assert graph.upward() == []


def test_the_command_lists_the_graph_and_the_counts():
    out = subprocess.run(
        [sys.executable, "-m", "tools.imports"],
        cwd=ROOT, capture_output=True, text=True, timeout=60,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "decart_kin.design -> " in out.stdout
    assert "cycles: 0" in out.stdout and "decart_kin -> app imports: 0" in out.stdout
    assert "names with two import paths: 0" in out.stdout and "panel imports: 0" in out.stdout
    assert "app -> decart_kin.commands imports: 0" in out.stdout


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return tmp_path


def test_cycles_lazy_imports_and_upward_imports_are_found(tmp_path):
    root = _tree(tmp_path, {
        "decart_kin/__init__.py": "",
        "decart_kin/a.py": "from .b import x\n",
        "decart_kin/b.py": "def f():\n    from . import a\n",  # a lazy import still closes the circle
        "decart_kin/c.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import y\n",
        "decart_kin/d.py": "import app.main\n",
        "decart_kin/e.py": "try:\n    from .missing import z\nexcept ImportError:\n    z = None\n",
        "app/__init__.py": "",
        "app/main.py": "from decart_kin import c\n",
    })
    graph = build_graph(root)
    assert graph.cycles() == [["decart_kin.a", "decart_kin.b"]]
    assert graph.edges["decart_kin.c"] == set()  # TYPE_CHECKING imports never run
    assert graph.upward() == [("decart_kin.d", "app.main")]
    assert graph.edges["app.main"] == {"decart_kin.c"}
    assert graph.edges["decart_kin.e"] == set()  # a module not in the tree is no edge (not its package)


def test_a_name_with_two_import_paths_a_panel_importing_a_panel_and_an_app_command_import_are_found(tmp_path):
    root = _tree(tmp_path, {
        "decart_kin/__init__.py": "",
        "decart_kin/pkg/__init__.py": "from ._impl import A\nfrom .pub import B\n__all__ = ['A', 'B']\n",
        "decart_kin/pkg/_impl.py": "class A: ...\n",  # re-exported from a private module: one path
        "decart_kin/pkg/pub.py": "class B: ...\n",  # re-exported from a public module: two paths
        "decart_kin/other.py": "from .pkg import A\n",  # imports A, exports nothing of it (no __all__)
        "decart_kin/commands/__init__.py": "",
        "decart_kin/commands/run.py": "def parse(): ...\n",
        "app/__init__.py": "",
        "app/scene/__init__.py": "",
        "app/scene/session.py": "",
        "app/scene/fast/__init__.py": "",
        "app/scene/fast/panel.py": "from ..study.panel import x\nfrom ..session import y\n",
        "app/scene/study/__init__.py": "",
        "app/scene/study/panel.py": "from ..fast import panel\n",
        "app/scene/views/__init__.py": "",
        "app/scene/views/labels.py": "from ..study.panel import z\n",
        "app/tool.py": "from decart_kin.commands.run import parse\n",
    })
    graph = build_graph(root)
    assert graph.two_paths() == [("decart_kin.pkg.pub:B", ["decart_kin.pkg", "decart_kin.pkg.pub"])]
    assert graph.panel_imports() == [("app.scene.fast.panel", "app.scene.study.panel"),
                                     ("app.scene.study.panel", "app.scene.fast.panel"),
                                     ("app.scene.views.labels", "app.scene.study.panel")]
    assert graph.command_imports() == [("app.tool", "decart_kin.commands.run")]


def test_this_repository_has_no_name_with_two_paths_no_panel_import_and_no_app_command_import():
    graph = build_graph()
    assert graph.two_paths() == []
    assert graph.panel_imports() == []
    assert graph.command_imports() == []


def test_a_cycle_through_a_package_init_is_a_cycle(tmp_path):
    """app.limits -> app.api.errors runs app/api/__init__, which imports a router importing app.limits."""
    root = _tree(tmp_path, {
        "app/__init__.py": "",
        "app/limits.py": "from .api.errors import body\n",
        "app/api/__init__.py": "from . import design\n",
        "app/api/errors.py": "body = 1\n",
        "app/api/design.py": "from ..limits import LIMIT\n",
    })
    graph = build_graph(root)
    assert graph.edges["app.limits"] == {"app.api.errors"}  # the listing names the module imported
    assert graph.cycles() == [["app.api", "app.api.design", "app.limits"]]
