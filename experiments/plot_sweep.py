#!/usr/bin/env python3
"""Plots of robosched sweep results (CSV or SQLite; docs/sweeps.md).

  plot_sweep.py curves RESULTS OUT.png [--metric mean_flow_s] [--where COL=VALUE ...]
      the metric against the quantum, one curve per scheduler with its 95 % interval band
      (schedulers without a time slice are drawn as flat lines with bands)
  plot_sweep.py heatmap RESULTS OUT.png --x quantum_s --y priorities [--metric total_s]
                [--where COL=VALUE ...]
      the mean of the metric over two axes
  plot_sweep.py lines RESULTS OUT.png --x quantum_s --y total_s --by scheduler
                [--where COL=VALUE ...] [--data POINTS.csv]
      the mean of --y against --x, one line per value of --by, with its 95 % interval band
      (a group without --x values, e.g. sjf against the quantum, is drawn flat and dashed);
      --data writes the plotted points (group,x,mean,half,n)
  plot_sweep.py tradeoff RESULTS OUT.png [--x mean_wait_s] [--y total_s] [--by preempt_at]
                [--along quantum_s] [--paper TABLE.csv [--setting 1]] [--where COL=VALUE ...]
      one metric against another, one line per value of --by through the values of --along
      (each point the mean of its cell, labelled with its --along value); --paper marks the
      paper's points from `robosched table --format csv` (its RR rows of --setting)

Means and intervals are over every row of a cell: the seeds and every axis not plotted (use
--where to fix the others). Only completed runs count. Run with /usr/bin/python3 (Debian's
python3-matplotlib).
"""
import argparse
import csv
import math
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def t975(df):
    """Two-sided 95 % Student t quantile (as robosched summarize)."""
    if df <= 30:
        return T975[df - 1]
    z, n = 1.959963984540054, float(df)
    return (z + (z**3 + z) / (4 * n) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * n * n) +
            (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / (384 * n**3))


def rows(path):
    """Yields every results row as a dict of strings."""
    if path.endswith(".sqlite"):
        con = sqlite3.connect(path)
        cur = con.execute("SELECT * FROM points ORDER BY sweep, point")
        names = [d[0] for d in cur.description]
        for r in cur:
            yield {k: ("" if v is None else str(v)) for k, v in zip(names, r)}
        con.close()
    else:
        with open(path, newline="") as f:
            yield from csv.DictReader(f)


class Stats:
    """Welford's running mean and variance."""

    def __init__(self):
        self.n, self.mean, self.m2 = 0, 0.0, 0.0

    def add(self, x):
        self.n += 1
        d = x - self.mean
        self.mean += d / self.n
        self.m2 += d * (x - self.mean)

    def half(self):
        if self.n < 2:
            return 0.0
        return t975(self.n - 1) * math.sqrt(self.m2 / (self.n - 1)) / math.sqrt(self.n)


def selected(path, where):
    conds = [w.split("=", 1) for w in where]
    for r in rows(path):
        if r.get("outcome") != "completed":
            continue
        if all(_same(r.get(k, ""), v) for k, v in conds):
            yield r


def _same(a, b):
    try:
        return float(a) == float(b)
    except ValueError:
        return a == b


def _key(v):
    try:
        return (0, float(v), v)
    except ValueError:
        return (1, 0.0, v)


