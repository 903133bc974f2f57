"""The package's exceptions: one base class, each message names the bad value and the valid range."""

from __future__ import annotations


class DecartError(Exception):
    """Base class of every error raised by :mod:`decart_kin`."""


class InvalidDesign(DecartError, ValueError):
    """A design file or design value is invalid.

    Attributes:
        problems: every problem found, one ``"field: message"`` string each.
    """

    def __init__(self, problems: list[str], source: str = "design"):
        self.problems = list(problems)
        self.source = source
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{source}: {len(self.problems)} invalid field(s):\n{lines}")

    def __reduce__(self):
        """Pickle with the problems (a worker's error): the default would rebuild it from the message text."""
        return (type(self), (self.problems, self.source))

    def one_line(self) -> str:
        """The source and every problem on one line (the CLI's error line)."""
        return f"{self.source}: " + "; ".join(self.problems)


class UnreachableTarget(DecartError, ValueError):
    """An IK target lies outside the leg's workspace or needs a joint outside its range.

    Attributes:
        index: batch index of the first offending target (``()`` for a single target).
        count: how many targets of the batch are unreachable.
    """

    def __init__(self, message: str, index: tuple[int, ...] = (), count: int = 1):
        self.index = index
        self.count = count
        super().__init__(message)


class InvalidInput(DecartError, ValueError):
    """A function argument has the wrong shape, is not finite, or is out of range."""


class NotADecartLeg(DecartError, ValueError):
    """A URDF lacks the joints or links that a DecARt-like leg must have."""


class Cancelled(DecartError):
    """A long computation (e.g. a FAST search) was cancelled by its caller."""


class InvalidModelFile(InvalidInput):
    """A URDF/MJCF file FAST (or another reader) cannot take: unreadable, unsafe, or a model it cannot use.

    The message names the file, the link or joint, the problem and the valid choices. The CLI exits
    with status 2 on it; the API answers 422 (it is an :class:`InvalidInput`).
    """
