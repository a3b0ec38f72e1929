"""``teabot render``: an offscreen (EGL) picture of the tea scene."""

from __future__ import annotations

import argparse
import os

from teabot.cli import EXIT_OK, UsageError, bad_input, output_path, seed_value

DEFAULT_CAMERA = "overview"


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "render",
        help="render the tea scene offscreen to a PNG",
        description="Render the tea scene (seeded layout, after it settles) offscreen with EGL to a PNG file.",
    )
    parser.add_argument("--out", required=True, type=output_path, help="PNG file to write")
    parser.add_argument("--seed", type=seed_value, default=0, help="layout seed (default: 0)")
    parser.add_argument("--camera", default=DEFAULT_CAMERA, help=f"camera of the arena (default: {DEFAULT_CAMERA})")
    parser.add_argument("--width", type=int, default=1280, help="image width in pixels (default: 1280)")
    parser.add_argument("--height", type=int, default=720, help="image height in pixels (default: 720)")
    parser.add_argument(
        "--settle", type=float, default=0.5, help="simulated seconds to let the scene settle first (default: 0.5)"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.out.suffix.lower() != ".png":
        raise UsageError(f"--out must be a .png file, got {str(args.out)!r}")
    from teabot.run.output import UnwritableFolder, check_writable_file, write_atomically

    with bad_input(UnwritableFolder):
        check_writable_file(args.out)
    if not (16 <= args.width <= 1920 and 16 <= args.height <= 1080):
        raise UsageError(f"--width/--height must be within 16..1920 x 16..1080, got {args.width} x {args.height}")
    if not 0 <= args.settle <= 60:
        raise UsageError(f"--settle must be within 0..60 s, got {args.settle}")

    os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen, no display needed (before MuJoCo loads)
    import mujoco
    from PIL import Image

    from teabot.world.env import TeaEnv

    env = TeaEnv(seed=args.seed)
    cameras = [env.model.camera(i).name for i in range(env.model.ncam)]
    if args.camera not in cameras:
        raise UsageError(f"--camera: unknown camera {args.camera!r}; known: {', '.join(cameras)}")
    env.step(round(args.settle / env.model.opt.timestep))
    with mujoco.Renderer(env.model, height=args.height, width=args.width) as renderer:
        renderer.update_scene(env.data, camera=args.camera)
        pixels = renderer.render()
    # Written next to the target and renamed, so that a failure never leaves half a file.
    write_atomically(args.out, lambda temporary: Image.fromarray(pixels).save(temporary, format="PNG"))
    print(f"wrote {args.out} ({args.width} x {args.height}, camera {args.camera}, seed {args.seed})")
    return EXIT_OK
