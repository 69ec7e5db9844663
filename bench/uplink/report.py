"""The shaped-uplink experiment's numbers, from edgegrasp-edge's JSON logs (bench/uplink/run_uplink.sh).

  report.py quota LOG --macs M --gmacs G --quota-us Q    the weak board's CFS period (prints µs)
  report.py quota-check FREE CAPPED --macs M --gmacs G --period-us P   encode times, both ways
  report.py scale LOG --macs M --gmacs G                 the edge's --compute-scale for the A72
  report.py scale-check FREE SCALED --macs M --gmacs G --scale S       encode times, both ways
  report.py report OUT --scenes CORNELL_DIR              results.csv, latency.png, scatter.png,
                                                         checks.txt (the AUTO targets)

Latency of a burst: from the first frame's capture to the last frame's answer, on the edge's
monotonic clock (t_capture_us, t_log_us); a burst of 1 is one frame's capture-to-grasp time. A
frame that was lost or timed out counts as a burst that never completed (reported, not averaged).
Warm-up: the bursts holding any of a run's first --warmup frames (camera_seq < warmup) are left
out of every scheme's percentiles alike: AUTO starts each run from its priors and needs about a
second of frames to measure the link, a fixed scheme needs none, and a robot runs for hours.
Accuracy: image-wise top-1 of the server's best grasp against the scene's ground truth (the
rectangle metric of training/detector/metric.py).
"""
from __future__ import annotations

import argparse
import collections
import csv
import json
import pathlib
import re
import statistics
import sys

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from training.detector import grasp as G  # noqa: E402
from training.detector import metric  # noqa: E402


def read_log(path: pathlib.Path) -> list[dict]:
    """The JSON lines of an edge log; a last line cut off (the process stopped mid-write) is left
    out, a bad line anywhere else is an error."""
    lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
    out = []
    for k, line in enumerate(lines):
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            if k != len(lines) - 1:
                raise
    return out


def frames(lines: list[dict]) -> list[dict]:
    return [e for e in lines if e.get("event") == "frame"]


def median_encode_ms(path: str) -> float:
    enc = [f["encode_ms"] for f in frames(read_log(pathlib.Path(path))) if "seq" in f]
    if not enc:
        sys.exit(f"quota: no answered frames in {path}")
    return statistics.median(enc)


def cmd_quota(a) -> None:
    """The CFS period (µs) that makes `quota_us` per period as slow as the A72 estimate."""
    target_ms = a.macs / (a.gmacs * 1e9) * 1e3
    share = median_encode_ms(a.log) / target_ms  # of one core
    print(max(a.quota_us, int(round(a.quota_us / share))))


def cmd_scale(a) -> None:
    """The --compute-scale that makes this machine's encoder as slow as the A72 estimate."""
    target_ms = a.macs / (a.gmacs * 1e9) * 1e3
    print(f"{max(1.0, target_ms / median_encode_ms(a.log)):.2f}")


def cmd_scale_check(a) -> None:
    target_ms = a.macs / (a.gmacs * 1e9) * 1e3
    free, scaled = median_encode_ms(a.free), median_encode_ms(a.scaled)
    print(f"compute scale {a.scale}: encoder median {free:.2f} ms at this machine's speed, "
          f"{scaled:.2f} ms stretched; Cortex-A72 estimate {target_ms:.1f} ms "
          f"({a.macs / 1e6:.1f} M MAC at {a.gmacs:g} GMAC/s)")


def cmd_quota_check(a) -> None:
    target_ms = a.macs / (a.gmacs * 1e9) * 1e3
    free, capped = median_encode_ms(a.free), median_encode_ms(a.capped)
    print(f"quota 1000 us per {a.period_us} us period ({100000 / a.period_us:.1f} % of a core): "
          f"encoder median {free:.2f} ms unconstrained, {capped:.2f} ms under the quota; "
          f"Cortex-A72 estimate {target_ms:.1f} ms ({a.macs / 1e6:.1f} M MAC at {a.gmacs:g} GMAC/s)")


