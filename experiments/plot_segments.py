#!/usr/bin/env python3
"""Plots for single-shot learning (docs/learning.md); written by `robosched learn/generalize --plot`.

  plot_segments.py segments SAMPLES.csv OBJECTS.csv OUT.png
      Demonstration samples coloured by frame, like the paper's Fig. 2: object-frame segments in
      warm colours (one per frame), transfer segments in blue shades. SAMPLES.csv columns:
      t,x,y,z,gripper,segment,kind,frame (s, m); OBJECTS.csv: id,type,x,y,z,hull_radius_m.
  plot_segments.py repro ORIGINAL.csv REPRO.csv OBJECTS_ORIGINAL.csv OBJECTS_NEW.csv OUT.png
      Reproduction in the original scene (the demonstration) against the new scene's, with the
      objects of both, like the paper's Fig. 3. Trajectory CSVs: t,x,y,z,qw,qx,qy,qz,gripper.
  plot_segments.py repro ORIGINAL.csv REPRO.csv OBJECTS_ORIGINAL.csv OBJECTS_NEW.csv OUT.png \
                   OTHER.csv REPRO_LABEL OTHER_LABEL
      The same with a second reproduction in the new scene (the other transfer representation),
      dashed, and the speed of both over time below.

Needs matplotlib (Debian: python3-matplotlib; run with /usr/bin/python3). Only the standard
library otherwise.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def draw_objects(ax3, ax2, objects, style, label_suffix=""):
    for o in objects:
        x, y, z = float(o["x"]), float(o["y"]), float(o["z"])
        marker = "^" if o["type"] == "arm" else "s"
        ax3.scatter([x], [y], [z], marker=marker, s=60, edgecolors="k", facecolors=style, zorder=5)
        ax3.text(x, y, z + 0.02, o["id"] + label_suffix, fontsize=7)
        ax2.add_patch(plt.Circle((x, y), float(o["hull_radius_m"]), fill=False, ls=":", color="gray"))
        ax2.scatter([x], [y], marker=marker, s=50, edgecolors="k", facecolors=style, zorder=5)
        ax2.annotate(o["id"] + label_suffix, (x, y), fontsize=7, xytext=(4, 4), textcoords="offset points")


def label_axes(ax3, ax2):
    """Metre labels on the 3D and top views; the top view at equal scale."""
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("y [m]")
    ax2.set_aspect("equal")


def segments(samples_csv, objects_csv, out):
    rows = read(samples_csv)
    objects = read(objects_csv)
    fig = plt.figure(figsize=(12, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    warm = plt.get_cmap("autumn")
    cool = plt.get_cmap("winter")
    frames = sorted({r["frame"] for r in rows if r["kind"] == "object"})
    transfers = sorted({r["frame"] for r in rows if r["kind"] == "transfer"})
    seen = set()
    for seg in sorted({int(r["segment"]) for r in rows}):
        pts = [r for r in rows if int(r["segment"]) == seg]
        kind, frame = pts[0]["kind"], pts[0]["frame"]
        if kind == "object":
            color = warm(frames.index(frame) / max(1, len(frames)))
        else:
            color = cool(transfers.index(frame) / max(1, len(transfers)))
        label = f"{kind}: {frame}" if (kind, frame) not in seen else None
        seen.add((kind, frame))
        xs = [float(p["x"]) for p in pts]
        ys = [float(p["y"]) for p in pts]
        zs = [float(p["z"]) for p in pts]
        ax3.scatter(xs, ys, zs, s=3, color=color, label=label)
        ax2.scatter(xs, ys, s=3, color=color, label=label)
    draw_objects(ax3, ax2, objects, "white")
    label_axes(ax3, ax2)
    ax2.set_title("top view; dotted: frame hulls d_max")
    ax2.legend(fontsize=7, loc="best", markerscale=4)
    fig.suptitle("Segmented demonstration: object frames (warm) and transfer frames (blue)")
    fig.tight_layout()
    fig.savefig(out, dpi=130)


def repro(original_csv, repro_csv, obj_original_csv, obj_new_csv, out, other_csv=None,
          repro_label="new scene", other_label="other"):
    a, b = read(original_csv), read(repro_csv)
    curves = [(a, "tab:gray", "-", "original scene"), (b, "tab:red", "-", repro_label)]
    if other_csv:
        curves.append((read(other_csv), "tab:blue", "--", other_label))
    fig = plt.figure(figsize=(12, 8 if other_csv else 5))
    rows_n = 2 if other_csv else 1
    ax3 = fig.add_subplot(rows_n, 2, 1, projection="3d")
    ax2 = fig.add_subplot(rows_n, 2, 2)
    for rows, color, ls, label in curves:
        xs = [float(r["x"]) for r in rows]
        ys = [float(r["y"]) for r in rows]
        zs = [float(r["z"]) for r in rows]
        ax3.plot(xs, ys, zs, color=color, ls=ls, lw=1, label=label)
        ax2.plot(xs, ys, color=color, ls=ls, lw=1, label=label)
    draw_objects(ax3, ax2, read(obj_original_csv), "lightgray")
    draw_objects(ax3, ax2, read(obj_new_csv), "tomato", "'")
    label_axes(ax3, ax2)
    ax2.legend(fontsize=8)
    if other_csv:
        axv = fig.add_subplot(2, 1, 2)
        for rows, color, ls, label in curves:
            ts = [float(r["t"]) for r in rows]
            ps = [(float(r["x"]), float(r["y"]), float(r["z"])) for r in rows]
            v = [0.0]
            for k in range(1, len(ps)):
                dt = ts[k] - ts[k - 1]
                d = sum((ps[k][i] - ps[k - 1][i]) ** 2 for i in range(3)) ** 0.5
                v.append(d / dt if dt > 0 else 0.0)
            axv.plot(ts, v, color=color, ls=ls, lw=0.8, label=label)
        axv.set_xlabel("t [s]")
        axv.set_ylabel("TCP speed [m/s]")
        axv.legend(fontsize=8)
    fig.suptitle("Generalization: reproduction in the original and in the new scene")
    fig.tight_layout()
    fig.savefig(out, dpi=100 if other_csv else 130)


def main(argv):
    if len(argv) == 5 and argv[1] == "segments":
        segments(*argv[2:])
    elif len(argv) in (7, 10) and argv[1] == "repro":
        repro(*argv[2:])
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
