"""Training, evaluation and checkpoints from Python, on the CLI's own code paths.

    train(...)        -> the same run directory, checkpoints and resume as `gridppo train`  -> RunResult
    evaluate(run)     -> the dict `gridppo eval --json` prints
    Policy(run)       -> predict(obs) / value(obs) with the frozen normalization, in C++
    load_checkpoint() -> ({name: numpy array}, metadata)
"""
import dataclasses
import json
import os

import numpy as np

from . import _gridppo
from .overrides import override_strings


@dataclasses.dataclass
class RunResult:
    out_dir: str
    stopped: bool          # ended early (callback returned False)
    timesteps: int
    train_seconds: float
    eval: dict             # `gridppo eval --json`'s keys for the final policy (empty when not evaluated)


def _path(p):
    return os.fspath(p) if p else ""


def load_checkpoint(path):
    """A checkpoint's tensors as numpy arrays, by name, and its metadata (config TOML, policy JSON, format); a run
    directory means its latest checkpoint."""
    return _gridppo.load_checkpoint(os.fspath(path))




def train(preset="phase1", *, seed=None, out=None, overrides=None, config=None, resume=None, quiet=True, verbose=0,
          callback=None):
    """Trains one run, exactly as `gridppo train` does (same run directory, checkpoints, eval.json, summary.md).

    overrides: {"ppo.lr": 3e-4, ...}, applied like --set. resume="runs/x" continues that run from its latest
    checkpoint. callback(update, metrics) runs after every update's checkpoint; returning False stops the run there.
    The GIL is released while training; Ctrl-C stops after the current update, with a checkpoint, then raises
    KeyboardInterrupt.
    """
    r = _gridppo._train(preset, seed, _path(out), override_strings(overrides), _path(config), _path(resume),
                        bool(quiet), int(verbose), callback)
    return RunResult(r["out_dir"], r["stopped"], r["timesteps"], r["train_seconds"],
                     json.loads(r["eval_json"]) if r["eval_json"] else {})


def evaluate(run_or_checkpoint, episodes=5000, seed=None, deterministic=True):
    """The clean and study evaluations of a run's latest checkpoint (or a checkpoint file): `eval --json`'s dict."""
    return json.loads(_gridppo._evaluate(os.fspath(run_or_checkpoint), int(episodes), seed, bool(deterministic)))


class Policy:
    """A checkpoint's policy: obs (uint8 [B, 7, 7, 3] or [B, 147], or float) -> actions / values, in C++."""

    def __init__(self, run_or_checkpoint):
        self._policy = _gridppo._Policy(os.fspath(run_or_checkpoint))

    def predict(self, obs, deterministic=True):
        """Actions int64 [B]: argmax, or draws (deterministic=False) keyed by the run's seed and this call."""
        return self._policy.predict(np.asarray(obs), bool(deterministic))

    def value(self, obs):
        """V(obs) float32 [B]."""
        return self._policy.value(np.asarray(obs))

    @property
    def config_toml(self):
        return self._policy.config_toml

    @property
    def eval_seed(self):
        """The seed of the layout stream `gridppo eval` evaluates on."""
        return self._policy.eval_seed
