"""examples/python_bc: a BC student trained in Python runs as a python: agent and as a
torchscript: agent, with the same records (one model, two runtimes, one controller)."""
import json
import os
import subprocess
import sys
import unittest

from common import SOURCE_DIR, outcome, run_cli, short_suite, temp_dir


class ExamplesTest(unittest.TestCase):
    def test_bc_trained_in_python_scores_the_same_as_python_and_torchscript_agent(self):
        with temp_dir() as d:
            suite = short_suite(d, seconds=10)
            data, model = os.path.join(d, "data"), os.path.join(d, "bc.pt")
            code, _, err = run_cli("collect", "--suite", suite, "--out", data, "--max-steps", "40")
            self.assertEqual(code, 0, err)
            p = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "python_bc", "train_bc.py"),
                                "--data", data, "--out", model, "--epochs", "1"], capture_output=True, text=True,
                               timeout=600)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("epoch 1/1: L1", p.stdout)
            runs = {}
            for name, agent in (("ts", "torchscript:" + model),
                                ("py", "python:examples.python_bc.agent:BCAgent:" + model)):
                out = os.path.join(d, name + ".json")
                code, _, err = run_cli("eval", "--suite", suite, "--agent", agent, "--jobs", "2", "--out", out,
                                       "--quiet")
                self.assertEqual(code, 0, err)
                with open(out) as f:
                    runs[name] = json.load(f)["_checkpoint"]["records"]
            self.assertEqual(len(runs["py"]), 3)
            for a, b in zip(runs["ts"], runs["py"]):
                self.assertNotIn("crashed", a["status"])
                self.assertGreater(a["roadschool"]["steps"], 100)
                self.assertEqual(outcome(a), outcome(b))


if __name__ == "__main__":
    unittest.main()
