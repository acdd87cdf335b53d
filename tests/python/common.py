"""What the Python tests share: the program and source tree they test (set by ctest)."""
import os
import subprocess
import tempfile

BINARY = os.environ.get("ROADSCHOOL_BINARY", "")
SOURCE_DIR = os.environ.get("ROADSCHOOL_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
SMOKE = os.path.join(SOURCE_DIR, "scenarios", "smoke.yaml")
HERE = os.path.dirname(os.path.abspath(__file__))


def run_cli(*args, cwd=None, env_extra=None):
    """Runs the roadschool program: (exit code, stdout, stderr)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = HERE + os.pathsep + env.get("PYTHONPATH", "")
    env.update(env_extra or {})
    p = subprocess.run([BINARY, *args], cwd=cwd or SOURCE_DIR, env=env, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def cli_error(*args):
    """The one line the program prints for bad input (exit code 2), without its "roadschool: "."""
    code, _, err = run_cli(*args)
    assert code == 2, (code, err)
    line = err.strip().splitlines()[-1]
    assert line.startswith("roadschool: "), line
    return line[len("roadschool: "):]


def temp_dir():
    return tempfile.TemporaryDirectory(prefix="roadschool-py-")


# a record's keys that are the run's wall clock or its files, not its outcome
def outcome(record):
    r = {k: v for k, v in record.items() if k not in ("meta",)}
    r.pop("duration_system", None)
    ours = dict(r.get("roadschool", {}))
    for k in ("duration_system_s", "run_log", "video"):
        ours.pop(k, None)
    r["roadschool"] = ours
    meta = dict(record.get("meta", {}))
    meta.pop("duration_system", None)
    r["meta"] = meta
    return r


def short_suite(folder, seconds=20):
    """The smoke suite with a fixed time limit of `seconds` a route (so that agents that stop end soon)."""
    with open(SMOKE) as f:
        text = f.read()
    text = text.replace("defaults:", f"defaults:\n  time_limit: {{policy: fixed, seconds: {seconds}}}", 1)
    path = os.path.join(folder, "short.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path
