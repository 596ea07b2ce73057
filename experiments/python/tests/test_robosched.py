"""The Python module against the CLI: same results, same error messages (ctest -R python)."""

import csv
import io
import json
import os
import subprocess
import tempfile
import threading
import time
import unittest

import numpy
import pandas

import robosched

SOURCE = os.environ.get("ROBOSCHED_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", "..", ".."))
CLI = os.environ.get("ROBOSCHED_CLI", os.path.join(SOURCE, "build", "experiments", "robosched"))
SCENARIOS = os.path.join(SOURCE, "experiments", "scenarios")
SETTING1 = os.path.join(SCENARIOS, "paper_setting1.yaml")
EXAMPLE2 = os.path.join(SCENARIOS, "examples", "02_pick_place_preempt.yaml")
DEMO_RED = os.path.join(SOURCE, "experiments", "demos", "pick_red")


def cli(*args, check=True):
    r = subprocess.run([CLI, *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"robosched {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def cli_error(*args):
    """The exit code and the message: what `robosched: error:` prints, or the first line of a
    command-line error (CLI11 prints those itself)."""
    r = cli(*args, check=False)
    lines = [l for l in r.stderr.splitlines() if l.startswith("robosched: error: ")]
    if lines:
        return r.returncode, lines[0][len("robosched: error: "):]
    return r.returncode, r.stderr.splitlines()[0] if r.stderr else ""


def small_sweep(folder):
    path = os.path.join(folder, "small.yaml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(f"name: small\nbase: {SETTING1}\nbase_seed: 7\n"
                "jitter: {position_m: 0.005, arrival_s: 0.5}\n"
                "axes:\n  scheduler: [sjf, rr]\n  quantum_s: [40, 80]\n"
                "  seeds: {count: 2}\n")
    return path


class SimulateTest(unittest.TestCase):
    def test_same_as_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            trace = os.path.join(tmp, "trace.csv")
            summary = json.loads(cli("run", SETTING1, "--scheduler", "rr", "--quantum", "40",
                                     "--format", "json", "--trace", trace).stdout)
            rows = list(csv.DictReader(io.StringIO(
                cli("run", SETTING1, "--scheduler", "rr", "--quantum", "40",
                    "--format", "csv").stdout)))
            with open(trace, encoding="utf-8") as f:
                trace_rows = list(csv.DictReader(f))
        r = robosched.simulate(SETTING1, scheduler="rr", quantum_s=40)
        self.assertEqual(r.outcome, "completed")
        self.assertEqual(r.scheduler, summary["scheduler"])
        self.assertEqual(r.total_s, float(summary["total_s"]))
        self.assertEqual(r.switches, summary["context_switches"])
        self.assertGreater(r.switches, 0)
        self.assertEqual(len(r.processes), len(rows))
        for mine, theirs in zip(r.processes, rows):
            self.assertEqual(mine["process"], theirs["process"])
            self.assertEqual(mine["preemptions"], int(theirs["preemptions"]))
            self.assertEqual(mine["flow_s"], float(theirs["flow_s"]))
            self.assertEqual(mine["ready_total_s"], float(theirs["ready_total_s"]))
        self.assertEqual([(e["time_s"], e["process"], e["event"], e["detail"]) for e in r.trace],
                         [(float(e["time_s"]), e["process"], e["event"], e["detail"])
                          for e in trace_rows])
        df = r.to_pandas()
        self.assertIsInstance(df, pandas.DataFrame)
        self.assertEqual(list(df.columns), list(rows[0].keys()))
        self.assertAlmostEqual(df["flow_s"].mean(), summary["mean_flow_s"], places=6)

    def test_scheduler_changes_result(self):
        sjf = robosched.simulate(SETTING1, scheduler="sjf")
        rr = robosched.simulate(SETTING1, scheduler="rr", quantum_s=20)
        self.assertLess(sjf.switches, rr.switches)

    def test_errors_are_the_clis(self):
        with tempfile.TemporaryDirectory() as tmp:
            bad = os.path.join(tmp, "bad.yaml")
            with open(SETTING1, encoding="utf-8") as f:
                text = f.read()
            with open(bad, "w", encoding="utf-8") as f:
                f.write(text.replace("linear_speed_m_per_s: 0.01", "linear_speed_m_per_s: fast"))
            rc, message = cli_error("run", bad)
            with self.assertRaises(ValueError) as ctx:
                robosched.simulate(bad)
            self.assertEqual(str(ctx.exception), message)
            self.assertIn("linear_speed_m_per_s", message)
        with self.assertRaisesRegex(ValueError, "^--quantum: the time slice must be > 0 seconds"):
            robosched.simulate(SETTING1, scheduler="rr", quantum_s=-1)
        with self.assertRaisesRegex(ValueError, "^--scheduler: "):
            robosched.simulate(SETTING1, scheduler="lottery")
        with self.assertRaisesRegex(ValueError, "^scenario: File does not exist"):
            robosched.simulate(os.path.join(SCENARIOS, "missing.yaml"))

    def test_gil_released(self):
        # While simulate runs in a thread, this thread keeps running Python.
        done = threading.Event()
        ticks = []

        def work():
            robosched.sweep(small_sweep(tmp), jobs=1)
            done.set()

        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.monotonic()
            robosched.sweep(small_sweep(tmp), jobs=1)
            alone = time.monotonic() - t0
            t = threading.Thread(target=work)
            t.start()
            while not done.is_set():
                ticks.append(time.monotonic())
                time.sleep(0.001)
            t.join()
        gaps = numpy.diff(ticks) if len(ticks) > 1 else numpy.array([alone])
        # Holding the GIL through the C++ call would stall this loop for the whole call.
        self.assertGreater(len(ticks), 5)
        self.assertLess(gaps.max(), max(0.5 * alone, 0.05) if alone > 0.2 else 1.0)


class SweepTest(unittest.TestCase):
    def test_same_as_cli(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = small_sweep(tmp)
            out = os.path.join(tmp, "results.csv")
            cli("sweep", path, "-o", out, "--jobs", "1", "--quiet")
            expected = pandas.read_csv(out)
            seen = []
            df = robosched.sweep(path, jobs=2, progress=lambda d, n: seen.append((d, n)))
            pandas.testing.assert_frame_equal(df, expected)
            self.assertEqual(len(df), 6)  # (sjf + rr x 2 quanta) x 2 seeds
            self.assertEqual(seen[-1], (6, 6))
            part = robosched.sweep(path, points=(2, 4))
            # (pandas infers the dtypes of the subset alone: an all-rr quantum column is int)
            pandas.testing.assert_frame_equal(part.reset_index(drop=True),
                                              expected.iloc[2:4].reset_index(drop=True),
                                              check_dtype=False)
            rc, message = cli_error("sweep", path, "-o", os.path.join(tmp, "r2.csv"), "--points", "5:3")
            with self.assertRaises(ValueError) as ctx:
                robosched.sweep(path, points="5:3")
            self.assertEqual(str(ctx.exception), message)


class ValidateTest(unittest.TestCase):
    def test_same_as_cli(self):
        with tempfile.TemporaryDirectory() as tmp:
            report = os.path.join(tmp, "report.json")
            r = cli("validate", EXAMPLE2, "--quiet", "--report", report,
                    "--add-obstacle", "0.9,0.9,0.1,0.05,0.05,0.05", check=False)
            self.assertIn(r.returncode, (0, 1), r.stderr)  # 1: a motion failed (still a report)
            with open(report, encoding="utf-8") as f:
                expected = json.load(f)
        got = robosched.validate(EXAMPLE2, obstacles=[(0.9, 0.9, 0.1, 0.05, 0.05, 0.05)])
        self.assertEqual(got, expected)
        self.assertTrue(got["motions"])
        rc, message = cli_error("validate", EXAMPLE2, "--add-obstacle", "1,2,3")
        with self.assertRaises(ValueError) as ctx:
            robosched.validate(EXAMPLE2, obstacles=["1,2,3"])
        self.assertIn(str(ctx.exception), message)


class LearningTest(unittest.TestCase):
    def test_learn_and_generalize_as_cli(self):
        demo = os.path.join(DEMO_RED, "demo.csv")
        scene = os.path.join(DEMO_RED, "scene.yaml")
        with tempfile.TemporaryDirectory() as tmp:
            cli_yaml = os.path.join(tmp, "pick_red.yaml")
            cli("learn", demo, "--scene", scene, "-o", cli_yaml)
            b = robosched.learn(demo, scene)
            self.assertEqual(b.name, "pick_red")
            mine = os.path.join(tmp, "mine.yaml")
            b.save(mine)
            with open(cli_yaml, "rb") as f1, open(mine, "rb") as f2:
                self.assertEqual(f1.read(), f2.read())
            with open(scene, encoding="utf-8") as f:
                first_object = next(l.split(":", 1)[1].strip() for l in f
                                    if l.strip().startswith("- id:"))
            out = os.path.join(tmp, "repro.csv")
            cli("generalize", cli_yaml, "--scene", scene, "-o", out,
                "--shift", f"{first_object}=0.05,-0.02,0,15")
            expected = numpy.loadtxt(out, delimiter=",", skiprows=1)
            got = robosched.generalize(b, scene, shifts={first_object: (0.05, -0.02, 0, 15)})
            self.assertEqual(got.shape, expected.shape)
            self.assertEqual(got.shape[1], 9)
            self.assertTrue(numpy.array_equal(got, expected))
            unshifted = robosched.generalize(cli_yaml, scene)
            self.assertFalse(numpy.array_equal(unshifted, got))
            rc, message = cli_error("generalize", cli_yaml, "--scene", scene, "-o", out,
                                    "--shift", "nothing=1,2")
            with self.assertRaises(ValueError) as ctx:
                robosched.generalize(b, scene, shifts=["nothing=1,2"])
            self.assertEqual(str(ctx.exception), message)


if __name__ == "__main__":
    unittest.main()
