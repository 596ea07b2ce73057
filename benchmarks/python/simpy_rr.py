#!/usr/bin/python3
"""The peer yardstick: round robin over abstract jobs as a SimPy model.

The same workload robosched runs from a `jobs:` scenario (docs/scenario-format.md), modelled the
way a SimPy user would: a source process that releases the jobs at their arrival times into a
FIFO ready queue, and a processor process that runs the head of the queue for one time slice
(or what is left of the job), then puts it back at the tail. Time is integer nanoseconds, so the
turnaround times are exact and can be compared with robosched's to the nanosecond.

The same-instant rules are robosched's defaults (docs/paper-reading.md, "Phase order inside one
instant"): jobs that arrive at the instant a slice expires enter the queue before the preempted
job (rr_arrival_order: before_preempted); a job that finishes at the instant its slice expires
is done, not preempted; a job alone in the queue at its slice's end goes on with a fresh slice.
Zero context-switch cost (the `jobs:` form's default).

Debian ships SimPy 2 (python3-simpy) for /usr/bin/python3, hence that interpreter.

    /usr/bin/python3 benchmarks/python/simpy_rr.py JOBS.yaml [--quantum 0.5]

prints one JSON object: jobs, sum and mean turnaround (ns), events and the model's wall time.
"""

import argparse
import collections
import fractions
import json
import sys
import time

from SimPy.Simulation import Process, Simulation, hold, passivate

try:
    import yaml

    _LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
except ImportError:  # pragma: no cover - Debian's python3 ships PyYAML
    yaml = None


def seconds_to_ns(seconds):
    """robosched's conversion: llround(seconds * 1e9) on the double read from the file."""
    product = fractions.Fraction(float(seconds) * 1e9)
    whole, rest = divmod(abs(product), 1)
    ns = int(whole) + (1 if rest >= fractions.Fraction(1, 2) else 0)
    return ns if product >= 0 else -ns


class Job:
    __slots__ = ("id", "arrival", "burst", "left", "done")

    def __init__(self, job_id, arrival_ns, burst_ns):
        self.id = job_id
        self.arrival = arrival_ns
        self.burst = burst_ns
        self.left = burst_ns
        self.done = None


def read_jobs(path):
    """The jobs of a robosched `jobs:` scenario, in file order."""
    if yaml is None:
        sys.exit("simpy_rr.py: PyYAML is needed to read " + path)
    with open(path, encoding="utf-8") as f:
        doc = yaml.load(f, Loader=_LOADER)
    if not isinstance(doc, dict) or not isinstance(doc.get("jobs"), list):
        sys.exit(f"simpy_rr.py: {path}: expected a scenario with a jobs: list")
    jobs = []
    for i, j in enumerate(doc["jobs"]):
        try:
            jobs.append(Job(str(j["id"]), seconds_to_ns(j.get("arrival_s", 0)),
                            seconds_to_ns(j["burst_s"])))
        except (KeyError, TypeError, ValueError) as e:
            sys.exit(f"simpy_rr.py: {path}: jobs[{i}]: expected id, arrival_s and burst_s ({e})")
    return jobs


class Source(Process):
    """Releases the jobs into the ready queue at their arrival times."""

    def run(self, jobs, cpu):
        order = sorted(range(len(jobs)), key=lambda k: (jobs[k].arrival, k))
        i = 0
        while i < len(order):
            t = jobs[order[i]].arrival
            if t > self.sim.now():
                yield hold, self, t - self.sim.now()
            # Every job of this instant at once, in file order.
            while i < len(order) and jobs[order[i]].arrival <= self.sim.now():
                cpu.ready.append(jobs[order[i]])
                i += 1
            if cpu.passive():
                self.sim.reactivate(cpu)
        cpu.source_done = True


class Processor(Process):
    """Runs the head of the ready queue for a slice at a time."""

    def __init__(self, sim, quantum_ns):
        Process.__init__(self, name="cpu", sim=sim)
        self.quantum = quantum_ns
        self.ready = collections.deque()
        self.source_done = False
        self.slices = 0

    def run(self):
        while True:
            if not self.ready:
                if self.source_done:
                    return
                yield passivate, self
                continue
            job = self.ready.popleft()
            while True:
                run = min(self.quantum, job.left)
                yield hold, self, run
                self.slices += 1
                job.left -= run
                if job.left == 0:
                    job.done = self.sim.now()
                    break
                # The slice expired: the jobs arriving now are queued first (a zero hold lets
                # every event already due at this instant run before us).
                yield hold, self, 0
                if self.ready:
                    self.ready.append(job)
                    break
                # Alone in the queue: a fresh slice, no switch.


def simulate(jobs, quantum_ns):
    sim = Simulation()
    sim.initialize()
    cpu = Processor(sim, quantum_ns)
    source = Source(name="source", sim=sim)
    sim.activate(cpu, cpu.run())
    sim.activate(source, source.run(jobs, cpu))
    sim.simulate(until=10**30)
    return cpu


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("jobs", help="a robosched scenario with a jobs: list")
    ap.add_argument("--quantum", type=float, default=0.5, help="time slice, seconds (0.5)")
    ap.add_argument("--per-job", action="store_true",
                    help="also print a line 'job ID TURNAROUND_NS' per job, in file order")
    args = ap.parse_args(argv)
    jobs = read_jobs(args.jobs)
    start = time.perf_counter()
    cpu = simulate(jobs, seconds_to_ns(args.quantum))
    wall = time.perf_counter() - start
    unfinished = [j.id for j in jobs if j.done is None]
    if unfinished:
        sys.exit(f"simpy_rr.py: jobs left unfinished: {unfinished[:5]}")
    total = sum(j.done - j.arrival for j in jobs)
    mean = fractions.Fraction(total, len(jobs)) if jobs else fractions.Fraction(0)
    print(json.dumps({
        "jobs": len(jobs),
        "sum_turnaround_ns": total,
        "mean_turnaround_ns": f"{float(mean):.3f}",
        "slices": cpu.slices,
        "events": len(jobs) + cpu.slices,
        "wall_s": round(wall, 6),
        "jobs_per_s": round(len(jobs) / wall, 1) if wall > 0 else None,
    }))
    if args.per_job:
        for j in jobs:
            print(f"job {j.id} {j.done - j.arrival}")


if __name__ == "__main__":
    main()
