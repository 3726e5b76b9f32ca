#!/usr/bin/env python3
"""Peak memory per stage from a memory-mode run of rfeps_bench_paper_table (RFEPS_BENCH_MEMORY=1).

Reads the Google Benchmark JSON and writes a markdown table: for each stage and #V the peak
resident bytes the stage added (counter peak_bytes, VmHWM minus VmRSS before the stage), as MiB and
as bytes per input point, plus the fitted slope of peak bytes against #V (log-log least squares).

  scripts/bench_memory.py results/bench/memory.json --md results/bench/memory.md
"""
import argparse
import json
import math
import re
import sys

STAGES = ["T1_denoise", "T2_edge_zone", "T3_normal_regularization", "T4_refine_points", "T5_edge_points",
          "SPR_base_surface", "RPD_power_diagram", "Total_pipeline"]
LABELS = {"T1_denoise": "T1 denoise", "T2_edge_zone": "T2 edge zone", "T3_normal_regularization": "T3 normals",
          "T4_refine_points": "T4 refine", "T5_edge_points": "T5 edge points", "SPR_base_surface": "SPR",
          "RPD_power_diagram": "RPD + repair", "Total_pipeline": "Total"}


def load(path):
    with open(path) as f:
        doc = json.load(f)
    runs = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        m = re.match(r"([A-Za-z0-9_]+)/(\d+)", b["name"])
        if not m or "peak_bytes" not in b:
            continue
        runs.setdefault(m.group(1), {})[int(m.group(2))] = float(b["peak_bytes"])
    return doc.get("context", {}), runs


def slope(points):
    xs = [math.log(n) for n, v in points if v > 0]
    ys = [math.log(v) for n, v in points if v > 0]
    if len(xs) < 2:
        return None
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else None


def markdown(context, runs):
    sizes = sorted({n for r in runs.values() for n in r})
    if context.get("memory_mode") != "1":
        print("bench_memory.py: the run was not made with RFEPS_BENCH_MEMORY=1; its figures understate the peaks",
              file=sys.stderr)
    out = ["# Peak memory per stage", "",
           "`RFEPS_BENCH_MEMORY=1 build/bench/pipeline/rfeps_bench_paper_table` (scripts/bench_memory.sh): the built-in block, "
           f"noise {float(context.get('noise_level', 'nan')):g} of the diagonal, seed 1; each stage alone on the output of the "
           "previous ones, every point used (the working resolution of step 0 runs only in Total). Peak = the most resident "
           "memory the stage added above what the process held before it (VmHWM reset through /proc/self/clear_refs, minus "
           "VmRSS; glibc's default allocator thresholds and malloc_trim before each stage). Host: "
           f"{context.get('host_name', '?')}, {context.get('num_cpus', '?')} CPUs, {context.get('date', '?')}.", "",
           "Bytes per input point (MiB in brackets); slope: log-log fit of the peak against #V.", "",
           "| stage | " + " | ".join(f"{n // 1000}K" for n in sizes) + " | slope |",
           "|---|" + "---:|" * (len(sizes) + 1)]
    for s in STAGES:
        if s not in runs:
            continue
        cells = []
        for n in sizes:
            v = runs[s].get(n)
            cells.append("-" if v is None else f"{v / n:,.0f} ({v / 2**20:,.1f})")
        sl = slope(sorted(runs[s].items()))
        out.append(f"| {LABELS[s]} | " + " | ".join(cells) + f" | {'-' if sl is None else f'{sl:.2f}'} |")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("json")
    ap.add_argument("--md")
    a = ap.parse_args()
    context, runs = load(a.json)
    if not runs:
        sys.exit(f"bench_memory.py: {a.json}: no benchmark with a peak_bytes counter")
    text = markdown(context, runs)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
