"""The output folder of an evaluation tool: results.json, table.md and, if given, one plot."""
from __future__ import annotations

import json
import os
from typing import Callable


def write_report(out: str, res: dict, table: str,
                 plot: Callable[[dict, str], None] | None = None, plot_name: str = "") -> None:
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(res, f, indent=1)
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write(table)
    if plot is not None:
        plot(res, os.path.join(out, plot_name))
