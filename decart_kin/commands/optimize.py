r"""``decart optimize``: the best DecARt leg for a budget, with Optuna over design keys and catalogue actuators.

Examples::

    decart optimize --space leg_pitch_motor.effort=60:240 --space hip_link_mass=1:4 --trials 40 -o opt/
    decart optimize --space leg_pitch_motor=g1_hip_pitch,gr1t2_hip_pitch --space thigh_mass=0.2:1 \\
        --objective fast --max-mass 7.5 --trials 30 -o opt2/ --workers 2 --json

``--objective pareto`` (default) minimises FAST of DecARt and the leg mass together; ``--objective fast``
minimises FAST alone under ``--max-mass KG`` (leg mass) and/or ``--max-torque NM`` (leg-pitch +
leg-length motor torque). Trials run in parallel on the same pools as ``decart study``; every point
is a row of ``DIR/results.parquet`` and the Optuna study is ``DIR/optuna.db``: re-running the same
command continues it up to ``--trials``. Exit status: 0 done, 2 invalid arguments, 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys

from ._common import design_of, finite_float, print_json
from .study import add_execution_args


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``optimize`` subcommand."""
    p = sub.add_parser("optimize", help="Optuna search for the fastest / lightest leg", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--space", metavar="KEY=LO:HI|MOTOR=A,B", action="append", default=[],
                   help="a design key's range or a motor's catalogue actuators (repeatable)")
    p.add_argument("--trials", metavar="N", type=int, required=True, help="number of trials in total")
    p.add_argument("--objective", choices=("pareto", "fast"), default="pareto",
                   help="pareto: FAST and leg mass; fast: FAST under the budgets")
    p.add_argument("--max-mass", metavar="KG", type=finite_float, help="leg mass budget [kg] (--objective fast)")
    p.add_argument("--max-torque", metavar="NM", type=finite_float,
                   help="leg-pitch + leg-length motor torque budget [N·m] (--objective fast)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed")
    p.add_argument("--plot", action="store_true", help="write DIR/pareto.png")
    add_execution_args(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run or continue the optimisation and print its summary."""
    from ..errors import InvalidInput
    from ..fast import FastParams
    from ..study import make_backend
    from ..study.optimize import parse_space, run_optimize

    if not args.out:
        raise InvalidInput("-o DIR is required (the results directory)")
    space = parse_space(args.space)
    params = FastParams.from_items(args.param)
    base = design_of(args)
    if args.plot:
        from ..study.plot import require_matplotlib

        require_matplotlib()
    backend = make_backend(args.scheduler, args.workers, args.jobs)
    try:
        summary = run_optimize(space, args.trials, args.out, objective=args.objective, max_mass_kg=args.max_mass,
                               max_torque_nm=args.max_torque, base=base, params=params, backend=backend,
                               seed=args.seed, progress=True)
    except KeyboardInterrupt:
        print("decart optimize: interrupted; the finished trials are stored, re-run the same command to continue",
              file=sys.stderr)
        return 130
    finally:
        backend.close()
    d = summary.to_dict()
    if args.plot:
        import pyarrow.parquet as pq

        from ..study.plot import plot_pareto

        path = plot_pareto(pq.read_table(summary.results).to_pylist(), args.out.rstrip("/") + "/pareto.png")
        d["plots"] = [str(path)]
    if args.json:
        print_json(d)
    else:
        print(f"{d['trials']} trials ({d['complete']} complete, {d['failed']} failed), {d['computed']} computed, "
              f"{d['reused']} reused, {d['elapsed_s']:.1f} s -> {d['results']}")
        for b in d["best"]:
            print("best: " + ", ".join(f"{k}={v}" for k, v in b.items()))
        for p in d.get("plots", []):
            print(f"wrote {p}")
    return 0
