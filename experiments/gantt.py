#!/usr/bin/python3
"""Gantt chart of a robosched event trace.

Usage: gantt.py TRACE.csv OUT.png [TITLE] [--data BARS.csv]

Reads the trace written by `robosched run --trace` (time_s,process,behavior,event,detail) and
draws one row per process (in creation order):
  * task motion (transition_start/resume -> transition_done/preempted) in the behavior's colour,
    one colour per behavior, with a legend;
  * ready-but-waiting time, light, in the same colour;
  * context-switch work split by kind and drawn on the row of the process whose object moves:
    deploy (the preempted process's object to a deploy slot), regrasp and restore (the incoming
    process), connect (a gap between two actions of one process);
  * creation marks (also at t = 0), failed processes (red x) and unstable placements (orange !).
--data writes every drawn bar and mark as CSV (kind,process,start_s,end_s) for tests and tools.
Units: seconds. Run with /usr/bin/python3 (Debian's python3-matplotlib).
"""
import argparse
import csv
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

SWITCH_STYLE = {  # kind -> (face colour, hatch): greys, apart from the behaviors' colours
    "deploy": ("#404040", "////"),
    "regrasp": ("#707070", "xxxx"),
    "restore": ("#a0a0a0", "...."),
    "connect": ("#c8c8c8", "----"),
}
SECONDS = re.compile(r"\(?([0-9]+(?:\.[0-9]+)?) s\)?$")


def seconds_in(detail):
    """The duration a deploy/regrasp/restore detail ends with: '... (12.5 s)' or '12.5 s'."""
    m = SECONDS.search(detail.strip())
    return float(m.group(1)) if m else 0.0


def schedule(rows):
    """Bars and marks of a trace: (procs, behavior_of, bars, marks, end)."""
    procs, beh_of = [], {}
    bars, marks = [], []  # bars: (kind, process, start, end); marks: (kind, process, t)
    task_since, ready_since, last_done = {}, {}, {}
    switch_end = {}  # process -> end of its switch-in work (connect starts after it)
    deploy_at = {}  # time -> deploy duration at that instant (precedes the incoming 'active')
    end = 0.0
    for r in rows:
        t = float(r["time_s"])
        end = max(end, t)
        p, ev, detail = r["process"], r["event"], r["detail"]
        if not p:
            continue
        if p not in beh_of:
            procs.append(p)
            beh_of[p] = r["behavior"]

        def close_task():
            if p in task_since:
                bars.append(("task", p, task_since.pop(p), t))

        def close_ready():
            if p in ready_since:
                s = ready_since.pop(p)
                if t > s:
                    bars.append(("ready", p, s, t))

        if ev == "created":
            marks.append(("created", p, t))
            ready_since[p] = t
        elif ev == "ready":
            ready_since.setdefault(p, t)
        elif ev == "blocked":
            close_task()
            close_ready()
        elif ev == "active":
            close_ready()
            switch_end[p] = t + deploy_at.get(t, 0.0)
            last_done.pop(p, None)
        elif ev == "deploy":
            d = seconds_in(detail)
            deploy_at[t] = d
            if d > 0:
                bars.append(("deploy", p, t, t + d))
        elif ev in ("regrasp", "restore"):
            d = seconds_in(detail)
            s = switch_end.get(p, t)
            if p in last_done:  # a regrasp after a rollback, between two actions
                s = max(s, last_done[p])
            if d > 0:
                bars.append((ev, p, s, s + d))
            switch_end[p] = s + d
        elif ev in ("transition_start", "resume"):
            if p in last_done:
                s = max(last_done.pop(p), switch_end.get(p, 0.0))
                if t > s:
                    bars.append(("connect", p, s, t))
            task_since[p] = t
        elif ev == "transition_done":
            close_task()
            last_done[p] = t
        elif ev == "preempted":
            close_task()
            last_done.pop(p, None)
            ready_since[p] = t
        elif ev == "terminated":
            close_task()
            close_ready()
            last_done.pop(p, None)
        elif ev == "failed":
            close_task()
            close_ready()
            marks.append(("failed", p, t))
        elif ev == "unstable_placement":
            marks.append(("unstable", p, t))
    for p, s in task_since.items():
        bars.append(("task", p, s, end))
    for p, s in ready_since.items():
        if end > s:
            bars.append(("ready", p, s, end))
    return procs, beh_of, bars, marks, end


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("trace")
    ap.add_argument("out")
    ap.add_argument("title", nargs="?", default="robosched schedule")
    ap.add_argument("--data", help="write the drawn bars and marks as CSV")
    args = ap.parse_args()
    with open(args.trace, newline="") as f:
        rows = list(csv.DictReader(f))
    procs, beh_of, bars, marks, end = schedule(rows)
    if not procs:
        raise SystemExit(f"gantt.py: {args.trace}: no process events to draw")
    behaviors = list(dict.fromkeys(beh_of[p] for p in procs))
    palette = plt.get_cmap("tab10")
    colour = {b: palette(i % 10) for i, b in enumerate(behaviors)}
    y = {p: i for i, p in enumerate(procs)}

    fig, ax = plt.subplots(figsize=(12, 0.5 * len(procs) + 2))
    for kind, p, s, e in bars:
        if kind == "ready":
            ax.barh(y[p], e - s, left=s, height=0.8, color=colour[beh_of[p]], alpha=0.22, lw=0)
        elif kind == "task":
            ax.barh(y[p], e - s, left=s, height=0.8, color=colour[beh_of[p]], edgecolor="black",
                    lw=0.3)
        else:
            face, hatch = SWITCH_STYLE[kind]
            ax.barh(y[p], e - s, left=s, height=0.5, color=face, alpha=0.8, hatch=hatch,
                    edgecolor="white", lw=0.3)
    drawn = len(ax.patches)
    if drawn != len(bars):
        raise SystemExit(f"gantt.py: drew {drawn} bars of {len(bars)}")
    span = max(end, 1e-9)
    style = {"created": ("|", "black", 16), "failed": ("x", "red", 12),
             "unstable": ("$!$", "darkorange", 12)}
    for kind, p, t in marks:
        m, c, size = style[kind]
        ax.plot([t], [y[p]], marker=m, color=c, markersize=size, mew=2, clip_on=False, zorder=5)
    ax.set_xlim(-0.01 * span, 1.01 * span)  # creation marks at t = 0 stay visible
    ax.set_yticks(range(len(procs)))
    ax.set_yticklabels(procs)
    ax.set_ylim(len(procs) - 0.4, -0.6)
    ax.set_xlabel("simulated time (s)")
    ax.set_title(args.title)
    ax.grid(axis="x", alpha=0.3)
    handles = [Patch(color=colour[b], label=b) for b in behaviors]
    handles.append(Patch(color="grey", alpha=0.22, label="ready, waiting"))
    kinds = {k for k, *_ in bars}
    for k, (face, hatch) in SWITCH_STYLE.items():
        if k in kinds:
            handles.append(Patch(facecolor=face, hatch=hatch, edgecolor="white", label=k))
    for k, (m, c, _) in style.items():
        if any(mk == k for mk, *_ in marks):
            handles.append(Line2D([], [], marker=m, color=c, lw=0, mew=2, label=k))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
              frameon=False)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    if args.data:
        with open(args.data, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["kind", "process", "start_s", "end_s"])
            for kind, p, s, e in bars:
                w.writerow([kind, p, f"{s:.9f}", f"{e:.9f}"])
            for kind, p, t in marks:
                w.writerow([kind, p, f"{t:.9f}", f"{t:.9f}"])


if __name__ == "__main__":
    main()
