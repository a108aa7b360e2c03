"""Real rmxd processes for the Python client's and the dashboard's tests (python/tests, tests/web).
Every daemon runs on a DDS domain of its test module's own (the built-in loopback config), with its
store in pytest's tmp_path, and is killed by PID when the test (or module) is done. ctest sets
RMX_BIN_DIR, RMX_SOURCE_DIR and PYTHONPATH."""

import json
import os
import signal
import subprocess
import time

import pytest

BIN = os.environ.get("RMX_BIN_DIR", "build/bin")
SRC = os.environ.get("RMX_SOURCE_DIR", ".")


def wait_until(pred, timeout, step=0.1, what="condition"):
    """Polls `pred` until it returns something true (returned) or `timeout` seconds pass (fails)."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        try:
            last = pred()
            if last:
                return last
        except Exception as e:  # a daemon not answering yet
            last = e
        time.sleep(step)
    pytest.fail(f"timed out after {timeout} s waiting for {what} (last: {last!r})")


class Daemon:
    def __init__(self, robot, domain, config, store, log):
        self.robot, self.domain = robot, domain
        self.log_path = log
        env = {k: v for k, v in os.environ.items() if k != "CYCLONEDDS_URI"}  # the built-in loopback config
        self._log = open(log, "ab")
        self.proc = subprocess.Popen([f"{BIN}/rmxd", "--config", config, "--domain", str(domain), "--store", store,
                                      "--robot-id", robot], stdout=self._log, stderr=subprocess.STDOUT, env=env)

    def kill(self, sig=signal.SIGKILL):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._log.close()

    def log(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode("utf-8", "replace")[-4000:]


class Team:
    """Starts rmxd processes and kills every one it started."""

    def __init__(self, domain, workdir):
        self.domain, self.workdir = domain, workdir
        self.daemons = {}

    def start(self, robot, config, wait=True, **overrides):
        """config: a path, or a dict written to a file (overrides update a path's JSON)."""
        if isinstance(config, dict) or overrides:
            doc = config if isinstance(config, dict) else json.load(open(config))
            doc = {**doc, **overrides}
            path = os.path.join(self.workdir, f"{robot}.json")
            with open(path, "w") as f:
                json.dump(doc, f)
            config = path
        d = Daemon(robot, self.domain, config, os.path.join(self.workdir, f"{robot}.db"),
                   os.path.join(self.workdir, f"{robot}.log"))
        self.daemons[robot] = d
        if wait:
            try:
                wait_until(lambda: d.proc.poll() is None and fresh_client(self.domain, robot, 2).stats(), 40,
                           what=f"{robot} to answer")
            except BaseException:
                print(self.logs())
                raise
        return d

    def stop(self):
        for d in self.daemons.values():
            d.kill()

    def logs(self):
        return "".join(f"--- {r} (exit {d.proc.poll()})\n{d.log()}\n" for r, d in self.daemons.items())


def fresh_client(domain, robot, timeout):
    """A client with a DDS participant of its own, for one attempt of a wait: a participant that missed
    the daemons' discovery under load (CI saw one not match a live robot for 20 s) is not asked again;
    the next attempt discovers them afresh. The participant is deleted with the client."""
    import rmx
    return rmx.Client(domain=domain, robot=robot, timeout=timeout)


def demo_config(name):
    return os.path.join(SRC, "config", "demo", f"{name}.json")


def sim_rows(*args):
    """rmx-sim's CSV as (features, X, labels, context_ids) numpy arrays."""
    import numpy as np
    out = subprocess.run([f"{BIN}/rmx-sim", "--seed", "7", "--objects", "6", *args], check=True, capture_output=True,
                         text=True, timeout=30).stdout.splitlines()
    header = out[0].split(",")
    label_col = header.index("label")
    ctx_col = header.index("context_id") if "context_id" in header else None
    feature_cols = [i for i, h in enumerate(header) if i not in (label_col, ctx_col)]
    rows = [line.split(",") for line in out[1:] if line]
    X = np.array([[float(r[i]) for i in feature_cols] for r in rows])
    labels = [r[label_col] for r in rows]
    ctx = [r[ctx_col] for r in rows] if ctx_col is not None else None
    return [header[i] for i in feature_cols], X, labels, ctx


def demo_team_fixture(domain, workdir):
    """robot-a (RGB) and robot-b (HSV) from config/demo, each holding the other's colour model; a
    generator for a pytest fixture (the team is killed when it resumes)."""
    team = Team(domain, workdir)
    try:
        team.start("robot-a", demo_config("robot-a"))
        team.start("robot-b", demo_config("robot-b"))
        for me, peer in (("robot-a", "robot-b"), ("robot-b", "robot-a")):
            wait_until(lambda: any(m["learner"] == "color" for m in fresh_client(domain, me, 3).models(peer=peer)), 40,
                       what=f"{me} to hold {peer}'s colour model")
    except BaseException:
        print(team.logs())
        team.stop()
        raise
    try:
        yield team
    finally:
        team.stop()
