#!/usr/bin/python3
"""Gantt chart of a robosched event trace.

Usage: gantt.py TRACE.csv OUT.png [TITLE]

Reads the trace written by `robosched run --trace` (time_s,process,behavior,event,detail) and
draws one row per process: task execution in the behavior's colour, context-switch work
(deploy, regrasp, restore) hatched grey, and markers where the process was created.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    trace, out = sys.argv[1], sys.argv[2]
    title = sys.argv[3] if len(sys.argv) > 3 else "robosched schedule"
    rows = list(csv.DictReader(open(trace, newline="")))
    procs, behaviors = [], []
    active_since, switch_since = {}, {}
    bars, switch_bars, created = [], [], []
    current = None
    end = 0.0
    for r in rows:
        t = float(r["time_s"])
        end = max(end, t)
        p, ev = r["process"], r["event"]
        if p and p not in procs:
            procs.append(p)
            if r["behavior"] not in behaviors:
                behaviors.append(r["behavior"])
        if ev == "created":
            created.append((p, t))
        elif ev == "active":
            if current and current in active_since:
                bars.append((current, active_since.pop(current), t))
            switch_since[p] = t
            current = p
        elif ev in ("transition_start", "resume"):
            if p in switch_since:
                s = switch_since.pop(p)
                if t > s:
                    switch_bars.append((p, s, t))
            active_since.setdefault(p, t)
        elif ev in ("preempted", "terminated", "blocked"):
            if p in active_since:
                bars.append((p, active_since.pop(p), t))
            if p == current and ev != "blocked":
                current = None
    for p, s in active_since.items():
        bars.append((p, s, end))
    colours = plt.get_cmap("tab10")
    beh_of = {r["process"]: r["behavior"] for r in rows if r["process"]}
    fig, ax = plt.subplots(figsize=(12, 0.5 * len(procs) + 1.5))
    y = {p: i for i, p in enumerate(procs)}
    for p, s, e in bars:
        ax.barh(y[p], e - s, left=s, color=colours(behaviors.index(beh_of[p]) % 10), edgecolor="black", lw=0.3)
    for p, s, e in switch_bars:
        ax.barh(y[p], e - s, left=s, color="lightgrey", hatch="//", edgecolor="grey", lw=0.3)
    for p, t in created:
        ax.plot([t], [y[p]], marker="|", color="black", markersize=14)
    ax.set_yticks(range(len(procs)))
    ax.set_yticklabels(procs)
    ax.invert_yaxis()
    ax.set_xlabel("simulated time (s)")
    ax.set_title(title + "  (grey hatched: context-switch work; | : process created)")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main()