def percentile(values: list[float], p: float) -> float:
    s = sorted(values)
    if not s:
        return float("nan")
    k = (len(s) - 1) * p / 100.0
    lo, hi = int(k), min(int(k) + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


def load_truths(scenes: pathlib.Path) -> list[list]:
    truths = []
    for img in sorted(scenes.glob("pcd*r.png")):
        stem = img.name[: -len("r.png")]
        corners = G.parse_cornell_text((scenes / f"{stem}cpos.txt").read_text())
        truths.append(G.corners_to_grasps(corners))
    return truths


def summarise(log: list[dict], truths: list, warmup: int = 0) -> dict:
    fs = frames(log)
    bursts = collections.defaultdict(list)
    for f in fs:
        bursts[f.get("burst", 0)].append(f)
    lat, incomplete = [], 0
    for members in bursts.values():
        if any(m["camera_seq"] < warmup for m in members):
            continue
        if not all("seq" in m for m in members):
            incomplete += 1
            continue
        lat.append((max(m["t_log_us"] for m in members) - min(m["t_capture_us"] for m in members)) / 1e3)
    answered = [f for f in fs if "seq" in f]
    correct = 0
    for f in answered:
        if "best_px" not in f:
            continue
        b = f["best_px"]
        pred = [b["cx"], b["cy"], b["width"], b["height"], b["angle"]]
        if metric.grasp_correct(pred, truths[f["camera_seq"] % len(truths)]):
            correct += 1
    options = collections.Counter(f["option"] for f in answered if not f.get("probe"))
    ineligible = sum(1 for f in answered
                     if not f["decision"]["options"][f["decision"]["option"]]["eligible"]
                     and f["decision"]["reason"] != "fallback")
    return {
        "frames": len(fs), "answered": len(answered), "bursts": len(bursts),
        "incomplete_bursts": incomplete,
        "p50_ms": percentile(lat, 50), "p99_ms": percentile(lat, 99),
        "bytes": statistics.mean(f["bytes"] for f in answered) if answered else float("nan"),
        "top1": correct / len(answered) if answered else float("nan"),
        "options": dict(options), "ineligible_picks": ineligible,
        # The options AUTO could choose in this run: eligible in some decision with the link up.
        "choosable": sorted({o["name"] for f in answered if f["decision"]["link_up"]
                             for o in f["decision"]["options"] if o["eligible"]}),
    }


RUN = re.compile(r"r(?P<rate>[0-9.]+)_(?P<scheme>[a-z0-9]+)_b(?P<burst>\d+)\.jsonl")


def cmd_report(a) -> None:
    out = pathlib.Path(a.out)
    truths = load_truths(pathlib.Path(a.scenes))
    rows = []
    for p in sorted((out / "runs").glob("r*_b*.jsonl")):
        m = RUN.fullmatch(p.name)
        if not m:
            continue
        s = summarise(read_log(p), truths, a.warmup)
        rows.append({"rate_mbit": float(m["rate"]), "scheme": m["scheme"], "burst": int(m["burst"]), **s})
    rows.sort(key=lambda r: (r["burst"], r["scheme"], r["rate_mbit"]))
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["rate_mbit", "scheme", "burst", "frames", "answered", "incomplete_bursts",
                    "p50_ms", "p99_ms", "bytes_per_frame", "top1", "auto_options"])
        for r in rows:
            w.writerow([r["rate_mbit"], r["scheme"], r["burst"], r["frames"], r["answered"],
                        r["incomplete_bursts"], f"{r['p50_ms']:.1f}", f"{r['p99_ms']:.1f}",
                        f"{r['bytes']:.0f}", f"{r['top1']:.3f}",
                        ";".join(f"{k}:{v}" for k, v in sorted(r["options"].items()))
                        if r["scheme"] == "auto" else ""])
    checks = []
    by = {(r["rate_mbit"], r["scheme"], r["burst"]): r for r in rows}
    rates = sorted({r["rate_mbit"] for r in rows})
    for b in sorted({r["burst"] for r in rows}):
        for rate in rates:
            fixed = [r for (rt, s, bb), r in by.items() if rt == rate and bb == b and s != "auto"
                     and r["incomplete_bursts"] == 0]
            auto = by.get((rate, "auto", b))
            if not fixed or auto is None:
                continue
            best = min(fixed, key=lambda r: r["p50_ms"])
            ratio = auto["p50_ms"] / best["p50_ms"]
            # AUTO's own options: one codec point (HELLO names one model), the JPEG qualities, RAW,
            # LOCAL, less those below the accuracy margin. The target is judged against the best of
            # them; the best of every fixed scheme is printed beside it.
            own = [r for r in fixed if r["scheme"] in auto["choosable"]]
            best_own = min(own, key=lambda r: r["p50_ms"]) if own else best
            ratio_own = auto["p50_ms"] / best_own["p50_ms"]
            checks.append(f"burst {b}, {rate:g} Mbit/s: AUTO p50 {auto['p50_ms']:.1f} ms vs best of "
                          f"its options {best_own['scheme']} {best_own['p50_ms']:.1f} ms = "
                          f"{ratio_own:.2f}x ({'met' if ratio_own <= 1.10 else 'NOT met'}: <= 1.10); "
                          f"best of all fixed {best['scheme']} {best['p50_ms']:.1f} ms = {ratio:.2f}x; "
                          f"AUTO used {auto['options']}; ineligible picks {auto['ineligible_picks']}")
    for b in sorted({r["burst"] for r in rows}):
        raw, lat = by.get((2.0, "raw", b)), [r for (rt, s, bb), r in by.items()
                                             if rt == 2.0 and bb == b and s.startswith("latent")]
        if raw and lat:
            best = min(lat, key=lambda r: r["p50_ms"])
            checks.append(f"burst {b}, 2 Mbit/s: RAW p50 {raw['p50_ms']:.1f} ms / best LATENT "
                          f"({best['scheme']}) {best['p50_ms']:.1f} ms = "
                          f"{raw['p50_ms'] / best['p50_ms']:.1f}x (target >= 5x)")
    change = out / "runs" / "change.jsonl"
    if change.exists() and (out / "change_at_us.txt").exists():
        t0 = int((out / "change_at_us.txt").read_text())
        fs = [f for f in frames(read_log(change)) if "seq" in f]
        before = [f for f in fs if f["t_capture_us"] < t0]
        after = [f for f in fs if f["t_capture_us"] >= t0]
        best2 = min((r for (rt, s, bb), r in by.items() if rt == 2.0 and bb == 1 and s != "auto"
                     and r["incomplete_bursts"] == 0), key=lambda r: r["p50_ms"], default=None)
        cur_before = before[-1]["decision"]["options"][before[-1]["decision"]["current"]]["name"] if before else "?"
        follow = None
        for f in after:
            d = f["decision"]
            if d["options"][d["current"]]["name"] != cur_before:
                follow = (f["t_capture_us"] - t0) / 1e6
                name = d["options"][d["current"]]["name"]
                break
        if follow is None:
            checks.append(f"rate change 50 -> 2 Mbit/s: AUTO stayed on {cur_before} (best fixed at 2 "
                          f"Mbit/s: {best2['scheme'] if best2 else '?'})")
        else:
            checks.append(f"rate change 50 -> 2 Mbit/s: AUTO moved {cur_before} -> {name} after "
                          f"{follow:.2f} s ({'met' if follow <= 2.0 else 'NOT met'}: <= 2 s; best fixed "
                          f"at 2 Mbit/s: {best2['scheme'] if best2 else '?'})")
    (out / "checks.txt").write_text("\n".join(checks) + "\n")
    print("\n".join(checks))
    plot(rows, out)


