"""pytest for the Python binding: the package comes from the build tree (PYTHONPATH), the CLI and the shared
reference data from the environment ctest sets (GRIDPPO_CLI, GRIDPPO_SHARED_DIR)."""
import os
import pathlib
import subprocess

import pytest

CLI = os.environ.get("GRIDPPO_CLI", "gridppo")
SHARED = pathlib.Path(os.environ.get("GRIDPPO_SHARED_DIR", pathlib.Path(__file__).parents[3] / "shared"))

# A small phase 1 run: 16 updates of 256 steps, a checkpoint after each, a short final evaluation.
SMALL_RUN = {"ppo.n_steps": 256, "run.total_timesteps": 4096, "run.checkpoint_every": 1, "run.eval_episodes": 100}


def cli(*args, check=True):
    return subprocess.run([CLI, *map(str, args)], check=check, capture_output=True, text=True)


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory):
    """One small run trained through the CLI, shared by the tests that only read it."""
    out = tmp_path_factory.mktemp("cli_run") / "run"
    sets = [a for k, v in SMALL_RUN.items() for a in ("--set", f"{k}={v}")]
    cli("train", "--preset", "phase1", "--seed", 3, *sets, "--quiet", "--out", out)
    return out
