#!/usr/bin/python3
"""A small sweep analysed with pandas: the quantum trade-off of round robin on Setting 1.

    PYTHONPATH=build/python /usr/bin/python3 experiments/examples/python/sweep_analysis.py \
        [-o tradeoff.png] [--jobs 2]

Runs SJF and RR(20, 40, 80, 120, 160) on paper_setting1.yaml with three seeds of position and
arrival jitter (18 episodes), prints the mean total time and context switches per scheduler
and quantum, and plots both against the quantum (SJF as a flat reference line).
"""
import argparse
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import robosched  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.normpath(os.path.join(HERE, "..", "..", "scenarios", "paper_setting1.yaml"))

SWEEP = f"""name: quantum_tradeoff
base: {SCENARIO}
base_seed: 2011
jitter: {{position_m: 0.01, arrival_s: 1.0}}
axes:
  scheduler: [sjf, rr]
  quantum_s: [20, 40, 80, 120, 160]
  seeds: {{count: 3}}
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", default="tradeoff.png", help="PNG to write")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "tradeoff.yaml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(SWEEP)
        df = robosched.sweep(path, jobs=args.jobs)

    done = df[df["outcome"] == "completed"]
    summary = (done.groupby(["scheduler", "quantum_s"], dropna=False)
               .agg(total_s=("total_s", "mean"), switches=("context_switches", "mean"),
                    runs=("total_s", "size"))
               .reset_index())
    print(summary.to_string(index=False))

    rr = summary[summary["scheduler"] == "rr"].sort_values("quantum_s")
    sjf = summary[summary["scheduler"] == "sjf"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    ax1.plot(rr["quantum_s"], rr["total_s"], "o-", label="RR(q)")
    ax2.plot(rr["quantum_s"], rr["switches"], "o-", label="RR(q)")
    if not sjf.empty:
        ax1.axhline(sjf["total_s"].iloc[0], ls="--", color="grey", label="SJF")
        ax2.axhline(sjf["switches"].iloc[0], ls="--", color="grey", label="SJF")
    ax1.set_ylabel("mean total time (s)")
    ax2.set_ylabel("mean context switches")
    for ax in (ax1, ax2):
        ax.set_xlabel("quantum q (s)")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle("The quantum trade-off on Setting 1 (3 seeds)")
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