def plot(rows: list[dict], out: pathlib.Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bursts = sorted({r["burst"] for r in rows})
    schemes = sorted({r["scheme"] for r in rows})
    colour = {s: plt.get_cmap("tab10")(i % 10) for i, s in enumerate(schemes)}  # same in every plot
    fig, axes = plt.subplots(1, len(bursts), figsize=(5 * len(bursts), 4), squeeze=False)
    for ax, b in zip(axes[0], bursts):
        for scheme in schemes:
            pts = sorted((r["rate_mbit"], r["p50_ms"]) for r in rows
                         if r["burst"] == b and r["scheme"] == scheme and r["incomplete_bursts"] == 0)
            if pts:
                ax.plot(*zip(*pts), marker="o", label=scheme, color=colour[scheme],
                        lw=2.5 if scheme == "auto" else 1.2)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("uplink (Mbit/s)")
        ax.set_ylabel(f"p50 latency of a burst of {b} (ms)")
        ax.set_title(f"burst {b}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "latency.png", dpi=110)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for scheme in schemes:
        pts = [(r["p50_ms"], r["top1"]) for r in rows if r["scheme"] == scheme and r["burst"] == 1
               and r["incomplete_bursts"] == 0]
        if pts:
            ax.scatter(*zip(*pts), label=scheme, s=18, color=colour[scheme])
    ax.set_xscale("log")
    ax.set_xlabel("p50 latency, burst 1 (ms)")
    ax.set_ylabel("image-wise top-1 of the best grasp")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "scatter.png", dpi=110)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("quota")
    q.add_argument("log")
    q.add_argument("--macs", type=float, required=True)
    q.add_argument("--gmacs", type=float, required=True)
    q.add_argument("--quota-us", type=int, required=True)
    c = sub.add_parser("quota-check")
    c.add_argument("free")
    c.add_argument("capped")
    c.add_argument("--macs", type=float, required=True)
    c.add_argument("--gmacs", type=float, required=True)
    c.add_argument("--period-us", type=int, required=True)
    k = sub.add_parser("scale")
    k.add_argument("log")
    k.add_argument("--macs", type=float, required=True)
    k.add_argument("--gmacs", type=float, required=True)
    kc = sub.add_parser("scale-check")
    kc.add_argument("free")
    kc.add_argument("scaled")
    kc.add_argument("--macs", type=float, required=True)
    kc.add_argument("--gmacs", type=float, required=True)
    kc.add_argument("--scale", required=True)
    r = sub.add_parser("report")
    r.add_argument("out")
    r.add_argument("--scenes", required=True)
    r.add_argument("--warmup", type=int, default=0, help="first frames of each run left out")
    a = p.parse_args()
    {"quota": cmd_quota, "quota-check": cmd_quota_check, "scale": cmd_scale,
     "scale-check": cmd_scale_check, "report": cmd_report}[a.cmd](a)


if __name__ == "__main__":
    main()
