#!/usr/bin/env python3
"""Turns Google Benchmark JSON from rfeps_bench_pipeline into the paper's runtime table (Markdown)
and a log-log plot of time vs #V per stage with a fitted slope per stage.

Benchmark names are expected as `<STAGE>/<n_points>[/...]` (e.g. `T1_denoise/50000/real_time`);
with repetitions, the `median` aggregate is used, otherwise the single run.

Usage: scripts/bench_table.py results/bench/pipeline.json [--md OUT.md] [--plot OUT.png]
"""
import argparse
import json
import math
import sys

STAGES = ["T1_denoise", "T2_edge_zone", "T3_normal_regularization", "T4_refine_points",
          "T5_edge_points", "SPR_base_surface", "RPD_power_diagram", "Total_pipeline"]
LABELS = {"T1_denoise": "T1", "T2_edge_zone": "T2", "T3_normal_regularization": "T3",
          "T4_refine_points": "T4", "T5_edge_points": "T5", "SPR_base_surface": "SPR",
          "RPD_power_diagram": "RPD", "Total_pipeline": "Total"}
# Paper Table tab:time (16-core Ryzen 9 5950X), seconds, by #V.
PAPER = {
    10000: [1.13, 0.39, 0.05, 0.16, 0.02, 1.38, 0.50, 3.63],
    30000: [0.94, 0.93, 0.14, 0.34, 0.05, 1.73, 1.01, 5.14],
    50000: [2.17, 1.94, 0.21, 0.81, 0.10, 2.89, 1.41, 9.53],
    70000: [3.32, 2.70, 0.28, 1.21, 0.13, 3.68, 1.85, 13.17],
    100000: [5.15, 3.55, 0.37, 1.76, 0.17, 4.08, 2.59, 17.67],
}


def to_seconds(value, unit):
    return value * {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[unit]


# The amount of work each stage does, in terms of the per-size counters: n points, k the mean r-ball
# size (T1's `mean_neighbours`), z the edge-zone points (T2's `edge_zone`). Steps 1, 2 and 4 visit
# every neighbourhood entry; steps 3 and 5 only those of edge-zone points.
WORK = {"T1_denoise": "n*k", "T2_edge_zone": "n*k", "T3_normal_regularization": "z*k",
        "T4_refine_points": "n*k", "T5_edge_points": "z*k"}


def work(expr, n, k, z):
    return {"n*k": n * k, "z*k": z * k}[expr]


def load(path):
    with open(path) as f:
        data = json.load(f)
    runs = {}
    counters = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        parts = b.get("run_name", b["name"]).split("/")
        if len(parts) < 2 or parts[0] not in STAGES:
            continue
        try:
            n = int(parts[1])
        except ValueError:
            continue
        t = to_seconds(b["real_time"], b.get("time_unit", "ns"))
        key = (parts[0], n)
        # a median aggregate overrides single repetitions
        if b.get("run_type") == "aggregate" or key not in runs:
            runs[key] = t
            for c in ("mean_neighbours", "edge_zone"):
                if c in b:
                    counters.setdefault(n, {})[c] = float(b[c])
    return data.get("context", {}), runs, counters


def slope(points):
    pts = [(math.log(n), math.log(t)) for n, t in points if t > 0]
    if len(pts) < 2:
        return float("nan")
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    sxy = sum((x - mx) * (y - my) for x, y in pts)
    return sxy / sxx if sxx > 0 else float("nan")


def markdown(context, runs, counters=None):
    sizes = sorted({n for _, n in runs})
    stages = [s for s in STAGES if any((s, n) in runs for n in sizes)]
    out = []
    cpus = context.get("num_cpus", "?")
    out.append(f"Machine: {cpus} CPUs, {context.get('mhz_per_cpu', '?')} MHz; "
               f"library build: {context.get('library_build_type', '?')}; date {context.get('date', '?')}.")
    if "noise_level" in context:
        out.append(f"Input: the built-in block, noise level {float(context['noise_level']):g} of the bounding-box diagonal.")
    out.append("Wall time in seconds (median of repetitions); paper figures (16-core Ryzen 9 5950X) in brackets.")
    out.append("")
    out.append("| #V | " + " | ".join(LABELS[s] for s in stages) + " |")
    out.append("|---|" + "---|" * len(stages))
    for n in sizes:
        cells = []
        for s in stages:
            t = runs.get((s, n))
            cell = "-" if t is None else f"{t:.3f}"
            if n in PAPER:
                cell += f" ({PAPER[n][STAGES.index(s)]:.2f})"
            cells.append(cell)
        out.append(f"| {n // 1000}K | " + " | ".join(cells) + " |")
    out.append("")
    out.append("| stage | fitted slope of log t vs log #V | sizes |")
    out.append("|---|---|---|")
    for s in stages:
        pts = [(n, runs[(s, n)]) for n in sizes if (s, n) in runs]
        out.append(f"| {LABELS[s]} | {slope(pts):.2f} | {pts[0][0]}..{pts[-1][0]} |")
    counters = counters or {}
    csizes = [n for n in sizes if "mean_neighbours" in counters.get(n, {}) and "edge_zone" in counters.get(n, {})]
    if len(csizes) >= 2:
        out.append("")
        out.append("What grows with #V: k = mean r-ball size, z = edge-zone points (counters of the benchmark).")
        out.append("")
        out.append("| #V | k | z | z / #V |")
        out.append("|---|---:|---:|---:|")
        for n in csizes:
            c = counters[n]
            out.append(f"| {n // 1000}K | {c['mean_neighbours']:.1f} | {c['edge_zone']:.0f} | {c['edge_zone'] / n:.3f} |")
        out.append("")
        out.append("| stage | work measure | slope of log t vs log work | slope of log work vs log #V |")
        out.append("|---|---|---|---|")
        for s in stages:
            if s not in WORK:
                continue
            pts = [(work(WORK[s], n, counters[n]["mean_neighbours"], counters[n]["edge_zone"]), runs[(s, n)])
                   for n in csizes if (s, n) in runs]
            wpts = [(n, work(WORK[s], n, counters[n]["mean_neighbours"], counters[n]["edge_zone"])) for n in csizes]
            out.append(f"| {LABELS[s]} | {WORK[s]} | {slope(pts):.2f} | {slope(wpts):.2f} |")
    return "\n".join(out) + "\n"


def plot(runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sizes = sorted({n for _, n in runs})
    fig, ax = plt.subplots(figsize=(7, 5))
    for s in STAGES:
        pts = [(n, runs[(s, n)]) for n in sizes if (s, n) in runs]
        if not pts:
            continue
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], marker="o",
                  label=f"{LABELS[s]} (slope {slope(pts):.2f})")
    ax.set_xlabel("#V (points)")
    ax.set_ylabel("wall time (s)")
    ax.set_title("rfeps stage times vs input size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("json")
    ap.add_argument("--md")
    ap.add_argument("--plot")
    a = ap.parse_args()
    try:
        context, runs, counters = load(a.json)
    except (OSError, ValueError, KeyError) as e:
        print(f"bench_table.py: {a.json}: {e}", file=sys.stderr)
        return 1
    if not runs:
        print(f"bench_table.py: {a.json}: no pipeline benchmark results found", file=sys.stderr)
        return 1
    md = markdown(context, runs, counters)
    if a.md:
        with open(a.md + ".tmp", "w") as f:
            f.write(md)
        import os
        os.replace(a.md + ".tmp", a.md)
    else:
        sys.stdout.write(md)
    if a.plot:
        plot(runs, a.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
