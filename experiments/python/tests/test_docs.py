"""The README's Python snippet and the sweep-analysis example run as written."""

import os
import re
import subprocess
import sys
import tempfile
import unittest

SOURCE = os.environ.get("ROBOSCHED_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def run_python(args, cwd):
    env = dict(os.environ)
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=300)


class DocsTest(unittest.TestCase):
    def test_readme_snippet(self):
        with open(os.path.join(SOURCE, "README.md"), encoding="utf-8") as f:
            readme = f.read()
        section = readme.split("## Use it from Python", 1)[1].split("\n## ", 1)[0]
        blocks = re.findall(r"```python\n(.*?)```", section, re.S)
        self.assertEqual(len(blocks), 1)
        r = run_python(["-c", blocks[0]], cwd=SOURCE)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(r.stdout.startswith("completed "), r.stdout)
        self.assertIn("preemptions", r.stdout)
        self.assertIn("total_s", r.stdout)

    def test_sweep_analysis_example(self):
        with tempfile.TemporaryDirectory() as tmp:
            png = os.path.join(tmp, "tradeoff.png")
            script = os.path.join(SOURCE, "experiments", "examples", "python", "sweep_analysis.py")
            r = run_python([script, "-o", png, "--jobs", "2"], cwd=tmp)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        rows = [l.split() for l in r.stdout.splitlines() if l.strip().startswith(("rr ", "sjf "))]
        self.assertEqual(len(rows), 6)  # sjf once, rr at five quanta
        self.assertTrue(all(row[-1] == "3" for row in rows), r.stdout)  # three seeds each


if __name__ == "__main__":
    unittest.main()
