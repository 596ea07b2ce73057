#!/usr/bin/python3
"""robosched against its peer yardstick, a SimPy model of the same round-robin workload.

    /usr/bin/python3 benchmarks/python/compare_rr.py [--build build] [--jobs 20000]

1. `bench_scaling --write_jobs` writes the job list of the engine-scaling benchmark
   (BM_JobsEpisode: Poisson arrivals with a 6 s mean gap, bursts uniform in 0.5-10.5 s, on a
   millisecond grid) as a scenario under RR(0.5 s);
2. `robosched run FILE --format csv -v` simulates it end to end (parse included), timed; its
   `cpu:` line on stderr gives the simulation's own CPU time, the like-for-like figure;
3. simpy_rr.py simulates the same file with SimPy, timed (its simulation alone, not its
   reading of the file);
4. the two mean turnarounds are compared to the nanosecond (the sums of the integer turnaround
   times must be equal), and the throughputs (jobs per second of CPU time, the best of
   --repeat runs) are printed: end to end (process start, parse, simulation, output) and
   simulation against simulation.

Exit status 1 when the turnarounds differ. Needs Debian's python3-simpy (for /usr/bin/python3)
and a build with the robosched and bench_scaling targets.
"""

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def robosched_sum_ns(csv_text):
    """Sum of flow_s over the processes of `robosched run --format csv`, in integer ns."""
    lines = csv_text.strip().splitlines()
    header = lines[0].split(",")
    col = header.index("flow_s")
    total = 0
    for line in lines[1:]:
        whole, _, frac = line.split(",")[col].partition(".")
        total += int(whole) * 10**9 + int(frac.ljust(9, "0")[:9])
    return total, len(lines) - 1


def simulation_cpu(stderr_text):
    """The simulation's CPU seconds from `robosched run -v` (its `cpu: ... simulate X s` line)."""
    for line in stderr_text.splitlines():
        m = re.search(r"cpu: load [0-9.]+ s, simulate ([0-9.]+) s", line)
        if m:
            return float(m.group(1))
    sys.exit("compare_rr.py: `robosched run -v` printed no cpu: line")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="the CMake build dir")
    ap.add_argument("--jobs", type=int, default=20000, help="number of jobs (20000)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each, best kept (3)")
    args = ap.parse_args(argv)
    robosched = os.path.join(args.build, "experiments", "robosched")
    bench = os.path.join(args.build, "benchmarks", "bench_scaling")
    for exe in (robosched, bench):
        if not os.access(exe, os.X_OK):
            sys.exit(f"compare_rr.py: {exe} is missing; build the robosched and bench_scaling "
                     "targets first")
    sys.path.insert(0, HERE)
    import simpy_rr  # noqa: E402 (needs SimPy, so only now)

    with tempfile.TemporaryDirectory() as tmp:
        jobs_file = os.path.join(tmp, "jobs.yaml")
        subprocess.run([bench, f"--write_jobs={jobs_file}", f"--jobs={args.jobs}"], check=True)

        # CPU time (user + system), best of --repeat: the machine may be shared.
        def children_cpu():
            r = resource.getrusage(resource.RUSAGE_CHILDREN)
            return r.ru_utime + r.ru_stime

        ours = ours_sim = None
        for _ in range(args.repeat):
            start = children_cpu()
            done = subprocess.run([robosched, "run", jobs_file, "--format", "csv", "-v"],
                                  check=True, capture_output=True, text=True)
            cpu = children_cpu() - start
            out = done.stdout
            ours = cpu if ours is None else min(ours, cpu)
            sim = simulation_cpu(done.stderr)
            ours_sim = sim if ours_sim is None else min(ours_sim, sim)
        our_sum, our_jobs = robosched_sum_ns(out)

        jobs = simpy_rr.read_jobs(jobs_file)
        peer = None
        for _ in range(args.repeat):
            for j in jobs:
                j.left, j.done = j.burst, None
            start = time.process_time()
            simpy_rr.simulate(jobs, simpy_rr.seconds_to_ns(0.5))
            cpu = time.process_time() - start
            peer = cpu if peer is None else min(peer, cpu)
        peer_sum = sum(j.done - j.arrival for j in jobs)

    same = our_sum == peer_sum and our_jobs == len(jobs)
    print(json.dumps({
        "jobs": len(jobs),
        "robosched": {"mean_turnaround_ns": our_sum / our_jobs, "sum_turnaround_ns": our_sum,
                      "cpu_s_end_to_end": round(ours, 4), "jobs_per_s": round(our_jobs / ours),
                      "cpu_s_simulation": round(ours_sim, 4),
                      "jobs_per_s_simulation": round(our_jobs / ours_sim)},
        "simpy": {"mean_turnaround_ns": peer_sum / len(jobs), "sum_turnaround_ns": peer_sum,
                  "cpu_s_simulation": round(peer, 4), "jobs_per_s": round(len(jobs) / peer)},
        "same_turnaround": same,
        "throughput_ratio_end_to_end": round(peer / ours, 2),
        "throughput_ratio_simulation": round(peer / ours_sim, 2),
    }, indent=2))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
