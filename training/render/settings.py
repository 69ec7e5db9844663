"""Cycles settings of a render run (shared by the driver and the Blender script)."""
from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class RenderSettings:
    # 32 samples straight at 320 x 240: Monte Carlo noise 1.75 8-bit levels, below the sensor
    # noise added afterwards; 640 x 480 at 8 samples costs as much and is noisier (README "Speed").
    samples: int = 32
    supersample: bool = False  # render 640 x 480 and downsample 2 x 2 instead
    max_bounces: int = 4       # diffuse/glossy/transmission 2 each, caustics off
    threads: int = 1           # Cycles threads: 1 leaves the other core to builds
    views: int = 4             # camera views per settled pile

    def cli(self) -> list[str]:
        args = ["--samples", str(self.samples), "--max-bounces", str(self.max_bounces),
                "--threads", str(self.threads), "--views", str(self.views)]
        return args + (["--supersample"] if self.supersample else [])


def add_arguments(ap) -> None:
    d = RenderSettings()
    ap.add_argument("--samples", type=int, default=d.samples, help="Cycles samples per pixel")
    ap.add_argument("--supersample", action="store_true",
                    help="render 640x480 and downsample 2x2 (default: render 320x240 directly)")
    ap.add_argument("--max-bounces", type=int, default=d.max_bounces)
    ap.add_argument("--threads", type=int, default=d.threads, help="Cycles render threads")
    ap.add_argument("--views", type=int, default=d.views, help="camera views per scene")


def from_args(args) -> RenderSettings:
    if args.samples < 1 or args.threads < 1 or args.views < 1 or args.max_bounces < 0:
        raise ValueError("samples, threads and views must be >= 1, max-bounces >= 0")
    return RenderSettings(samples=args.samples, supersample=args.supersample,
                          max_bounces=args.max_bounces, threads=args.threads, views=args.views)
