"""``decart walk``: the biped of a design walking in MuJoCo (ALIP footsteps + whole-body QP); docs/walk.md.

One run::

    decart walk --speed 0.5 --duration 20 [--serial | --robot g1] [--design FILE] [--seed N]
                [--push 95@4:sagittal ...] [--push-s 0.2] [--terrain flat|rough:0.05] [--record run.npz] [--json]

A push ``N@T[:sagittal|lateral]`` is a force of N newtons on the torso from time T [s] for ``--push-s``
seconds (default 0.2): + is forward (sagittal, the default) or to the left (lateral). ``--terrain
rough:H`` is a heightfield of heights within +-H m (0 to 0.1), drawn from ``--seed``.

Searches (bisection; each trial a fresh seeded run of 10 s, a max-speed trial at least twice the speed
ramp, or of ``--duration`` seconds)::

    decart walk --find max-speed [--terrain rough:0.05] [--workers N | --scheduler tcp://HOST:PORT]
    decart walk --find max-push --direction sagittal|lateral [--speed 0.5]

The search grid, bracket, trial length and success criterion are in the JSON (``--json``) and in
docs/walk.md. Trials run on a local process pool of ``--workers`` processes (default: the CPU count)
or on a running Dask cluster (``--scheduler``), with a progress bar on stderr.

Exit status: 0 when the run or search finished (a fall, or a search that found nothing, is a result),
2 on invalid input (one line naming the value and the valid range), 130 when interrupted.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, NoReturn

from ..errors import InvalidInput
from ._common import add_design_arg, print_json

#: Longest option value echoed back in an error [characters].
ECHO = 40


def _one_line_error(prog: str) -> Any:
    def error(message: str) -> NoReturn:
        sys.stderr.write(f"{prog}: error: {message}\n")
        raise SystemExit(2)

    return error


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``walk`` subcommand."""
    p = sub.add_parser("walk", help="walk the biped in MuJoCo (speed, pushes, terrain) or search its limits",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--speed", metavar="V", help="commanded forward speed [m/s], 0 to 3 (default 0.5; with "
                   "--find max-push: the walking speed of the push trials)")
    p.add_argument("--duration", metavar="S", help="simulated time [s], 0.1 to 120 (default 10; with --find: "
                   "the length of every trial, default 10 s or twice the speed ramp)")
    p.add_argument("--serial", action="store_true", help="DecARt-S, the serial twin of the design")
    add_design_arg(p)
    p.add_argument("--robot", metavar="NAME", help="decart (default), decart_s or g1 ("
                   "g1 reads ../shared/peers/g1)")
    p.add_argument("--seed", metavar="N", help="seed of everything random (the rough terrain), 0 to 2**32-1 "
                   "(default 0)")
    p.add_argument("--push", metavar="N@T[:DIR]", action="append", default=[],
                   help="a push of N newtons at time T [s], DIR sagittal (default) or lateral (repeatable)")
    p.add_argument("--push-s", metavar="S", help="how long each push lasts [s], 0.001 to 2 (default 0.2)")
    p.add_argument("--terrain", metavar="flat|rough:H", default="flat",
                   help="flat (default) or a seeded heightfield of heights within +-H m (H 0 to 0.1)")
    p.add_argument("--record", metavar="FILE.npz", help="write the trajectory (for replay and plots)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--find", metavar="WHAT", help="search max-speed or max-push (bisection) instead of one run")
    p.add_argument("--direction", metavar="DIR", help="with --find max-push: sagittal (default) or lateral")
    p.add_argument("--workers", metavar="N", help="with --find: local pool of N worker processes "
                   "(default: the CPU count)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="with --find: a running Dask scheduler (tcp://HOST:PORT)")
    p.error = _one_line_error("decart walk")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate every option (:func:`decart_kin.walk.options.walk_plan`), then run one walk or a search."""
    from ..design import dumps, load
    from ..walk.options import OPTIONS, integer, walk_plan

    if args.design and args.robot == "g1":
        raise InvalidInput("--design applies to DecARt and DecARt-S, not to --robot g1")
    design = load(args.design) if args.design else None
    plan = walk_plan({k: getattr(args, k) for k in OPTIONS}, design_toml=None if design is None else dumps(design),
                     design_given=design is not None)
    if plan.config is not None:
        for flag, value in (("--workers", args.workers), ("--scheduler", args.scheduler)):
            if value is not None:
                raise InvalidInput(f"{flag} applies to --find only")
        if args.record and not args.record.endswith(".npz"):
            raise InvalidInput(f"--record {args.record[:ECHO]!r}: expected a file name ending in .npz")
        return _walk(args, plan.ref, plan.config, design)
    if args.record:
        raise InvalidInput("--record applies to one run; record the found speed with `decart walk --speed V --record`")
    if args.workers is not None and args.scheduler is not None:
        raise InvalidInput("--workers and --scheduler exclude each other (a Dask cluster brings its own workers)")
    workers = integer("--workers", args.workers, os.cpu_count() or 1, 1, 64)
    return _find(args, plan.ref, plan.spec, workers)


def _walk(args: argparse.Namespace, ref: Any, config: Any, design: Any) -> int:
    from ..design import default_design, dumps
    from ..walk import simulate
    from ..walk.record import write_record

    robot = ref.build()
    bar = None if args.json and not sys.stderr.isatty() else _Bar(f"walk {ref.label()}", config.duration_s)
    try:
        result = simulate(robot, config, progress=bar, record=bool(args.record))
    except KeyboardInterrupt:
        print("decart walk: interrupted", file=sys.stderr)
        return 130
    finally:
        if bar is not None:
            bar.close()
    result.robot = ref.name  # decart, decart_s or g1 (the model's own name may differ)
    if args.record:
        d = None if ref.name == "g1" else (design or default_design())
        write_record(args.record, result, config, ref.name, design_toml=None if d is None else dumps(d),
                     design_digest=None if d is None else d.digest())
    if args.json:
        print_json(result.to_json())
    else:
        _summary(ref.label(), config, result)
        if args.record:
            print(f"wrote {args.record}")
    return 0


class _Bar:
    """A tqdm bar over simulated seconds, fed with the simulation's fraction done."""

    def __init__(self, desc: str, total_s: float):
        from tqdm import tqdm

        self._total = total_s
        self._tq = tqdm(total=round(total_s, 3), unit="sim s", desc=desc, dynamic_ncols=True, leave=True,
                        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")

    def __call__(self, fraction: float, *_: Any) -> None:
        n = round(max(0.0, min(1.0, float(fraction))) * self._total, 3)
        self._tq.update(n - self._tq.n)

    def close(self) -> None:
        self._tq.close()


def _summary(label: str, config: Any, r: Any) -> None:
    how = f"walked {config.duration_s:g} s" if r.walked else f"fell at {r.fell_at_s:.2f} s"
    steady = "-" if r.steady_speed_mps is None else f"{r.steady_speed_mps:.3f}"
    print(f"{label} {how} at {config.speed_mps:g} m/s commanded on {config.terrain}: {r.distance_m:.3f} m, "
          f"mean {r.mean_speed_mps:.3f} m/s, steady {steady} m/s, {r.steps} steps")
    if r.peak_torque_ratio:
        motor, ratio = max(r.peak_torque_ratio.items(), key=lambda kv: kv[1])
        print(f"peak torque / limit {ratio:.3f} ({motor}); loop residual max {r.max_loop_residual_m:.2e} m, "
              f"p99 {r.p99_loop_residual_m:.2e} m")
    print(f"real-time factor {r.real_time_factor:.2f}; seed {r.seed}, timestep {r.timestep_s:g} s, "
          f"control {r.control_hz:g} Hz" + (f"; {r.limited_by}" if r.limited_by else ""))


def _find(args: argparse.Namespace, ref: Any, spec: Any, workers: int) -> int:
    from ..study import LocalPool, make_backend
    from ..walk.search import Inline, find, stop_now

    terrain = spec.terrain
    ref.build()  # a robot that cannot be built is refused here, once, before any worker starts
    backend: Any
    if args.scheduler is not None:
        backend = make_backend(scheduler=args.scheduler)
    elif workers == 1:
        backend = Inline(1)
    else:
        backend = LocalPool(workers)
    try:
        res = find(ref, spec, backend=backend, bar=True)
    except KeyboardInterrupt:
        stop_now(backend)  # the running trials end now, not when they would have finished
        print("decart walk: interrupted", file=sys.stderr)
        return 130
    finally:
        backend.close()
    if args.json:
        print_json(res.to_json())
        return 0
    print(f"{'value':>8} {'pass':>4} {'steady [m/s]':>12} {'wall [s]':>8}  reason")
    for t in res.trials:
        steady = "-" if t["steady_speed_mps"] is None else f"{t['steady_speed_mps']:.3f}"
        print(f"{t['value']:8g} {'yes' if t['success'] else 'no':>4} {steady:>12} {t['wall_s']:8.1f}  {t['reason']}")
    found = "none" if res.found is None else f"{res.found:g} {res.unit}"
    what = "max speed" if spec.kind == "max-speed" else f"max {spec.direction} push at {spec.speed_mps:g} m/s"
    lo, hi = res.bracket
    print(f"{ref.label()} {what} on {terrain}: {found} (bracket {lo} .. {hi} {res.unit}, resolution "
          f"{res.resolution:g} {res.unit}, {len(res.trials)} trials of {spec.length_s:g} s, {res.elapsed_s:.1f} s "
          f"on {res.workers} {res.backend} workers)")
    print(f"limited by: {res.limited_by}")
    if res.non_monotone:
        print(f"not monotone: passed above the first failure at {', '.join(f'{v:g}' for v in res.non_monotone)}")
    return 0
