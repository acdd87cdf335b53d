"""python: agents in the leaderboard runner: scored and recorded as the same agent in C++."""
import json
import os
import unittest

from common import SMOKE, cli_error, outcome, run_cli, short_suite, temp_dir


def records(path):
    with open(path) as f:
        return json.load(f)["_checkpoint"]["records"]


class PythonAgentTest(unittest.TestCase):
    def test_python_agent_with_two_jobs_scores_as_the_cpp_agent(self):
        with temp_dir() as d:
            py_out, cpp_out = os.path.join(d, "py.json"), os.path.join(d, "cpp.json")
            suite = short_suite(d)
            code, _, err = run_cli("eval", "--suite", suite, "--agent", "python:fixture_agents:Scripted",
                                   "--jobs", "2", "--out", py_out, "--quiet")
            self.assertEqual(code, 0, err)
            code, _, err = run_cli("eval", "--suite", suite, "--agent", "scripted:0,0.5,0@6;0,0,1@4",
                                   "--jobs", "2", "--out", cpp_out, "--quiet")
            self.assertEqual(code, 0, err)
            py, cpp = records(py_out), records(cpp_out)
            self.assertEqual(len(py), 3)
            for a, b in zip(py, cpp):
                self.assertEqual(outcome(a), outcome(b))
            with open(py_out) as f:
                results = json.load(f)
            self.assertEqual(results["sensors"], ["carla_camera", "carla_gnss", "carla_imu", "carla_speedometer"])

    def test_an_exception_in_run_step_is_an_agent_crash_with_its_message(self):
        with temp_dir() as d:
            out = os.path.join(d, "crash.json")
            code, _, err = run_cli("eval", "--suite", short_suite(d), "--agent", "python:fixture_agents:Crashes",
                                   "--out", out, "--quiet")
            self.assertEqual(code, 0, err)
            for r in records(out):
                self.assertEqual(r["status"], "Failed - Agent crashed")
                self.assertIn("ZeroDivisionError: on purpose (fixture_agents.py:", r["roadschool"]["failure_message"])

    def test_bad_python_agents_are_refused_in_one_line(self):
        with temp_dir() as d:
            out = os.path.join(d, "x.json")
            msg = cli_error("eval", "--suite", SMOKE, "--agent", "python:no_such_module:Agent", "--out", out)
            self.assertIn("cannot import no_such_module (ModuleNotFoundError: No module named 'no_such_module'", msg)
            msg = cli_error("eval", "--suite", SMOKE, "--agent", "python:fixture_agents:Nobody", "--out", out)
            self.assertEqual(msg, "agent 'python:fixture_agents:Nobody': fixture_agents has no Nobody")
            msg = cli_error("eval", "--suite", SMOKE, "--agent", "python:fixture_agents", "--out", out)
            self.assertIn("write python:package.module:ClassName", msg)
            msg = cli_error("eval", "--suite", SMOKE, "--agent", "python:fixture_agents:Teacherless", "--out", out)
            self.assertIn("asks for privileged world state", msg)
            self.assertFalse(os.path.exists(out))

    def test_privileged_python_agent_gets_the_world(self):
        with temp_dir() as d:
            out = os.path.join(d, "p.json")
            code, _, err = run_cli("eval", "--suite", short_suite(d), "--agent", "python:fixture_agents:Teacherless",
                                   "--track", "privileged", "--out", out, "--quiet")
            self.assertEqual(code, 0, err)
            for r in records(out):
                self.assertEqual(r["status"], "Failed - Agent timed out")  # it held the brake, and saw the world
                self.assertEqual(r["roadschool"]["steps"], 400)


if __name__ == "__main__":
    unittest.main()
