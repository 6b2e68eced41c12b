#!/usr/bin/env python3
"""Viewer soak (not a CI test: it runs minutes): skin-view renders N frames under Xvfb with a
scripted resize every --resize-every frames, while this script samples the process's resident
memory (VmRSS, /proc/PID/status) every --interval seconds. Reports the RSS after warm-up (the first
sample after --warmup of the run's wall time), at the end, the growth between them and the least-
squares slope over the post-warm-up samples. Exit 1 when growth >= --limit-mb (default 1 MB).

  tools/benchmarks/viewer_soak.py --frames 10000 [--size 160x120] [--json out.json]
"""
import argparse, json, os, re, shutil, subprocess, sys, time

ap = argparse.ArgumentParser()
ap.add_argument("--viewer", default=os.path.join(os.path.dirname(__file__), "../../build/bin/skin-view"))
ap.add_argument("--frames", type=int, default=10000)
ap.add_argument("--size", default="160x120")
ap.add_argument("--resize-every", type=int, default=500)
ap.add_argument("--interval", type=float, default=1.0)
ap.add_argument("--warmup", type=float, default=0.2, help="fraction of the run treated as warm-up")
ap.add_argument("--limit-mb", type=float, default=1.0)
ap.add_argument("--json")
a = ap.parse_args()

w, h = (int(v) for v in a.size.split("x"))
sizes = [(w, h), (w * 3 // 2, h * 3 // 2), (w // 2 + 16, h // 2 + 16)]
args = [a.viewer, "--size", a.size, "--frames", str(a.frames), "--irradiance-size", "256", "--no-vsync"]
for k, f in enumerate(range(a.resize_every, a.frames, a.resize_every)):
    sw, sh = sizes[(k + 1) % len(sizes)]
    args += ["--resize-at", f"{f}:{sw}x{sh}"]
if not shutil.which("Xvfb"):
    sys.exit("viewer_soak: error: Xvfb is not installed (tools/setup.sh installs xvfb)")
# Our own Xvfb, so the sampled PID is the viewer itself (xvfb-run would put a shell in between).
display = ":%d" % (90 + os.getpid() % 100)
xvfb = subprocess.Popen(["Xvfb", display, "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(1.5)
env = dict(os.environ, DISPLAY=display)
t0 = time.time()
p = subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
samples = []  # (seconds, rss_kib)
while p.poll() is None:
    try:
        with open(f"/proc/{p.pid}/status") as f:
            m = re.search(r"VmRSS:\s+(\d+) kB", f.read())
        if m:
            samples.append((time.time() - t0, int(m.group(1))))
    except OSError:
        pass
    time.sleep(a.interval)
out = p.stdout.read()
xvfb.terminate()
wall = time.time() - t0
if p.returncode != 0:
    sys.exit(f"viewer_soak: error: skin-view exited {p.returncode}: {out.strip().splitlines()[-1:]}")
post = [s for s in samples if s[0] >= a.warmup * wall]
if len(post) < 2:
    sys.exit("viewer_soak: error: too few samples after warm-up (run more frames)")
n = len(post)
mt = sum(t for t, _ in post) / n
mr = sum(r for _, r in post) / n
slope = sum((t - mt) * (r - mr) for t, r in post) / max(sum((t - mt) ** 2 for t, _ in post), 1e-12)  # KiB/s
growth_mb = (post[-1][1] - post[0][1]) / 1024.0
result = {
    "frames": a.frames, "size": a.size, "resizes": out.count("swapchain recreated"), "wall_s": round(wall, 1),
    "fps": round(a.frames / wall, 1), "samples": len(samples),
    "rss_after_warmup_mb": round(post[0][1] / 1024.0, 2), "rss_end_mb": round(post[-1][1] / 1024.0, 2),
    "rss_max_mb": round(max(r for _, r in samples) / 1024.0, 2),
    "growth_after_warmup_mb": round(growth_mb, 3), "slope_kib_per_1000_frames": round(slope * wall / a.frames * 1000, 2),
}
print(json.dumps(result, indent=2))
if a.json:
    with open(a.json, "w") as f:
        json.dump(result, f, indent=2)
sys.exit(0 if growth_mb < a.limit_mb else 1)
