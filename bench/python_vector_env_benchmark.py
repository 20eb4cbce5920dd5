#!/usr/bin/env python3
"""Python VectorEnv.step throughput against `gridppo bench env`, in the same run.

    random actions [reps][N] -> gridppo.VectorEnv(N).step (copy=True, then copy=False) -> env steps/s
    the same N and threads through `gridppo bench env` (C++ only)                  -> env steps/s -> ratios

Each figure is the median of --repeats timed windows of --seconds; the C++ and Python windows alternate, so host
load moves both alike. Run with the package on the path:
    PYTHONPATH=build/release/tools/python python3 bench/python_vector_env_benchmark.py --cli build/release/tools/gridppo
"""
import argparse
import json
import statistics
import subprocess
import time

import numpy as np

import gridppo


def python_steps_per_s(env, actions, seconds):
    env.reset()
    steps, k = 0, 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        env.step(actions[k % len(actions)])
        k += 1
        steps += env.num_envs
    return steps / (time.perf_counter() - t0)


def cli_steps_per_s(cli, envs, threads, seconds):
    out = subprocess.run([cli, "bench", "env", "--envs", str(envs), "--threads", str(threads), "--seconds",
                          str(seconds)], check=True, capture_output=True, text=True).stdout
    line = next(l for l in out.splitlines() if l.startswith("{"))
    return json.loads(line)["steps_per_s"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cli", default="gridppo")
    p.add_argument("--envs", type=int, default=4096)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seconds", type=float, default=1.0)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 7, size=(64, a.envs)).astype(np.uint8)
    envs = {copy: gridppo.VectorEnv(a.envs, seed=1, threads=a.threads, copy=copy) for copy in (True, False)}
    figures = {"cpp": [], "copy": [], "view": []}
    for _ in range(a.repeats):
        figures["cpp"].append(cli_steps_per_s(a.cli, a.envs, a.threads, a.seconds))
        figures["copy"].append(python_steps_per_s(envs[True], actions, a.seconds))
        figures["view"].append(python_steps_per_s(envs[False], actions, a.seconds))
    med = {k: statistics.median(v) for k, v in figures.items()}
    print(json.dumps({"envs": a.envs, "threads": a.threads, "repeats": a.repeats,
                      "cpp_steps_per_s": med["cpp"], "python_copy_steps_per_s": med["copy"],
                      "python_view_steps_per_s": med["view"], "copy_ratio": med["copy"] / med["cpp"],
                      "view_ratio": med["view"] / med["cpp"]}))


if __name__ == "__main__":
    main()
