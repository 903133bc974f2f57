"""Which batch of a study runs next: one contiguous lane of neighbouring points per worker.

Warm starts (see :mod:`decart_kin.study.evaluate`) predict a point's FAST from its grid neighbours
one step back along each axis. Handing the batches out in plain index order splits those neighbours
across workers (worker A computes grid row 0 while worker B starts row 1 without it), and each
point then needs more trials. A :class:`LaneScheduler` instead cuts the missing points into one
contiguous lane per worker (lane boundaries on grid-row starts where possible) and keeps at most one
batch of each lane in flight, so every batch after a lane's first starts with the rows above it
finished. Every second lane runs backwards, from its last point to its first (with mirrored
neighbours, :meth:`Space.neighbours` ``reverse``): on 2 workers the lanes start at the grid's two
corners and meet in the middle, so no lane starts cold inside the grid (where a row without the
row above it costs far more trials than at an edge). A worker whose lane runs dry takes the back
half of the longest remaining lane (work stealing; down to half a batch), so no worker idles while
points are left. The results do not depend on the order (a warm start changes the number of
trials, never the FAST); only the trials per point do.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence


def batches(indices: Sequence[int], size: int, reverse: bool = False) -> list[list[int]]:
    """Consecutive runs of point indices, each at most ``size`` long (a gap in the indices starts a new run).

    ``reverse``: the indices from the last to the first, in descending runs.
    """
    out: list[list[int]] = []
    step = 1 if reverse else -1
    for i in (sorted(indices, reverse=True) if reverse else indices):
        if out and len(out[-1]) < size and out[-1][-1] == i + step:
            out[-1].append(i)
        else:
            out.append([i])
    return out


def lane_bounds(n: int, lanes: int, row: int = 1) -> list[int]:
    """Cut positions 0 = b0 < b1 < ... < b_lanes = n of ``n`` points into ``lanes`` near-equal runs.

    Each inner cut moves to the nearest multiple of ``row`` (the length of the fastest grid axis)
    when the lanes are at least a row long, so a lane starts at the beginning of a grid row.
    """
    lanes = max(1, min(lanes, n)) if n else 1
    cuts = [0]
    for k in range(1, lanes):
        c = round(k * n / lanes)
        if row > 1 and n / lanes >= row:
            c = round(c / row) * row
        cuts.append(min(max(c, cuts[-1] + 1), n - (lanes - k)))
    cuts.append(n)
    return cuts


class LaneScheduler:
    """Hands out batches: one lane per worker, one batch of a lane in flight, idle workers steal.

    Args:
        missing: indices of the points to compute, ascending.
        workers: parallel workers (the most batches in flight).
        batch_size: most points per batch.
        row: length of the fastest grid axis (1 when the points are not a grid).
    """

    def __init__(self, missing: Sequence[int], workers: int, batch_size: int, row: int = 1):
        """Cut ``missing`` into lanes of batches."""
        self.workers = max(1, workers)
        cuts = lane_bounds(len(missing), self.workers, row)
        self._lanes: dict[int, deque[list[int]]] = {}
        self._reverse: dict[int, bool] = {}
        for k in range(len(cuts) - 1):
            part = list(missing[cuts[k]:cuts[k + 1]])
            if part:
                self._reverse[k] = k % 2 == 1
                self._lanes[k] = deque(batches(part, max(1, batch_size), reverse=self._reverse[k]))
        self._next_lane = len(self._lanes)
        self._busy: set[int] = set()

    @property
    def in_flight(self) -> int:
        """Batches handed out and not yet reported done."""
        return len(self._busy)

    @property
    def queued(self) -> int:
        """Batches not yet handed out."""
        return sum(len(q) for q in self._lanes.values())

    def lanes(self) -> list[list[list[int]]]:
        """The queued batches of every lane (a copy, for inspection)."""
        return [list(q) for q in self._lanes.values()]

    def reverse(self, lane: int) -> bool:
        """Whether ``lane`` runs backwards (its batches' points in descending order, mirrored neighbours)."""
        return self._reverse.get(lane, False)

    def take(self) -> list[tuple[int, list[int]]]:
        """(lane, batch) pairs to submit now, until every worker has a batch or nothing is left.

        A batch's points are in the order to compute them (descending on a backward lane).
        """
        out: list[tuple[int, list[int]]] = []
        while self.in_flight < self.workers:
            lane = next((k for k, q in self._lanes.items() if q and k not in self._busy), None)
            if lane is None:
                lane = self._steal()
            if lane is None:
                break
            self._busy.add(lane)
            out.append((lane, self._lanes[lane].popleft()))
        return out

    def done(self, lane: int) -> None:
        """The batch of ``lane`` in flight finished (or failed): the lane may hand out its next one."""
        self._busy.discard(lane)
        if lane in self._lanes and not self._lanes[lane]:
            del self._lanes[lane]

    def _steal(self) -> int | None:
        """A new lane made of the back half of the longest queue.

        With one batch queued, its back half (points) is split off; with one point left, that point
        moves. The stolen points start without their left neighbours (the points before them are
        computed at the same time), so their warm starts use the row above; an idle worker costs more.
        """
        longest = max(self._lanes, key=lambda k: (len(self._lanes[k]), sum(map(len, self._lanes[k]))), default=None)
        if longest is None or not self._lanes[longest]:
            return None
        q = self._lanes[longest]
        if len(q) >= 2:
            keep = len(q) // 2
            tail = [q.pop() for _ in range(len(q) - keep)][::-1]
        elif len(q[0]) >= 2:
            batch = q[0]
            half = len(batch) // 2
            q[0], tail = batch[:half], [batch[half:]]
        else:
            tail = [q.pop()]
        lane = self._next_lane
        self._next_lane += 1
        self._lanes[lane] = deque(tail)
        self._reverse[lane] = self._reverse.get(longest, False)  # the same walk: its neighbours are done first
        if not q and longest not in self._busy:
            del self._lanes[longest]
        return lane
