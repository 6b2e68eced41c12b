#!/usr/bin/python3
"""Pareto plot of sss-bench's results.json: relative RMS error of the diffuse radiance (worst
channel, object interior pixels) against the time per frame, log-log, one panel per scene.

Left column: the GPU methods (ms per frame, GPU timestamps), one colour per method, each method's
own Pareto front as a line, the front over all GPU methods marked with black rings and numbered,
its settings listed in the panel. Right column:
the CPU references against each other (ms per reference run on the CPU).

usage: plot_bench.py results.json out.png [--scenes a,b]
"""
import argparse
import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402


def log_axes(ax):
    """Log-log axes labelled with plain numbers at 1, 2 and 5 of each decade."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
        axis.set_minor_formatter(NullFormatter())


def pareto(points):
    """Points (ms, err, ...) not dominated by a point that is both faster and more accurate."""
    front, best = [], math.inf
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front


def usable(r):
    e = r["diffuse"]["rel_rms"]
    return r["ms"] is not None and e is not None and e > 0 and math.isfinite(e) and r["ms"] > 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("out")
    ap.add_argument("--scenes", default="")
    a = ap.parse_args()
    with open(a.results) as f:
        res = json.load(f)
    rows = res["rows"]
    scenes = []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    if a.scenes:
        scenes = [s for s in scenes if s in a.scenes.split(",")]
    if not scenes:
        raise SystemExit("plot_bench.py: no rows to plot")

    fig, axes = plt.subplots(len(scenes), 2, figsize=(12, 4.2 * len(scenes)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, sc in enumerate(scenes):
        ax_gpu, ax_cpu = axes[i]
        gpu = [r for r in rows if r["scene"] == sc and r["device"] != "cpu" and r["against"] == "brute" and usable(r)]
        methods = []
        for r in gpu:
            if r["method"] not in methods:
                methods.append(r["method"])
        for k, m in enumerate(methods):
            pts = [(r["ms"], r["diffuse"]["rel_rms"], r["setting"]) for r in gpu if r["method"] == m]
            c = colours[k % len(colours)]
            ax_gpu.scatter([p[0] for p in pts], [p[1] for p in pts], s=14, color=c, alpha=0.6, label=m)
            f = pareto(pts)
            ax_gpu.plot([p[0] for p in f], [p[1] for p in f], "-", color=c, lw=1)
        front = pareto([(r["ms"], r["diffuse"]["rel_rms"], r["method"] + " " + r["setting"]) for r in gpu])
        if front:
            ax_gpu.scatter([p[0] for p in front], [p[1] for p in front], s=60, facecolors="none", edgecolors="k",
                           label="Pareto front")
            # Numbers at the points and the settings listed in a box: full labels next to the
            # points overlapped each other and pushed the layout out of the figure.
            for n, p in enumerate(front, 1):
                ax_gpu.annotate(str(n), (p[0], p[1]), fontsize=7, xytext=(3, 3), textcoords="offset points")
            ax_gpu.text(0.99, 0.02, "\n".join("%d  %s (%.3g ms, %.3g %%)" % (n, p[2], p[0], 100 * p[1])
                                               for n, p in enumerate(front, 1)),
                        transform=ax_gpu.transAxes, ha="right", va="bottom", fontsize=6,
                        bbox=dict(facecolor="white", edgecolor="0.7", alpha=0.85))
        for budget in (0.01, 0.02, 0.05):
            ax_gpu.axhline(budget, color="0.6", lw=0.6, ls=":")
        log_axes(ax_gpu)
        ax_gpu.set_xlabel("GPU ms per frame (%s)" % (res.get("device") or "?"))
        ax_gpu.set_ylabel("relative RMS vs brute (worst channel)")
        ax_gpu.set_title("%s: GPU settings, %dx%d" % (sc, res["width"], res["height"]))
        if methods:
            ax_gpu.legend(fontsize=7, loc="upper right")
        ax_gpu.grid(True, which="both", alpha=0.2)

        cpu = [r for r in rows if r["scene"] == sc and r["device"] == "cpu" and usable(r)]
        groups = []
        for r in cpu:
            g = r["method"] + (" " + r["setting"] if r["method"] != "hierarchical" else "") + " vs " + r["against"]
            if g not in groups:
                groups.append(g)
        for k, g in enumerate(groups):
            pts = [(r["ms"], r["diffuse"]["rel_rms"], r["setting"]) for r in cpu
                   if r["method"] + (" " + r["setting"] if r["method"] != "hierarchical" else "") + " vs " + r["against"] == g]
            pts.sort()
            ax_cpu.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=colours[k % len(colours)], ms=4, label=g)
            for p in pts:
                ax_cpu.annotate(p[2], (p[0], p[1]), fontsize=6, xytext=(3, 3), textcoords="offset points")
        log_axes(ax_cpu)
        ax_cpu.set_xlabel("CPU ms per reference frame")
        ax_cpu.set_ylabel("relative RMS (worst channel)")
        ax_cpu.set_title("%s: CPU references against each other" % sc)
        if groups:
            ax_cpu.legend(fontsize=7)
        ax_cpu.grid(True, which="both", alpha=0.2)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
