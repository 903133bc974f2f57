"""tools/rewrite_imports.py: imports of moved modules and names rewritten, everything else kept, idempotent."""

from __future__ import annotations

import textwrap
from pathlib import Path

from tools.rewrite_imports import Renames, _exists, rewrite_source, rewrite_text

MAP = Renames.parse(textwrap.dedent("""
    # a comment
    pkg.old_a pkg.sub._a
    pkg.facade pkg.facade._impl face
    pkg.old_a:Thing pkg.sub:Thing
    pkg.facade:helper pkg.other:helper
"""))


def _tree(tmp_path: Path) -> Path:
    for name in ("pkg/__init__.py", "pkg/sub/__init__.py", "pkg/sub/_a.py", "pkg/other.py",
                 "pkg/facade/__init__.py", "pkg/facade/_impl.py", "pkg/user.py"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("")
    (tmp_path / "pkg/sub/__init__.py").write_text("from ._a import Thing\n")
    (tmp_path / "pkg/facade/__init__.py").write_text("from ._impl import Public\n")
    return tmp_path


def _rewrite(tmp_path: Path, text: str, module: str, is_package: bool = False) -> str:
    return rewrite_source(textwrap.dedent(text), module, is_package, MAP, lambda name: _exists(tmp_path, name))


def test_names_go_to_the_face_modules_to_their_new_place_and_other_lines_are_kept(tmp_path):
    root = _tree(tmp_path)
    src = """\
        import os  # kept
        from pkg.old_a import Thing, _private as p
        from pkg.facade import Public, helper
        from .old_a import Thing as T
        x = "pkg.old_a._private"
    """
    out = _rewrite(root, src, "pkg.user")
    assert out == textwrap.dedent("""\
        import os  # kept
        from pkg.sub import Thing
        from pkg.sub._a import _private as p
        from pkg.facade import Public
        from pkg.other import helper
        from .sub import Thing as T
        x = "pkg.sub._a._private"
    """)
    assert _rewrite(root, out, "pkg.user") == out  # a second run changes nothing


def test_a_moved_file_keeps_its_relative_imports_working_and_a_face_imports_no_module_of_its_own(tmp_path):
    root = _tree(tmp_path)
    # pkg/old_a.py moved to pkg/sub/_a.py: its ``.other`` meant pkg.other
    out = _rewrite(root, "from .other import helper\nfrom . import facade\n", "pkg.sub._a")
    assert out == "from ..other import helper\nfrom ..facade import _impl as facade\n"  # the module it was
    assert _rewrite(root, out, "pkg.sub._a") == out
    # the face of pkg.sub imports Thing from its own module, never from itself
    assert _rewrite(root, "from ._a import Thing\n", "pkg.sub", is_package=True) == "from ._a import Thing\n"
    # a module imported by its old name, now a package's face: the module it was is meant
    assert _rewrite(root, "import pkg.facade as f\n", "pkg.user") == "import pkg.facade._impl as f\n"


def test_dotted_names_in_text_follow_the_moves_but_existing_modules_and_face_names_stay(tmp_path):
    root = _tree(tmp_path)
    ex = lambda name: _exists(root, name)  # noqa: E731
    assert rewrite_text("see :func:`pkg.old_a.Thing` and ``pkg.old_a``.", MAP, ex) == (
        "see :func:`pkg.sub.Thing` and ``pkg.sub._a``.")
    assert rewrite_text("pkg.facade.Public, pkg.facade.helper, pkg.other", MAP, ex) == (
        "pkg.facade.Public, pkg.other.helper, pkg.other")
