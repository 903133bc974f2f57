"""Pictures of a recorded walk (``decart walk --record FILE.npz``): filmstrip, speed and ALIP state, footsteps.

Usage::

    python -m decart_kin.cli walk --speed 1.2 --duration 10 --record out/fastest.npz
    python examples/walk_figures.py out/fastest.npz --out docs [--prefix walk] [--frames 8]

Writes ``PREFIX_filmstrip.png`` (the plant rebuilt from the record's robot, design, terrain and seed, and
rendered by MuJoCo offscreen at evenly spaced times of the run's second half, seen from the side, the
camera following the torso), ``PREFIX_speed_alip.png`` (the torso's forward speed, a 0.2 s moving
average of the recorded positions, against the commanded ramp; the ALIP state: CoM relative to the
stance contact and the axis momentum, per axis) and ``PREFIX_footsteps.png`` (touch-down points and
foot outlines from above, with the CoM's path). Needs matplotlib; rendering uses EGL (``MUJOCO_GL``).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


def _plant(rec):
    """The recorded run's plant (MjModel) and the robot, rebuilt from the record's metadata."""
    import mujoco

    from decart_kin.walk.config import RobotRef, Terrain
    from decart_kin.walk.terrain import add_ground

    ref = RobotRef(name=rec.robot, design_toml=rec.meta.get("design") if rec.robot != "g1" else None)
    robot = ref.build()
    spec = robot.spec()
    add_ground(spec, Terrain.parse(rec.meta["config"]["terrain"]), rec.seed, friction=robot.friction)
    model = spec.compile()
    return model, mujoco.MjData(model), robot, ref


def filmstrip(rec, path: Path, frames: int = 8, width: int = 320, height: int = 400) -> Path:
    """Side views of the walk at ``frames`` evenly spaced times of its second half, side by side."""
    import matplotlib.pyplot as plt
    import mujoco

    model, data, _robot, ref = _plant(rec)
    t, qpos = rec.arrays["t"], rec.arrays["qpos"]
    times = np.linspace(t[len(t) // 2], t[-1], frames)
    renderer = mujoco.Renderer(model, height, width)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.azimuth, cam.elevation, cam.distance = 90.0, -8.0, 2.4
    fig, axes = plt.subplots(1, frames, figsize=(1.6 * frames, 2.3), dpi=150)
    for ax, ti in zip(np.atleast_1d(axes), times, strict=True):
        k = int(np.argmin(np.abs(t - ti)))
        data.qpos[:] = qpos[k]
        mujoco.mj_forward(model, data)
        cam.lookat[:] = [qpos[k][0], qpos[k][1], 0.55]
        renderer.update_scene(data, camera=cam)
        ax.imshow(renderer.render())
        ax.set_axis_off()
        ax.set_title(f"t = {t[k]:.2f} s\nx = {qpos[k][0]:.2f} m", fontsize=7)
    renderer.close()
    res = rec.meta["result"]
    steady = "-" if res.get("steady_speed_mps") is None else f"{res['steady_speed_mps']:.2f}"
    fig.suptitle(f"{ref.label()} at {rec.meta['config']['speed_mps']:g} m/s commanded on "
                 f"{rec.meta['config']['terrain']} (seed {rec.seed}, timestep {rec.timestep_s:g} s): "
                 f"{'walked' if res['walked'] else 'fell'}, steady speed "
                 f"{steady} m/s",
                 fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def speed_alip(rec, path: Path, window_s: float = 0.2) -> Path:
    """Forward speed against the command, and the ALIP state (c, l) per axis, over time."""
    import matplotlib.pyplot as plt

    t, x = rec.arrays["t"], rec.arrays["torso_pos"][:, 0]
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    n = max(1, int(round(window_s / dt)))
    speed = (x[n:] - x[:-n]) / (t[n:] - t[:-n]) if len(t) > n else np.zeros(0)
    ts = (t[n:] + t[:-n]) / 2 if len(t) > n else np.zeros(0)
    alip = rec.arrays["alip"]
    fig, ax = plt.subplots(3, 1, figsize=(7, 6.5), dpi=130, sharex=True)
    ax[0].plot(ts, speed, label=f"torso forward speed ({window_s:g} s average)")
    ax[0].plot(t, rec.arrays["speed_cmd"], "--", label="commanded (ramp)")
    ax[0].set_ylabel("speed [m/s]")
    ax[0].legend(fontsize=7)
    ax[1].plot(t, alip[:, 0], label="c_x (sagittal)")
    ax[1].plot(t, alip[:, 1], label="c_y (lateral)")
    ax[1].set_ylabel("CoM - contact [m]")
    ax[1].legend(fontsize=7)
    ax[2].plot(t, alip[:, 2], label="l_x (sagittal: L_y)")
    ax[2].plot(t, alip[:, 3], label="l_y (lateral: -L_x)")
    ax[2].set_ylabel("axis momentum [kg m²/s]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(fontsize=7)
    fig.suptitle(f"{rec.robot}: speed and ALIP state (seed {rec.seed})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def footsteps(rec, path: Path) -> Path:
    """Touch-down points with the feet's outlines, seen from above, and the CoM's path."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    _m, _d, robot, ref = _plant(rec)
    hx, hy = robot.foot_half_size
    steps = rec.arrays["footsteps"].reshape(-1, 3)
    com = rec.arrays["com"]
    fig, ax = plt.subplots(figsize=(10, 3.4), dpi=130)
    for k, (x, y, _z) in enumerate(steps):
        ax.add_patch(Rectangle((x - hx, y - hy), 2 * hx, 2 * hy, fill=False, lw=0.8,
                               color="tab:blue" if k % 2 == 0 else "tab:orange"))
        ax.plot(x, y, ".", color="k", ms=2)
        if k % 5 == 0:
            ax.annotate(str(k), (x, y), fontsize=5, xytext=(0, 4), textcoords="offset points")
    ax.plot(com[:, 0], com[:, 1], lw=0.8, color="tab:green", label="CoM")
    span = float(np.ptp(steps[:, 0])) if len(steps) else 1.0
    stretch = max(1.0, round(span / 3.0))  # y stretched so a long walk stays readable
    ax.set_aspect(stretch)
    ax.set_xlabel("x [m] (forward)")
    ax.set_ylabel("y [m] (left)" + (f", stretched {stretch:g}x" if stretch > 1 else ""))
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"{ref.label()}: {len(steps)} footsteps from above "
                 "(touch-downs in turn blue, orange; every 5th numbered)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    """Read the record and write the three pictures."""
    from decart_kin.walk.record import read_record

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("record")
    ap.add_argument("--out", default="docs")
    ap.add_argument("--prefix", default="walk")
    ap.add_argument("--frames", type=int, default=8)
    args = ap.parse_args(argv)
    rec = read_record(args.record)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for p in (filmstrip(rec, out / f"{args.prefix}_filmstrip.png", frames=args.frames),
              speed_alip(rec, out / f"{args.prefix}_speed_alip.png"),
              footsteps(rec, out / f"{args.prefix}_footsteps.png")):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
