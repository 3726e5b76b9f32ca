#!/usr/bin/env python3
"""Plots and a table of an acquisition sweep (configs/experiments/acquisition.json, issue 23).

Usage: scripts/plot_acquisition.py RESULTS_DIR OUT_DIR
Reads every case.json under RESULTS_DIR, groups the cases by acquisition variant ("scan.views=3":
kind "scan", parameter "views", strength 3) and method, averages CD, F1, EF1, NC and the bridged
area over the models that have all methods ok, writes OUT_DIR/<kind>.png (metric against strength,
one line per method) and prints a Markdown table (one row per kind, strength and method).
"""
import collections
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METRICS = [("cd", "CD x1e4", 1e4), ("f1", "F1", 1), ("ef1", "EF1", 1), ("bridged", "bridged area %", 100)]


def main():
    root, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    cells = collections.defaultdict(dict)  # (variant, method) -> model -> values
    order = {}
    for f in sorted(root.rglob("case.json")):
        r = json.loads(f.read_text())
        p = r.get("parameters", {})
        acq = (p.get("acquisition") or {}).get("name")
        if not acq or r.get("status") != "ok":
            continue
        m = p["method"]["consolidation"] + "+" + p["method"]["reconstruction"]
        v = dict(r.get("metrics", {}))
        v["bridged"] = (r.get("coverage") or {}).get("bridged_area_fraction")
        cells[(acq, m)][p["model"]["name"]] = v
        order.setdefault(m, p.get("order", {}).get("method", 0))
    methods = sorted(order, key=order.get)
    variants = sorted({k[0] for k in cells})
    kinds = collections.OrderedDict()
    labels = {}
    for v in variants:
        if "=" not in v:  # a variant without a sweep: one point
            kind, param, value = v, "", "1"
        else:
            kind, rest = v.split(".", 1)
            param, value = rest.split("=", 1)
        kinds.setdefault(kind, (param, set()))[1].add(float(value))
        labels[(kind, float(value))] = v
    print("| acquisition | strength | method | models | CD x1e4 | F1 | NC | EF1 | bridged area % |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for kind, (param, values) in kinds.items():
        values = sorted(values)
        fig, axes = plt.subplots(1, len(METRICS), figsize=(4 * len(METRICS), 3.2))
        for m in methods:
            series = {key: [] for key, _, _ in METRICS}
            for x in values:
                label = labels[(kind, x)]
                # models where every method has a record of this variant
                models = set.intersection(*[set(cells.get((label, mm), {})) for mm in methods]) if methods else set()
                rows = [cells[(label, m)][mod] for mod in sorted(models)]

                def mean(key):
                    vals = [r[key] for r in rows if isinstance(r.get(key), (int, float))]
                    return sum(vals) / len(vals) if vals else float("nan")

                means = {key: mean(key) for key, _, _ in METRICS}
                means["nc"] = mean("nc")
                for key, _, _ in METRICS:
                    series[key].append(means[key])
                print(f"| {kind} | {param}={x:g} | {m} | {len(rows)} | {means['cd'] * 1e4:.3f} | {means['f1']:.3f} | "
                      f"{means['nc']:.3f} | {means['ef1']:.3f} | {means['bridged'] * 100:.2f} |")
            for ax, (key, name, scale) in zip(axes, METRICS):
                ax.plot(values, [s * scale for s in series[key]], marker="o", label=m)
        for ax, (key, name, scale) in zip(axes, METRICS):
            ax.set_xlabel(param)
            ax.set_title(name)
            if key == "cd":
                ax.set_yscale("log")
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"acquisition: {kind} (means over the models)")
        fig.tight_layout()
        fig.savefig(out / f"{kind}.png", dpi=90)
        plt.close(fig)


if __name__ == "__main__":
    main()