def curves(args):
    groups = {}  # scheduler -> quantum -> Stats
    for r in selected(args.results, args.where):
        q = r["quantum_s"]
        groups.setdefault(r["scheduler"], {}).setdefault(q, Stats()).add(float(r[args.metric]))
    if not groups:
        sys.exit("plot_sweep.py: no completed rows to plot")
    quanta = sorted({float(q) for g in groups.values() for q in g if q != ""})
    fig, ax = plt.subplots(figsize=(8, 5))
    for sched, g in sorted(groups.items()):
        if "" in g:  # no time slice: flat across the quantum range
            s = g[""]
            xs = quanta if len(quanta) > 1 else [0, 1]
            ax.plot(xs, [s.mean] * len(xs), "--", label=sched.upper())
            ax.fill_between(xs, s.mean - s.half(), s.mean + s.half(), alpha=0.2)
            continue
        qs = sorted(g, key=float)
        xs = [float(q) for q in qs]
        m = [g[q].mean for q in qs]
        h = [g[q].half() for q in qs]
        ax.plot(xs, m, "o-", markersize=3, label=f"{sched.upper()}(q)")
        ax.fill_between(xs, [a - b for a, b in zip(m, h)], [a + b for a, b in zip(m, h)],
                        alpha=0.25)
    ax.set_xlabel("quantum q [s]")
    ax.set_ylabel(args.metric)
    ax.set_title(args.title or f"{args.metric} against the quantum (mean, 95 % interval)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)


def heatmap(args):
    cells = {}
    for r in selected(args.results, args.where):
        key = (r[args.x] or "-", r[args.y] or "-")
        cells.setdefault(key, Stats()).add(float(r[args.metric]))
    if not cells:
        sys.exit("plot_sweep.py: no completed rows to plot")
    xs = sorted({k[0] for k in cells}, key=_key)
    ys = sorted({k[1] for k in cells}, key=_key)
    grid = [[cells[(x, y)].mean if (x, y) in cells else float("nan") for x in xs] for y in ys]
    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(xs) + 3), max(4, 0.4 * len(ys) + 2)))
    im = ax.imshow(grid, aspect="auto", origin="lower", cmap="viridis")
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels(xs, rotation=90 if len(xs) > 12 else 0)
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels(ys)
    ax.set_xlabel(args.x)
    ax.set_ylabel(args.y)
    fig.colorbar(im, ax=ax, label=f"mean {args.metric}")
    ax.set_title(args.title or f"mean {args.metric}")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)


def lines(args):
    groups = {}  # by value -> x value -> Stats
    for r in selected(args.results, args.where):
        for col in (args.x, args.y, args.by):
            if col not in r:
                sys.exit(f"plot_sweep.py: {args.results}: no column '{col}'")
        groups.setdefault(r[args.by] or "-", {}).setdefault(r[args.x], Stats()).add(
            float(r[args.y]))
    if not groups:
        sys.exit("plot_sweep.py: no completed rows to plot")
    xs_all = sorted({float(x) for g in groups.values() for x in g if x != ""})
    fig, ax = plt.subplots(figsize=(8, 5))
    points = []
    for name, g in sorted(groups.items(), key=lambda kv: _key(kv[0])):
        if set(g) == {""}:  # no value on the x axis: flat across it
            s = g[""]
            xs = xs_all if len(xs_all) > 1 else [0, 1]
            ax.plot(xs, [s.mean] * len(xs), "--", label=name)
            ax.fill_between(xs, s.mean - s.half(), s.mean + s.half(), alpha=0.2)
            points.append((name, "", s.mean, s.half(), s.n))
            continue
        keys = sorted((x for x in g if x != ""), key=_key)
        xs = [float(x) for x in keys]
        m = [g[x].mean for x in keys]
        h = [g[x].half() for x in keys]
        ax.plot(xs, m, "o-", markersize=3, label=name)
        ax.fill_between(xs, [a - b for a, b in zip(m, h)], [a + b for a, b in zip(m, h)],
                        alpha=0.25)
        points.extend((name, x, g[x].mean, g[x].half(), g[x].n) for x in keys)
    ax.set_xlabel(args.x)
    ax.set_ylabel(args.y)
    ax.set_title(args.title or f"{args.y} against {args.x} by {args.by} (mean, 95 % interval)")
    ax.grid(True, alpha=0.3)
    ax.legend(title=args.by)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    if args.data:
        with open(args.data, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["group", "x", "mean", "half", "n"])
            w.writerows(points)


AXIS_LABELS = {"mean_wait_s": "mean wait time [s]", "total_s": "total time [s]",
               "mean_flow_s": "mean flow time [s]", "quantum_s": "quantum q [s]"}
PAPER_COLUMNS = {"mean_wait_s": "paper_wait_s", "total_s": "paper_total_s",
                 "mean_flow_s": "paper_flow_s", "context_switches": "paper_switches"}


