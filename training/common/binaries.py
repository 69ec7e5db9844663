"""Where the training scripts find the project's own C++ tools (built by CMake under build/)."""
from __future__ import annotations

import os
import pathlib
import shutil

REPO = pathlib.Path(__file__).resolve().parents[2]


def find_binary(name: str, env_var: str) -> str:
    """$env_var if set; else `name` in a build folder (release first: sanitizer builds are several
    times slower; never the fuzz build); else on PATH. Raises FileNotFoundError naming the fix."""
    env = os.environ.get(env_var)
    if env:
        return env
    builds = sorted((REPO / "build").glob("*/"), key=lambda b: (b.name != "release", b.name))
    for build in builds:
        if build.name == "fuzz":
            continue
        for cand in sorted(build.rglob(name)):
            if cand.is_file() and os.access(cand, os.X_OK):
                return str(cand)
    found = shutil.which(name)
    if found:
        return found
    raise FileNotFoundError(f"{name} not found: build it (cmake target {name}) or set {env_var} "
                            "to its path")
