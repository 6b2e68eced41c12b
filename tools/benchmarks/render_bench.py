#!/usr/bin/env python3
"""Renderer benchmark (not a test): the default scene at 1280x720 with six Gaussians.

Prints per-pass median GPU times, the blur chain against a floor measured in the same run (a
texelFetch copy of the 1024^2 irradiance texture times the 1-D passes a full-resolution chain
runs: two per Gaussian), and the SSS-on / SSS-off frame ratio at --irradiance-size 1024 and at
the size the plan picks. Targets (issue 2): chain <= 2x floor; ratio <= 4 (1024), <= 2.5 (auto).
Machines are noisy: every ratio is formed from figures of one run.

    tools/benchmarks/render_bench.py [--frames N] [--capture build/bin/skin-capture] [--json OUT]
"""
import argparse
import json
import statistics
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run(capture, frames, *args):
    cmd = [capture, "--size", "1280x720", "--bench", str(frames), "--json", *args]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out[out.index("{"):])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--capture", default=os.path.join(ROOT, "build", "bin", "skin-capture"))
    ap.add_argument("--scene", default=None)
    ap.add_argument("--json", default=None)
    ap.add_argument("--rounds", type=int, default=3, help="repeat the configurations round-robin; report medians")
    a = ap.parse_args()
    scene = ["--scene", a.scene] if a.scene else []
    gaussians = 6
    if a.scene is None:
        with open(os.path.join(ROOT, "assets", "profiles", "skin-gpugems3.json")) as f:
            gaussians = len(json.load(f)["gaussians"])

    rounds = []
    for _ in range(a.rounds):
        # One round: the configurations back to back, so each ratio compares neighbours in time.
        pinned = run(a.capture, a.frames, "--irradiance-size", "1024", "--bench-floor", *scene)
        off = run(a.capture, a.frames, "--method", "off", *scene)
        auto = run(a.capture, a.frames, *scene)
        passes = {p["name"]: p["median_ms"] for p in pinned["passes"]}
        chain = sum(v for k, v in passes.items() if k.startswith("blur-"))
        copy = next(v for k, v in passes.items() if k.startswith("floor-copy"))
        frame_pinned = pinned["frame_ms"] - copy  # the floor pass is not part of the frame
        rounds.append({
            "passes_1024": passes,
            "auto_passes": {p["name"]: p["median_ms"] for p in auto["passes"]},
            "blur_chain_ms": chain,
            "floor_copy_ms": copy,
            "floor_ms": copy * 2 * gaussians,
            "chain_over_floor": chain / (copy * 2 * gaussians),
            "frame_sss_1024_ms": frame_pinned,
            "frame_sss_auto_ms": auto["frame_ms"],
            "frame_off_ms": off["frame_ms"],
            "ratio_1024": frame_pinned / off["frame_ms"],
            "ratio_auto": auto["frame_ms"] / off["frame_ms"],
        })
    keys = [k for k in rounds[0] if not isinstance(rounds[0][k], dict)]
    result = {k: statistics.median(r[k] for r in rounds) for k in keys}
    result["rounds"] = rounds
    result["device"] = pinned["device"]
    result["frames_timed"] = pinned["frames_timed"]
    mid = sorted(rounds, key=lambda r: r["chain_over_floor"])[len(rounds) // 2]
    passes, chain, copy, floor = mid["passes_1024"], mid["blur_chain_ms"], mid["floor_copy_ms"], mid["floor_ms"]
    print(f"device: {result['device']}, 1280x720, {result['frames_timed']} frames timed per configuration, "
          f"{len(rounds)} rounds")
    print("per-pass median GPU time at --irradiance-size 1024 (round with the median chain/floor):")
    for k, v in passes.items():
        print(f"  {k:28s} {v:9.2f} ms")
    print(f"blur chain {chain:.2f} ms; floor = copy {copy:.2f} ms x {2 * gaussians} passes = {floor:.2f} ms")
    for r in rounds:
        print(f"  round: chain/floor {r['chain_over_floor']:.2f}, frame SSS 1024 {r['frame_sss_1024_ms']:.1f} ms, "
              f"SSS auto {r['frame_sss_auto_ms']:.1f} ms, off {r['frame_off_ms']:.1f} ms, ratios "
              f"{r['ratio_1024']:.2f} / {r['ratio_auto']:.2f}")
    print(f"median chain/floor = {result['chain_over_floor']:.2f} (target <= 2)")
    print(f"median SSS on/off ratio: {result['ratio_1024']:.2f} at 1024 (target <= 4), "
          f"{result['ratio_auto']:.2f} at the plan's size (target <= 2.5)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
