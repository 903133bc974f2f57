"""``decart study``: FAST of DecARt and DecARt-S over a grid, a quasi-random sample or catalogue actuators.

Examples::

    decart study --vary leg_length_motor.velocity=8:32:4 --vary leg_pitch_motor.effort=60:240:4 -o out/
    decart study --sample thigh_mass=0.2:1.5 --sample shin_mass=0.2:1.5 --n 32 -o out/ --workers 2
    decart study --actuator leg_pitch_motor=g1_hip_pitch,gr1t2_hip_pitch -o out/ --plot --json

Writes ``DIR/results.parquet`` (one row per point; re-running the same command computes only the
missing points). Runs on a local process pool (``--jobs N``, default the CPU count), on an embedded
Dask LocalCluster (``--workers N``) or on a running Dask cluster (``--scheduler ADDRESS``).
Exit status: 0 done, 2 invalid arguments, 130 interrupted (finished rows kept).
"""

from __future__ import annotations

import argparse
import sys

from ._common import add_design_arg, design_of, print_json


def add_execution_args(p: argparse.ArgumentParser) -> None:
    """``-o``, ``--workers``, ``--scheduler``, ``--jobs``, ``--param``, ``--json`` (shared with optimize)."""
    add_design_arg(p)
    p.add_argument("-o", "--out", metavar="DIR", help="results directory (required)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", metavar="N", type=int, help="start an embedded Dask LocalCluster of N workers")
    g.add_argument("--scheduler", metavar="ADDRESS", help="run on a running Dask cluster (tcp://HOST:PORT)")
    g.add_argument("--jobs", metavar="N", type=int, help="local process pool size (default: the CPU count)")
    p.add_argument("--param", metavar="NAME=VALUE", action="append", default=[],
                   help="override a FastParams field for every point (as in `decart fast`)")
    p.add_argument("--json", action="store_true", help="print one JSON summary object on stdout")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``study`` subcommand."""
    p = sub.add_parser("study", help="FAST maps over design keys and catalogue actuators", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--vary", metavar="KEY=LO:HI:N", action="append", default=[], help="grid axis (repeatable)")
    p.add_argument("--sample", metavar="KEY=LO:HI", action="append", default=[],
                   help="quasi-random key (repeatable; with --n)")
    p.add_argument("--n", metavar="N", type=int, default=0, help="number of quasi-random samples")
    p.add_argument("--method", choices=("sobol", "halton"), default="sobol", help="quasi-random sequence")
    p.add_argument("--seed", type=int, default=0, help="scrambling seed of the sequence")
    p.add_argument("--actuator", metavar="MOTOR=A,B,...", action="append", default=[],
                   help="catalogue actuators a motor takes in turn (repeatable; `decart study --list-actuators`)")
    p.add_argument("--list-actuators", action="store_true", help="print the actuator catalogue and exit")
    add_execution_args(p)
    p.add_argument("--no-warm-start", action="store_true", help="start every FAST search cold (same results)")
    p.add_argument("--batch", metavar="N", type=int, help="points per task (default: automatic)")
    p.add_argument("--overwrite", action="store_true", help="drop stored rows of another study in DIR")
    p.add_argument("--plot", action="store_true", help="write PNG maps next to results.parquet")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the study and print the summary (JSON with ``--json``)."""
    from ..errors import InvalidInput
    from ..fast import FastParams
    from ..study import StudyInterrupted, make_backend, run_study, space_from_args

    if args.list_actuators:
        from ..actuators import load_catalogue

        for a in load_catalogue().values():
            print(f"{a.name:26s} {a.torque_nm:8.2f} N·m {a.torque_kind:11s} {a.speed_radps:7.2f} rad/s "
                  f"{'-' if a.mass_kg is None else f'{a.mass_kg:.3f}':>6} kg  {a.label}")
        return 0
    if not args.out:
        raise InvalidInput("-o DIR is required (the results directory)")
    space = space_from_args(args.vary, args.sample, args.actuator, args.n, args.method, args.seed)
    params = FastParams.from_items(args.param)
    base = design_of(args)
    if args.batch is not None and not 1 <= args.batch <= 1000:
        raise InvalidInput(f"--batch {args.batch}: out of range; valid range [1, 1000]")
    if args.plot:
        from ..study.plot import require_matplotlib

        require_matplotlib()
    backend = make_backend(args.scheduler, args.workers, args.jobs)
    try:
        summary = run_study(space, args.out, base=base, params=params, backend=backend,
                            warm=not args.no_warm_start, batch_size=args.batch, progress=True,
                            overwrite=args.overwrite)
    except StudyInterrupted as exc:
        print(f"decart study: {exc}", file=sys.stderr)
        if args.json:
            print_json(exc.summary.to_dict())
        return 130
    finally:
        backend.close()
    if args.plot:
        from ..study.plot import plot_study

        written = plot_study(summary.results, space.columns)
        summary = type(summary)(**{**summary.__dict__, "extra": {"plots": [str(p) for p in written]}})
    if args.json:
        print_json(summary.to_dict())
    else:
        d = summary.to_dict()
        print(f"{d['points']} points: {d['computed']} computed, {d['reused']} reused, {d['invalid']} invalid, "
              f"{d['elapsed_s']:.1f} s -> {d['results']}")
        if d["best"]:
            print("largest DecARt-S/DecARt ratio: " + ", ".join(f"{k}={v}" for k, v in d["best"].items()))
        for p in d.get("plots", []):
            print(f"wrote {p}")
    return 0
