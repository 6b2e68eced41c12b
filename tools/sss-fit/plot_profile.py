#!/usr/bin/env python3
"""Plot helper for sss-fit --plot.  usage: plot_profile.py (profile|error) IN.csv OUT.png TITLE
Skips with a clear message (exit 3) when matplotlib is not installed."""
import csv
import sys

def write_svg(kind, path, svg, title):
    """Dependency-free log-log (profile) or semilog (error) line plot."""
    import math
    rows = list(csv.DictReader(open(path)))
    W, H, L, B = 640, 420, 70, 50
    series = []
    if kind == "profile":
        xs = [float(x["r_mm"]) for x in rows]
        for c, col in zip("rgb", ("#c00", "#080", "#00c")):
            series.append((xs, [float(x["R_" + c]) for x in rows], col, ""))
            series.append((xs, [float(x["G_" + c]) for x in rows], col, "6,4"))
        logx = True
    else:
        rows = [x for x in rows if x.get("K", "").isdigit()]
        xs = [float(x["K"]) for x in rows]
        for c, col in zip("rgb", ("#c00", "#080", "#00c")):
            series.append((xs, [float(x["e_" + c]) for x in rows], col, ""))
        logx = False
    top = max(v for s in series for v in s[1])
    ylo, yhi = math.log10(top) - 8, math.log10(top) + 0.3
    fx = (lambda v: math.log10(v)) if logx else (lambda v: v)
    xlo, xhi = fx(min(xs)), fx(max(xs))
    def px(x): return L + (fx(x) - xlo) / (xhi - xlo) * (W - L - 20)
    def py(y): return H - B - (min(max(math.log10(max(y, 1e-300)), ylo), yhi) - ylo) / (yhi - ylo) * (H - B - 30)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>', f'<text x="{L}" y="18">{title} (solid: profile, dashed: fit)</text>',
           f'<rect x="{L}" y="30" width="{W-L-20}" height="{H-B-30}" fill="none" stroke="black"/>']
    for e in range(math.ceil(ylo), math.floor(yhi) + 1):
        y = H - B - (e - ylo) / (yhi - ylo) * (H - B - 30)
        out.append(f'<text x="{L-8}" y="{y+4:.1f}" text-anchor="end">1e{e}</text>')
    if logx:
        for e in range(math.ceil(xlo), math.floor(xhi) + 1):
            x = L + (e - xlo) / (xhi - xlo) * (W - L - 20)
            out.append(f'<text x="{x:.1f}" y="{H-B+16}" text-anchor="middle">1e{e}</text>')
    out.append(f'<text x="{W/2}" y="{H-10}" text-anchor="middle">{"r (mm)" if logx else "K"}</text>')
    for xs_, ys, col, dash in series:
        pts = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(xs_, ys))
        out.append(f'<polyline fill="none" stroke="{col}" stroke-width="1.5" stroke-dasharray="{dash}" points="{pts}"/>')
    out.append("</svg>")
    open(svg, "w").write("\n".join(out) + "\n")


def main():
    if len(sys.argv) != 5:
        print("usage: plot_profile.py (profile|error) IN.csv OUT.png TITLE", file=sys.stderr)
        return 2
    kind, path, png, title = sys.argv[1:]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        svg = png.rsplit(".", 1)[0] + ".svg"
        write_svg(kind, path, svg, title)
        print("sss-fit: PNG plot skipped: python3 module matplotlib is not installed (apt install "
              "python3-matplotlib); wrote a plain SVG instead: " + svg, file=sys.stderr)
        return 3
    rows = list(csv.DictReader(open(path)))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    colours = {"r": "tab:red", "g": "tab:green", "b": "tab:blue"}
    if kind == "profile":
        r = [float(x["r_mm"]) for x in rows]
        for c in "rgb":
            ax.loglog(r, [max(float(x["R_" + c]), 1e-30) for x in rows], color=colours[c], label="R_" + c)
            ax.loglog(r, [max(float(x["G_" + c]), 1e-30) for x in rows], "--", color=colours[c], label="fit " + c)
        ax.set_xlabel("r (mm)")
        ax.set_ylabel("R(r) (1/mm^2)")
        top = max(float(x["R_" + c]) for x in rows for c in "rgb")
        ax.set_ylim(top * 1e-8, top * 3)
    else:
        k = [int(x["K"]) for x in rows if x.get("K", "").isdigit()]
        rows = [x for x in rows if x.get("K", "").isdigit()]
        for c in "rgb":
            ax.semilogy(k, [float(x["e_" + c]) for x in rows], "o-", color=colours[c], label="e_" + c)
        ax.set_xlabel("K (Gaussians)")
        ax.set_ylabel("fit error e_c")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    return 0

if __name__ == "__main__":
    sys.exit(main())