def paper_points(path, setting, x, y):
    """(label, x, y) of the RR rows of `robosched table --format csv` for one setting."""
    if x not in PAPER_COLUMNS or y not in PAPER_COLUMNS:
        sys.exit(f"plot_sweep.py: the paper's table has no {x if x not in PAPER_COLUMNS else y}")
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r.get("setting") == str(setting) and r.get("scheduler", "").startswith("RR("):
                out.append((r["scheduler"], float(r[PAPER_COLUMNS[x]]),
                            float(r[PAPER_COLUMNS[y]])))
    if not out:
        sys.exit(f"plot_sweep.py: {path}: no RR rows of setting {setting}")
    return out


def tradeoff(args):
    groups = {}  # by value -> along value -> (Stats of x, Stats of y)
    for r in selected(args.results, args.where):
        for col in (args.x, args.y, args.by, args.along):
            if col not in r:
                sys.exit(f"plot_sweep.py: {args.results}: no column '{col}'")
        cell = groups.setdefault(r[args.by] or "-", {}).setdefault(r[args.along],
                                                                    (Stats(), Stats()))
        cell[0].add(float(r[args.x]))
        cell[1].add(float(r[args.y]))
    if not groups:
        sys.exit("plot_sweep.py: no completed rows to plot")
    fig, ax = plt.subplots(figsize=(7.5, 5))
    points = []
    markers = "osD^v<>p"
    for i, (name, g) in enumerate(groups.items()):  # in the order of their first row
        keys = sorted(g, key=_key)
        xs = [g[k][0].mean for k in keys]
        ys = [g[k][1].mean for k in keys]
        line, = ax.plot(xs, ys, "-", marker=markers[i % len(markers)], markersize=4, label=name)
        labels = {}  # one label per place: "80, 100" where two cells coincide
        for k, xv, yv in zip(keys, xs, ys):
            labels.setdefault((round(xv, 6), round(yv, 6)), []).append(k)
            points.append((name, k, xv, yv, g[k][1].n))
        for (xv, yv), ks in labels.items():
            ax.annotate(", ".join(ks), (xv, yv), textcoords="offset points",
                        xytext=(4, 3 + 8 * (i % 3) - 8), fontsize=7, color=line.get_color())
    if args.paper:
        pts = paper_points(args.paper, args.setting, args.x, args.y)
        ax.plot([p[1] for p in pts], [p[2] for p in pts], "k*:", markersize=9,
                label=f"paper, Setting {args.setting}")
        for label, xv, yv in pts:
            ax.annotate(label, (xv, yv), textcoords="offset points", xytext=(5, -10),
                        fontsize=7)
    ax.set_xlabel(AXIS_LABELS.get(args.x, args.x))
    ax.set_ylabel(AXIS_LABELS.get(args.y, args.y))
    ax.set_title(args.title or f"{args.y} against {args.x}, one line per {args.by} "
                 f"(points labelled with {args.along})", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(title=args.by, fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=args.dpi)
    if args.data:
        with open(args.data, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["group", args.along, args.x, args.y, "n"])
            w.writerows(points)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="kind", required=True)
    for name in ("curves", "heatmap", "lines", "tradeoff"):
        s = sub.add_parser(name)
        s.add_argument("results")
        s.add_argument("out")
        if name not in ("lines", "tradeoff"):
            s.add_argument("--metric", default="mean_flow_s" if name == "curves" else "total_s")
        s.add_argument("--where", action="append", default=[], help="COL=VALUE filter")
        s.add_argument("--title")
        if name == "heatmap":
            s.add_argument("--x", default="quantum_s")
            s.add_argument("--y", default="priorities")
        if name == "lines":
            s.add_argument("--x", default="quantum_s")
            s.add_argument("--y", default="total_s")
            s.add_argument("--by", default="scheduler")
            s.add_argument("--data", help="write the plotted points as CSV")
        if name == "tradeoff":
            s.add_argument("--x", default="mean_wait_s")
            s.add_argument("--y", default="total_s")
            s.add_argument("--by", default="preempt_at")
            s.add_argument("--along", default="quantum_s")
            s.add_argument("--paper", help="`robosched table --format csv` output: mark the "
                           "paper's points")
            s.add_argument("--setting", type=int, default=1, help="the paper's setting (1, 2)")
            s.add_argument("--dpi", type=int, default=100)
            s.add_argument("--data", help="write the plotted points as CSV")
    args = p.parse_args()
    {"curves": curves, "heatmap": heatmap, "lines": lines, "tradeoff": tradeoff}[args.kind](args)


if __name__ == "__main__":
    main()
