#!/usr/bin/env python3
"""Draws the trade study's SVG plots from the CSV `luz bench tradeoff` writes (standard library only).

    python3 tools/plot_tradeoff.py [docs/tradeoff.csv] [OUT_DIR] [PREFIX]     (default: docs/, tradeoff_)

Per scene: tradeoff_<scene>.svg, error against the path-traced reference vs wall time (log-log),
the Pareto front drawn through the rows no other row beats on both, presets labelled; and
tradeoff_<scene>_mre.svg, the same by mean relative error (its own front);
tradeoff_<scene>_grid.svg, error vs patch count for each hemicube resolution;
tradeoff_<scene>_elements.svg and tradeoff_<scene>_adaptive.svg, error vs elements and vs CPU
seconds with two fronts, the uniform mesh's (grid rows) and adaptive subdivision's. Prints every row
as a Markdown table (for docs/tradeoff.md) and, per scene, what adaptive subdivision needs to match
the default uniform mesh's error.
"""
import csv
import math
import sys
from pathlib import Path

COLOURS = {"grid": "#1f77b4", "adaptive": "#d62728", "solver": "#2ca02c", "tolerance": "#ff7f0e", "precision": "#9467bd",
           "direct": "#17becf"}
W, H, L, R, T, B = 720, 480, 70, 170, 40, 55


def log_axis(lo, hi):
    lo, hi = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    return lo, max(hi, lo + 1)


def esc(text):
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


