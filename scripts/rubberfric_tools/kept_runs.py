"""Runs of the binary kept under a report's folder: the scene, the log and the result files of
each run, with its CPU time and the load average, read back instead of run again on request."""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import time

from . import runner


def run_kept(binary: str, directory: str, text: str, reuse: bool,
             keep=("result.json", "timeseries.csv"), required=("result.json",)) -> dict | None:
    """Runs the scene ``text`` from ``directory/scene.toml`` into ``directory/out``, keeps the
    log and the files ``keep`` (those present) in ``directory`` and removes ``out``; returns
    ``result.json`` with ``timing.cpu_s`` (the child's user + system time) and
    ``timing.load_average`` added, or None when the run failed (its output printed). With
    ``reuse`` and every file of ``required`` kept, reads the kept result instead."""
    name = os.path.basename(os.path.normpath(directory))
    res = os.path.join(directory, "result.json")
    if reuse and all(os.path.exists(os.path.join(directory, f)) for f in required):
        with open(res) as f:
            return json.load(f)
    os.makedirs(directory, exist_ok=True)
    with open(os.path.join(directory, "scene.toml"), "w") as f:
        f.write(text)
    out = os.path.join(directory, "out")
    t0 = time.time()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run([binary, "run", os.path.join(directory, "scene.toml"), "--out", out],
                       capture_output=True, text=True, env=runner.run_env())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(os.path.join(directory, "log.txt"), "w") as f:
        f.write(p.stdout + p.stderr)
    if p.returncode != 0:
        print(f"{name}: failed ({time.time() - t0:.0f} s)\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
        return None
    for kept in keep:
        if os.path.exists(os.path.join(out, kept)):
            shutil.copy(os.path.join(out, kept), os.path.join(directory, kept))
    shutil.rmtree(out, ignore_errors=True)
    with open(res) as f:
        r = json.load(f)
    r.setdefault("timing", {})["cpu_s"] = cpu
    r["timing"]["load_average"] = os.getloadavg()[0]
    with open(res, "w") as f:
        json.dump(r, f, indent=1)
    print(f"{name}: mu = {r['mu']['mean']:.7f}, {r['timing']['wall_s']:.1f} s wall, {cpu:.1f} s CPU, "
          f"{r['solver']['newton_iterations']} Newton", flush=True)
    return r
