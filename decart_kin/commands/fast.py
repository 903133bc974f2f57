"""``decart fast``: FAST, the Fastest Achievable Swing Time of a leg (DECART.md §6; docs/fast.md).

Either the DecARt leg of a design (``--design``, default the shipped one), its serial twin DecARt-S
(``--serial``), or a leg of any URDF (``--urdf`` with ``--foot-frame``, ``--hip-pitch-joint`` and
``--leg-joints``; every other joint is locked at zero). ``--param NAME=VALUE`` overrides a FastParams
field (e.g. ``--param foot_kp=400``). Exit status: 0 when FAST was found, 1 when no duration in the
search bounds passes (the JSON is still printed), 2 on invalid input.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import InvalidInput
from ._common import add_design_arg, design_of, print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``fast`` subcommand to the CLI's subparsers."""
    p = sub.add_parser("fast", help="FAST: fastest achievable swing time of a leg", description=__doc__,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_design_arg(p)
    p.add_argument("--serial", action="store_true", help="the DecARt-S twin of the design")
    p.add_argument("--urdf", metavar="PATH", help="any URDF (or MJCF) file instead of a design")
    p.add_argument("--foot-frame", metavar="F", help="with --urdf: the foot frame (its origin is the foot point)")
    p.add_argument("--hip-pitch-joint", metavar="J", help="with --urdf: the joint the leg swings about")
    p.add_argument("--leg-joints", metavar="A,B,...", help="with --urdf: comma-separated joints left free")
    p.add_argument("--knee-joint", metavar="K", help="with --urdf: the joint that changes the leg length "
                   "(default: the one leg joint named like 'knee')")
    p.add_argument("--param", metavar="NAME=VALUE", action="append", default=[],
                   help="override a FastParams field (repeatable)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png",
                   help="save the chart that explains the limit (each joint's torque and speed against its limits, "
                        "the foot velocity error against its bound; fastest pass vs first fail)")
    p.set_defaults(func=run)


class _Bar:
    def __init__(self, width: int = 30):
        self.width = width

    def __call__(self, fraction: float, message: str) -> None:
        n = int(round(fraction * self.width))
        stream = sys.stderr
        stream.write(f"\r[{'#' * n}{'.' * (self.width - n)}] {fraction * 100:3.0f}% {message[:60]:<60}")
        if fraction >= 1.0:
            stream.write("\n")
        stream.flush()


def run(args: argparse.Namespace) -> int:
    """Run ``decart fast`` with parsed arguments; returns the exit status."""
    from ..fast import FastParams, fast_for_design, fast_for_urdf

    params = FastParams.from_items(args.param)
    if args.plot and not args.plot.lower().endswith(".png"):
        raise InvalidInput(f"plot file {args.plot!r} must end in .png")
    progress = None if args.json else _Bar()
    urdf_only = {"--foot-frame": args.foot_frame, "--hip-pitch-joint": args.hip_pitch_joint,
                 "--leg-joints": args.leg_joints, "--knee-joint": args.knee_joint}
    if args.urdf:
        if args.design or args.serial:
            raise InvalidInput("--urdf cannot be combined with --design or --serial")
        missing = [k for k in ("--foot-frame", "--hip-pitch-joint", "--leg-joints") if not urdf_only[k]]
        if missing:
            raise InvalidInput(f"--urdf needs {', '.join(missing)}")
        joints = [s.strip() for s in args.leg_joints.split(",") if s.strip()]
        res = fast_for_urdf(args.urdf, args.foot_frame, args.hip_pitch_joint, joints, args.knee_joint,
                            params=params, progress=progress)
    else:
        given = [k for k, v in urdf_only.items() if v]
        if given:
            raise InvalidInput(f"{', '.join(given)} only apply with --urdf")
        res = fast_for_design(design_of(args), serial=args.serial, params=params, progress=progress)
    if args.plot:
        from ..fast.plot import plot_limits

        plot_limits([res], args.plot)
    if args.json:
        print_json(res.to_dict())
    else:
        _table(res)
        if args.plot:
            print(f"wrote {args.plot}")
    if res.fast_s is None:
        print(f"decart fast: {res.message}", file=sys.stderr)
        return 1
    return 0


def _table(res) -> None:
    print(f"{'T [s]':>7} {'pass':>4} {'max |dv| [m/s]':>14} {'end err [mm]':>12}  reason")
    for t in res.trials:
        end = "-" if t.end_error_m is None else f"{t.end_error_m * 1000:.1f}"
        print(f"{t.duration_s:7.3f} {'yes' if t.passed else 'no':>4} {t.worst_velocity_error_mps:14.3f} {end:>12}  "
              f"{t.reason}")
    lim = res.limiting
    fast = "none" if res.fast_s is None else f"{res.fast_s:.3f} s"
    vel = "-" if res.walking_velocity_mps is None else f"{res.walking_velocity_mps:.2f} m/s"
    print(f"{res.leg}: FAST {fast}  L {res.swing_length_m:.3f} m  apex {res.apex_m:.3f} m  walking velocity {vel}")
    b = res.bound
    if b is not None:
        bound = "none (gravity alone exceeds a limit)" if res.fast_bound_s is None else f"{res.fast_bound_s:.4f} s"
        ratio = "" if res.fast_over_bound is None else f"  FAST/bound {res.fast_over_bound:.3f}"
        where = "" if b.at_tau is None else f" at t/T = {b.at_tau:.2f}"
        by = ", ".join(b.active) if b.active else (b.joint or "")
        print(f"bound (controller-free, reference by inverse dynamics): {bound}{ratio}  "
              f"set by {b.kind} {by}{where}".rstrip())
        floor = "-" if res.floor_s is None else f"{res.floor_s:.3f} s"
        print(f"search floor {floor}: every duration from it up to FAST failed"
              + ("; the scan was capped (bisection above it)" if res.scan_capped else ""))
    if res.non_monotone:
        pairs = ", ".join(f"{a:.3f} passes / {b_:.3f} fails" for a, b_ in res.non_monotone)
        print(f"non-monotone pairs: {pairs}")
    if lim.joint and lim.first_s is not None and lim.trial_duration_s is not None:
        print(f"limiting: {lim.kind} of {lim.joint} from t = {lim.first_s:.3f} s "
              f"({lim.steps} steps) in the {lim.trial_duration_s:.3f} s trial")
    else:
        print(f"limiting: {lim.trial}")
    if res.max_loop_residual_m is not None:
        print(f"loops: {res.model.constraints} constraint(s), max residual {res.max_loop_residual_m:.2e} m")