class Plot:
    def __init__(self, title, xlabel, ylabel, xs, ys):
        self.x0, self.x1 = log_axis(min(xs), max(xs))
        self.y0, self.y1 = log_axis(min(ys), max(ys))
        self.out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
                    f'font-family="sans-serif" font-size="12">',
                    f'<rect width="{W}" height="{H}" fill="white"/>',
                    f'<text x="{L}" y="22" font-size="14" font-weight="bold">{esc(title)}</text>']
        for d in range(self.x0, self.x1 + 1):
            x = self.px(10 ** d)
            self.out.append(f'<line x1="{x:.1f}" y1="{T}" x2="{x:.1f}" y2="{H - B}" stroke="#ddd"/>')
            self.out.append(f'<text x="{x:.1f}" y="{H - B + 16}" text-anchor="middle">{10.0 ** d:g}</text>')
        for d in range(self.y0, self.y1 + 1):
            y = self.py(10 ** d)
            self.out.append(f'<line x1="{L}" y1="{y:.1f}" x2="{W - R}" y2="{y:.1f}" stroke="#ddd"/>')
            self.out.append(f'<text x="{L - 6}" y="{y + 4:.1f}" text-anchor="end">{10.0 ** d:g}</text>')
        self.out.append(f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" stroke="black"/>')
        self.out.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">{esc(xlabel)}</text>')
        self.out.append(f'<text transform="translate(16,{(T + H - B) / 2}) rotate(-90)" '
                        f'text-anchor="middle">{esc(ylabel)}</text>')
        self.legend_y = T + 10

    def px(self, v):
        return L + (math.log10(v) - self.x0) / (self.x1 - self.x0) * (W - L - R)

    def py(self, v):
        return H - B - (math.log10(v) - self.y0) / (self.y1 - self.y0) * (H - T - B)

    def point(self, x, y, colour, square=False, ring=False, tip=""):
        cx, cy = self.px(x), self.py(y)
        shape = (f'<rect x="{cx - 4:.1f}" y="{cy - 4:.1f}" width="8" height="8" fill="{colour}" opacity="0.8">'
                 if square else f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="4" fill="{colour}" opacity="0.8">')
        self.out.append(shape + f'<title>{esc(tip)}</title>' + ("</rect>" if square else "</circle>"))
        if ring:
            self.out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="7" fill="none" stroke="black" stroke-width="1.5"/>')

    def line(self, pts, colour, dash=False, width=1.5):
        d = " ".join(f"{self.px(x):.1f},{self.py(y):.1f}" for x, y in pts)
        self.out.append(f'<polyline points="{d}" fill="none" stroke="{colour}" stroke-width="{width}"'
                        + (' stroke-dasharray="5,4"' if dash else "") + "/>")

    def label(self, x, y, text, dx=8, dy=-8):
        self.out.append(f'<text x="{self.px(x) + dx:.1f}" y="{self.py(y) + dy:.1f}" font-weight="bold">{esc(text)}</text>')

    def legend(self, text, colour, kind="dot"):
        x, y = W - R + 12, self.legend_y
        if kind == "dot":
            self.out.append(f'<circle cx="{x + 5}" cy="{y - 4}" r="4" fill="{colour}"/>')
        elif kind == "square":
            self.out.append(f'<rect x="{x + 1}" y="{y - 8}" width="8" height="8" fill="{colour}"/>')
        elif kind == "ring":
            self.out.append(f'<circle cx="{x + 5}" cy="{y - 4}" r="6" fill="none" stroke="black" stroke-width="1.5"/>')
        else:
            self.out.append(f'<line x1="{x - 2}" y1="{y - 4}" x2="{x + 12}" y2="{y - 4}" stroke="{colour}" '
                            f'stroke-width="1.5"' + (' stroke-dasharray="5,4"' if kind == "dash" else "") + "/>")
        self.out.append(f'<text x="{x + 18}" y="{y}">{esc(text)}</text>')
        self.legend_y += 18

    def write(self, path):
        self.out.append("</svg>")
        Path(path).write_text("\n".join(self.out) + "\n")


def markdown(rows):
    print("| scene | group | preset | device | solver | precision | patches | elements | threshold | hemicube | tolerance "
          "| CPU s | wall s | rel. RMSE | MRE | mean ratio | max patch error | front |")
    print("|---|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|")
    for r in rows:
        dev = "cpu" if r["device"] == "cpu" else "lavapipe"
        print(f'| {r["scene"]} | {r["group"]} | {r["preset"]} | {dev} | {r["solver"]} | '
              f'{r["precision"] if dev != "cpu" else "double"} | {r["patches"]} | {elements(r):.0f} | '
              f'{r.get("subdivide_threshold") or ""} | {r["hemicube"]} | {r["tolerance"]} | '
              f'{float(r["cpu_seconds"]):.3g} | {float(r["seconds"]):.3g} | {float(r["rel_rmse_corrected"]):.4f} | '
              f'{float(r["mre"]):.4f} | {float(r["mean_ratio"]):.3f} | {r["patch_error_max"]} | '
              f'{"*" if r["pareto"] == "1" else ""} |')


def front_of(rows, cost, err):
    return sorted((r for r in rows if not any(cost(o) <= cost(r) and err(o) <= err(r) and
                                               (cost(o) < cost(r) or err(o) < err(r)) for o in rows)), key=cost)


def elements(r):
    return float(r.get("elements") or r["patches"])


def two_fronts(out, scene, rs):
    """Uniform mesh (grid rows) against adaptive subdivision: error vs elements and vs CPU seconds,
    each with its own front; prints what the adaptive rows need to reach the default preset's error."""
    uniform = [r for r in rs if r["group"] == "grid"]
    adaptive = [r for r in rs if r["group"] == "adaptive"]
    if not uniform or not adaptive:
        return
    err = lambda r: max(float(r["rel_rmse_corrected"]), 1e-4)
    sec = lambda r: max(float(r["cpu_seconds"]), 1e-3)
    for cost, xlabel, suffix in ((elements, "elements (receivers; the patches for a uniform mesh)", "_elements"),
                                 (sec, "CPU seconds, mesh to image (all threads; 2-core VM)", "_adaptive")):
        both = uniform + adaptive
        p = Plot(f"{scene}: uniform mesh vs adaptive elements", xlabel, "relative RMSE (reference noise removed)",
                 [cost(r) for r in both], [err(r) for r in both])
        for rows, colour, name in ((uniform, COLOURS["grid"], "uniform (patches x hemicube)"),
                                   (adaptive, COLOURS["adaptive"], "adaptive (patches, threshold)")):
            steps = []
            for r in front_of(rows, cost, err):
                if steps:
                    steps.append((cost(r), steps[-1][1]))
                steps.append((cost(r), err(r)))
            p.line(steps, colour)
            for r in rows:
                tip = (f'{r["group"]}: {r["patches"]} patches, {elements(r):.0f} elements, hemicube {r["hemicube"]}, '
                       f'threshold {r.get("subdivide_threshold", "0")}: {float(r["cpu_seconds"]):.3g} CPU s, '
                       f'rel RMSE {float(r["rel_rmse_corrected"]):.3g}')
                p.point(cost(r), err(r), colour, tip=tip)
                if r["preset"]:
                    p.label(cost(r), err(r), r["preset"])
            p.legend(name, colour, "line")
        p.write(out / f"tradeoff_{scene}{suffix}.svg")
    default = [r for r in uniform if r["preset"] == "default"]
    if not default:
        return
    d = default[0]
    match = [r for r in adaptive if err(r) <= err(d)]
    print(f"\n{scene}: default uniform mesh: {d['patches']} patches, rel. RMSE {err(d):.4f}, "
          f"{float(d['cpu_seconds']):.3g} CPU s")
    if not match:
        best = min(adaptive, key=err)
        print(f"{scene}: no adaptive row reaches it (best: rel. RMSE {err(best):.4f} with {elements(best):.0f} "
              f"elements, {float(best['cpu_seconds']):.3g} CPU s)")
        return
    fewest, fastest = min(match, key=elements), min(match, key=sec)
    print(f"{scene}: adaptive at that error or better: fewest elements {elements(fewest):.0f} "
          f"({float(d['patches']) / elements(fewest):.2f}x fewer; {fewest['patches']} patches, threshold "
          f"{fewest['subdivide_threshold']}, hemicube {fewest['hemicube']}); fastest {float(fastest['cpu_seconds']):.3g} "
          f"CPU s ({sec(d) / sec(fastest):.2f}x less; {fastest['patches']} patches, threshold "
          f"{fastest['subdivide_threshold']}, hemicube {fastest['hemicube']})")


def main():
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/tradeoff.csv")
    out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("docs")
    # The plots' file names: tradeoff_<scene>...svg, or with a third argument PREFIX<scene>...svg
    # (the --direct pixel study beside the radiosity's: tradeoff_direct_).
    prefix = sys.argv[3] if len(sys.argv) > 3 else "tradeoff_"
    rows = list(csv.DictReader(src.open()))
    markdown(rows)
    for scene in sorted({r["scene"] for r in rows}):
        rs = [r for r in rows if r["scene"] == scene]
        sec = lambda r: max(float(r["cpu_seconds"]), 1e-3)
        for metric, name, noise_col, suffix in (
                ("rel_rmse_corrected", "relative RMSE (reference noise removed)", "ref_noise_rel_rmse", ""),
                ("mre", "mean relative error", "ref_noise_mre", "_mre")):
            err = lambda r, m=metric: max(float(r[m]), 1e-4)
            # The front for this measure: rows no other row beats on both cost and error.
            front = [r for r in rs if not any(sec(o) <= sec(r) and err(o) <= err(r) and
                                              (sec(o) < sec(r) or err(o) < err(r)) for o in rs)]
            p = Plot(f"{scene}: {name} against the path-traced reference vs cost",
                     "CPU seconds, mesh to image (all threads; 2-core VM)", name,
                     [sec(r) for r in rs], [err(r) for r in rs])
            steps = []
            for r in sorted(front, key=sec):
                if steps:
                    steps.append((sec(r), steps[-1][1]))
                steps.append((sec(r), err(r)))
            p.line(steps, "black")
            noise = float(rs[0][noise_col])
            if noise > 0:
                p.line([(10 ** p.x0, noise), (10 ** p.x1, noise)], "#888", dash=True, width=1)
            for r in rs:
                tip = (f'{r["group"]} {r["device"]} {r["solver"]} {r["precision"]}: {r["patches"]} patches, '
                       f'hemicube {r["hemicube"]}, tol {r["tolerance"]}: {float(r["cpu_seconds"]):.3g} CPU s, '
                       f'rel RMSE {float(r["rel_rmse_corrected"]):.3g}, MRE {float(r["mre"]):.3g}')
                if r.get("direct") == "pixel":
                    tip += f', --direct pixel, {r["light_samples"]} light samples, --spp {r["spp"]}'

                p.point(sec(r), err(r), COLOURS.get(r["group"], "gray"), square=r["device"] != "cpu",
                        ring=r in front, tip=tip)
                if r["preset"]:
                    p.label(sec(r), err(r), r["preset"])
            for g, c in COLOURS.items():
                if any(r["group"] == g for r in rs):
                    p.legend({"grid": "patches x hemicube", "adaptive": "adaptive elements", "solver": "matrix solvers",
                              "tolerance": "tolerance", "precision": "GPU float/double",
                              "direct": "--direct pixel (light samples, spp)"}[g], c)
            p.legend("GPU (lavapipe)", "gray", "square")
            p.legend("on the Pareto front", "black", "ring")
            p.legend("Pareto front", "black", "line")
            p.legend("reference noise" + (" (before removal)" if suffix == "" else ""), "#888", "dash")
            p.write(out / f"{prefix}{scene}{suffix}.svg")

        two_fronts(out, scene, rs)
        grid = [r for r in rs if r["group"] == "grid"]
        if not grid:
            continue
        err = lambda r: max(float(r["rel_rmse_corrected"]), 1e-4)
        g = Plot(f"{scene}: error vs patches (progressive, CPU, tolerance 1e-3)", "patches",
                 "relative RMSE (reference noise removed)", [float(r["patches"]) for r in grid], [err(r) for r in grid])
        palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]
        for k, h in enumerate(sorted({int(r["hemicube"]) for r in grid})):
            pts = sorted((float(r["patches"]), err(r)) for r in grid if int(r["hemicube"]) == h)
            g.line(pts, palette[k % len(palette)])
            for x, y in pts:
                g.point(x, y, palette[k % len(palette)])
            g.legend(f"hemicube {h}", palette[k % len(palette)], "line")
        g.write(out / f"tradeoff_{scene}_grid.svg")


if __name__ == "__main__":
    main()
