#!/usr/bin/env python3
"""Renderer benchmark (not a test): the default scene at 1280x720 with six Gaussians, the head
scan (when ../shared has it) and a triangle-count sweep.

Prints per-pass median GPU times, the blur chain against a floor measured in the same run (a
texelFetch copy of the 1024^2 irradiance texture times the 1-D passes a full-resolution chain
runs: two per Gaussian), and the SSS-on / SSS-off frame ratio at --irradiance-size 1024 and at
the size the plan picks; the same on/off ratio for the head scan at 1280x720 at its plan's size;
and the irradiance pass of a sphere at about 8 k, 65 k and 262 k triangles at the same 512^2
atlas, from the baked surface and rasterised (--no-baked-surface).
Targets (issue 12): bust on/off <= 2.0 at the plan's size, chain/floor <= 1; scan on/off <= 2.0;
irradiance 262 k / 8 k <= 1.5. Machines are noisy: every ratio is formed from figures of one run.

    tools/benchmarks/render_bench.py [--frames N] [--capture build/bin/skin-capture] [--json OUT]
                                     [--rounds R] [--no-scan] [--no-sweep]
"""
import argparse
import json
import statistics
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


SCAN_SCENE = os.path.join(ROOT, "assets", "scenes", "lee-perry-smith.json")
SCAN_MESH = os.path.join(ROOT, "..", "shared", "assets", "lee-perry-smith", "LeePerrySmith.glb")
SWEEP_SEGMENTS = (90, 256, 512)  # make_sphere: segments^2 triangles (8.1 k, 65.5 k, 262 k)


def run(capture, frames, *args, size="1280x720"):
    cmd = [capture, "--size", size, "--bench", str(frames), "--json", *args]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out[out.index("{"):])


def pass_ms(result, prefix):
    return sum(p["median_ms"] for p in result["passes"] if p["name"].startswith(prefix))


def write_json(path, data):
    """--json OUT: the measurements as JSON (nothing without a path)."""
    if path:
        with open(path, "w") as f:
            json.dump(data, f, indent=2)


def sphere_scene(directory, segments):
    """assets/scenes/sphere.json with `segments`, written to `directory` (profile path made absolute)."""
    with open(os.path.join(ROOT, "assets", "scenes", "sphere.json")) as f:
        scene = json.load(f)
    obj = scene["objects"][0]
    obj["mesh"]["segments"] = segments
    obj["material"]["profile"] = os.path.join(ROOT, "assets", "profiles", "skin-gpugems3.json")
    path = os.path.join(directory, f"sphere-{segments}.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--capture", default=os.path.join(ROOT, "build", "bin", "skin-capture"))
    ap.add_argument("--scene", default=None)
    ap.add_argument("--json", default=None)
    ap.add_argument("--rounds", type=int, default=3, help="repeat the configurations round-robin; report medians")
    ap.add_argument("--no-scan", action="store_true", help="leave out the head scan")
    ap.add_argument("--no-sweep", action="store_true", help="leave out the triangle-count sweep")
    a = ap.parse_args()
    scan = not a.no_scan and os.path.exists(SCAN_MESH)
    tmp = tempfile.mkdtemp(prefix="render-bench-")
    spheres = [] if a.no_sweep else [sphere_scene(tmp, n) for n in SWEEP_SEGMENTS]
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
        extra = {}
        if scan:
            scan_on = run(a.capture, a.frames, "--scene", SCAN_SCENE)
            scan_off = run(a.capture, a.frames, "--scene", SCAN_SCENE, "--method", "off")
            extra.update({
                "scan_passes": {p["name"]: p["median_ms"] for p in scan_on["passes"]},
                "scan_frame_sss_ms": scan_on["frame_ms"],
                "scan_frame_off_ms": scan_off["frame_ms"],
                "scan_ratio": scan_on["frame_ms"] / scan_off["frame_ms"],
                "scan_irradiance_ms": pass_ms(scan_on, "irradiance"),
                "scan_blur_chain_ms": pass_ms(scan_on, "blur-"),
            })
        for label, flags in (("baked", []), ("rasterised", ["--no-baked-surface"])):
            irr = []
            for path in spheres:
                r = run(a.capture, a.frames, "--scene", path, "--irradiance-size", "512", *flags, size="320x180")
                irr.append(pass_ms(r, "irradiance"))
            if irr:
                extra[f"sweep_irradiance_{label}_ms"] = irr
                extra[f"sweep_ratio_{label}"] = irr[-1] / irr[0]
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
            **extra,
        })
    keys = [k for k in rounds[0] if isinstance(rounds[0][k], (int, float))]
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
    print(f"median chain/floor = {result['chain_over_floor']:.2f} (target <= 1)")
    print(f"median SSS on/off ratio: {result['ratio_1024']:.2f} at 1024, "
          f"{result['ratio_auto']:.2f} at the plan's size (target <= 2.0)")
    if scan:
        mid = sorted(rounds, key=lambda r: r["scan_ratio"])[len(rounds) // 2]
        print("head scan, 1280x720 at the plan's size, per-pass median GPU time (round with the median ratio):")
        for k, v in mid["scan_passes"].items():
            print(f"  {k:36s} {v:9.2f} ms")
        for r in rounds:
            print(f"  round: scan SSS {r['scan_frame_sss_ms']:.1f} ms (irradiance {r['scan_irradiance_ms']:.1f}, "
                  f"chain {r['scan_blur_chain_ms']:.1f}), off {r['scan_frame_off_ms']:.1f} ms, ratio {r['scan_ratio']:.2f}")
        print(f"median scan SSS on/off ratio = {result['scan_ratio']:.2f} (target <= 2.0)")
    elif not a.no_scan:
        print(f"head scan absent ({SCAN_MESH}): not measured")
    if spheres:
        print("triangle sweep: sphere irradiance pass at 512^2, " +
              ", ".join(f"{n * n / 1000:.1f} k" for n in SWEEP_SEGMENTS) + " triangles")
        for r in rounds:
            for label in ("baked", "rasterised"):
                ms = ", ".join(f"{v:.1f}" for v in r[f"sweep_irradiance_{label}_ms"])
                print(f"  round: {label:10s} {ms} ms, 262k/8k {r[f'sweep_ratio_{label}']:.2f}")
        print(f"median irradiance 262k/8k: baked {result['sweep_ratio_baked']:.2f} (target <= 1.5), "
              f"rasterised {result['sweep_ratio_rasterised']:.2f}")
    write_json(a.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
