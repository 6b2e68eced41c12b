#!/usr/bin/env python3
"""Screen-space against texture-space cost by coverage (issue 9; a benchmark, not a test).

The default scene's bust moved along its line of sight (camera distance factors, default 1.9, 0.95
and 0.48: about 5, 20 and 60 % of a 1280x720 frame), rendered with --method off, texture (the
plan's atlas size) and screen, round-robin so each ratio compares neighbours in time. Two costs of
SSS per method:
  whole: the frame (GPU) less the same round's --method off frame: everything SSS adds, the
         camera pass' share included (its unblurred Gaussians with their edge-resolved shadows,
         which both methods draw there; texture space's level lookups; screen space's extra
         targets);
  passes: texture space's irradiance and blur passes, screen space's downsample, blur, accumulate
         and composite passes (the camera pass left out).
The target is judged on the whole cost. Coverage: the share of pixels of the --method off frame
that differ from the background (needs python3-pil; else not printed).
Target: screen / texture <= 0.3 at 5 % coverage.

    tools/benchmarks/screen_bench.py [--frames N] [--rounds R] [--factors 1.9,0.95,0.48]
                                     [--capture build/bin/skin-capture] [--json OUT]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

from render_bench import ROOT, pass_ms, run, write_json  # skin-capture --bench N --json at 1280x720, a pass group's ms

SSS_PASSES = ("irradiance", "blur-", "screen-")  # texture space's irradiance and blur, screen space's passes


def bust_scene(directory, factor):
    """The default scene with its camera at `factor` times its distance (profile path made absolute)."""
    with open(os.path.join(ROOT, "assets", "scenes", "default.json")) as f:
        scene = json.load(f)
    cam = scene["camera"]
    cam["position"] = [t + factor * (p - t) for p, t in zip(cam["position"], cam["target"])]
    for obj in scene["objects"]:
        obj["material"]["profile"] = os.path.normpath(
            os.path.join(ROOT, "assets", "scenes", obj["material"]["profile"]))
    path = os.path.join(directory, f"bust-{factor}.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


def coverage(capture, scene, directory):
    try:
        from PIL import Image
    except ImportError:
        return None
    png = os.path.join(directory, "coverage.png")
    subprocess.run([capture, "--size", "1280x720", "--method", "off", "--scene", scene, "--out", png],
                   check=True, capture_output=True)
    im = Image.open(png).convert("RGB")
    background = im.getpixel((0, 0))
    covered = sum(1 for p in im.getdata() if p != background)
    return covered / (im.width * im.height)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--factors", default="1.9,0.95,0.48")
    ap.add_argument("--capture", default=os.path.join(ROOT, "build", "bin", "skin-capture"))
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="screen-bench-")
    rows = []
    for factor in (float(f) for f in a.factors.split(",")):
        scene = bust_scene(tmp, factor)
        cost = {"texture": {"whole": [], "passes": []}, "screen": {"whole": [], "passes": []}}
        for _ in range(a.rounds):
            off = run(a.capture, a.frames, "--scene", scene, "--method", "off")
            for method in ("texture", "screen"):
                r = run(a.capture, a.frames, "--scene", scene, "--method", method, "--explain")
                cost[method]["whole"].append(r["frame_ms"] - off["frame_ms"])
                cost[method]["passes"].append(pass_ms(r, SSS_PASSES))
                if method == "texture":
                    t = r
        row = {"factor": factor, "coverage": coverage(a.capture, scene, tmp),
               "irradiance_size": t["plan"]["objects"][0].get("irradiance_size") if "plan" in t else None}
        for kind in ("whole", "passes"):
            texture, screen = cost["texture"][kind], cost["screen"][kind]
            ratios = [s / t for s, t in zip(screen, texture)]
            row[kind] = {"texture_ms": texture, "screen_ms": screen, "ratios": ratios,
                         "ratio_median": statistics.median(ratios)}
        rows.append(row)
        cov = f"{100 * row['coverage']:.1f} %" if row["coverage"] is not None else "?"
        print(f"factor {factor}: coverage {cov}, texture space at {row['irradiance_size']}^2")
        for kind in ("whole", "passes"):
            r = row[kind]
            print(f"  {kind:6s}: texture {', '.join(f'{v:.1f}' for v in r['texture_ms'])} ms, "
                  f"screen {', '.join(f'{v:.1f}' for v in r['screen_ms'])} ms, "
                  f"screen / texture {', '.join(f'{v:.2f}' for v in r['ratios'])} (median {r['ratio_median']:.2f})")
    print(f"device: {t['device']}, 1280x720, {t['frames_timed']} frames timed per run, {a.rounds} rounds; "
          "target: screen / texture <= 0.3 at 5 % coverage (whole cost)")
    write_json(a.json, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
