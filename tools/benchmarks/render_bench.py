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
    a = ap.parse_args()
    scene = ["--scene", a.scene] if a.scene else []
    gaussians = 6
    if a.scene is None:
        with open(os.path.join(ROOT, "assets", "profiles", "skin-gpugems3.json")) as f:
            gaussians = len(json.load(f)["gaussians"])

    pinned = run(a.capture, a.frames, "--irradiance-size", "1024", "--bench-floor", *scene)
    off = run(a.capture, a.frames, "--method", "off", *scene)
    auto = run(a.capture, a.frames, *scene)
    off2 = run(a.capture, a.frames, "--method", "off", *scene)

    passes = {p["name"]: p["median_ms"] for p in pinned["passes"]}
    chain = sum(v for k, v in passes.items() if k.startswith("blur-"))
    copy = next(v for k, v in passes.items() if k.startswith("floor-copy"))
    floor = copy * 2 * gaussians
    frame_pinned = pinned["frame_ms"] - copy  # the floor pass is not part of the frame
    result = {
        "device": pinned["device"],
        "frames_timed": pinned["frames_timed"],
        "passes_1024": passes,
        "blur_chain_ms": chain,
        "floor_copy_ms": copy,
        "floor_ms": floor,
        "chain_over_floor": chain / floor,
        "frame_sss_1024_ms": frame_pinned,
        "frame_sss_auto_ms": auto["frame_ms"],
        "frame_off_ms": off["frame_ms"],
        "frame_off_repeat_ms": off2["frame_ms"],
        "ratio_1024": frame_pinned / off["frame_ms"],
        "ratio_auto": auto["frame_ms"] / off2["frame_ms"],
        "auto_passes": {p["name"]: p["median_ms"] for p in auto["passes"]},
    }
    print(f"device: {result['device']}, 1280x720, {result['frames_timed']} frames timed per configuration")
    print("per-pass median GPU time at --irradiance-size 1024:")
    for k, v in passes.items():
        print(f"  {k:28s} {v:9.2f} ms")
    print(f"blur chain {chain:.2f} ms; floor = copy {copy:.2f} ms x {2 * gaussians} passes = {floor:.2f} ms; "
          f"chain/floor = {chain / floor:.2f} (target <= 2)")
    print(f"frame: SSS 1024 {frame_pinned:.1f} ms, SSS auto {auto['frame_ms']:.1f} ms, off {off['frame_ms']:.1f} / "
          f"{off2['frame_ms']:.1f} ms")
    print(f"SSS on/off ratio: {result['ratio_1024']:.2f} at 1024 (target <= 4), "
          f"{result['ratio_auto']:.2f} at the plan's size (target <= 2.5)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
