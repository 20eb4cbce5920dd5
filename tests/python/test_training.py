"""Training, evaluation and checkpoints from Python: the same run directory as the CLI's, resume, the callback,
Ctrl-C, the GIL, and policies that act exactly as `gridppo eval` does."""
import csv
import json
import os
import signal
import threading
import tomllib

import numpy as np
import pytest

import gridppo
from conftest import SMALL_RUN, cli
from test_vector_env import count_while

TIME_KEYS = {"time/fps", "time/time_elapsed", "time/rss_mib", "seconds"}


def progress_rows(run):
    with open(run / "progress.csv") as f:
        return [{k: v for k, v in row.items() if k not in TIME_KEYS} for row in csv.DictReader(f)]


def without_seconds(d):
    return {k: (without_seconds(v) if isinstance(v, dict) else v) for k, v in d.items() if k != "seconds"}


def run_state(path):
    """A checkpoint's (for a run directory, its latest one's) tensors as bytes but for the wall-clock times
    (learner.seconds), and its metadata but for the CRC that covers them: what a bit-exact run reproduces."""
    tensors, metadata = gridppo.load_checkpoint(path)
    return ({k: v.tobytes() for k, v in tensors.items() if k != "learner.seconds"},
            {k: v for k, v in metadata.items() if k != "crc32"})


def test_python_train_gives_the_clis_run_directory(trained_run, tmp_path):
    py = tmp_path / "run"  # the same directory name as the CLI's: the learning curve's title shows it
    r = gridppo.train("phase1", seed=3, overrides=SMALL_RUN, out=py)
    assert r.out_dir == str(py) and not r.stopped and r.timesteps == 4096
    for name in ["config.toml", "learning_curve.png"] + [f"checkpoints/{f}" for f in os.listdir(trained_run / "checkpoints")]:
        if name.endswith(".safetensors"):
            assert run_state(py / name) == run_state(trained_run / name), name
        else:
            assert (py / name).read_bytes() == (trained_run / name).read_bytes(), name
    assert progress_rows(py) == progress_rows(trained_run)
    cli_eval = json.loads((trained_run / "eval.json").read_text())
    assert without_seconds(json.loads((py / "eval.json").read_text())) == without_seconds(cli_eval)
    assert without_seconds(r.eval) == without_seconds(cli_eval)


def test_callback_sees_every_update_and_can_stop_then_resume_is_bit_exact(trained_run, tmp_path):
    seen = []

    def stop_after_five(update, metrics):
        seen.append(update)
        assert metrics["time/iterations"] == update and "train/approx_kl" in metrics
        return update < 5

    run = tmp_path / "run"
    r = gridppo.train("phase1", seed=3, overrides=SMALL_RUN, out=run, callback=stop_after_five)
    assert r.stopped and r.timesteps == 5 * 256 and seen == [1, 2, 3, 4, 5]
    r2 = gridppo.train(resume=run)
    assert not r2.stopped and r2.timesteps == 4096
    assert run_state(run) == run_state(trained_run)
    assert progress_rows(run) == progress_rows(trained_run)


def test_ctrl_c_stops_after_the_update_with_a_checkpoint(tmp_path):
    run = tmp_path / "run"
    main = threading.main_thread().ident

    def interrupt_at_three(update, metrics):
        if update == 3:
            signal.pthread_kill(main, signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        gridppo.train("phase1", seed=3, overrides=SMALL_RUN, out=run, callback=interrupt_at_three)
    with open(run / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    assert 3 <= len(rows) <= 4  # the update the signal arrived in is finished and checkpointed
    assert gridppo.load_checkpoint(run / "checkpoints" / "latest.safetensors")[0]["learner.counters"][0] == len(rows)


def test_train_releases_the_gil(tmp_path):
    overrides = dict(SMALL_RUN, **{"run.total_timesteps": 8192})
    assert count_while(lambda: gridppo.train("phase1", overrides=overrides, out=tmp_path / "run"), 1) == 1


def test_evaluate_returns_eval_jsons_keys(trained_run):
    got = gridppo.evaluate(trained_run, episodes=300)
    want = json.loads(cli("eval", trained_run, "--episodes", 300, "--json").stdout)
    assert without_seconds(got) == without_seconds(want)
    assert {"success_rate", "mean_steps", "optimality_ratio", "study"} <= set(got)


def numpy_forward(tensors, cfg, obs):
    """The actor's logits from load_checkpoint's arrays alone: VecNormalize's frozen statistics, then the MLP."""
    norm = cfg["norm"]
    x = (obs.reshape(len(obs), -1).astype(np.float64) - tensors["vecnorm.obs_mean"]) / np.sqrt(
        tensors["vecnorm.obs_var"] + norm["epsilon"])
    x = np.clip(x, -norm["clip_obs"], norm["clip_obs"])
    act = {"tanh": np.tanh, "relu": lambda z: np.maximum(z, 0)}[cfg["policy"]["activation"]]
    layer = 0
    while f"mlp_extractor.policy_net.{layer}.weight" in tensors:
        x = act(x @ tensors[f"mlp_extractor.policy_net.{layer}.weight"].T.astype(np.float64)
                + tensors[f"mlp_extractor.policy_net.{layer}.bias"])
        layer += 2
    return x @ tensors["action_net.weight"].T.astype(np.float64) + tensors["action_net.bias"]


def test_checkpoint_tensors_and_policy_act_as_eval_does(trained_run):
    tensors, meta = gridppo.load_checkpoint(trained_run)
    cfg = tomllib.loads(meta["config"])
    assert meta["gridppo"].startswith("gridppo-checkpoint")
    assert tensors["action_net.weight"].shape == (7, 64) and tensors["action_net.weight"].dtype == np.float32
    assert tensors["vecnorm.obs_mean"].dtype == np.float64 and tensors["vecnorm.obs_mean"].shape == (147,)

    # eval's clean protocol with one episode per env is exactly this loop: env e runs episode 0 of the eval seed's
    # layout stream, greedy actions, a failure counts max_steps.
    policy = gridppo.Policy(trained_run)
    episodes = 200
    env_cfg = cfg["env"]
    env = gridppo.VectorEnv(episodes, seed=policy.eval_seed, **{k: v for k, v in env_cfg.items() if k != "n_envs"})
    obs, _ = env.reset()
    steps = np.zeros(episodes, dtype=np.int64)
    success = np.zeros(episodes, dtype=bool)
    running = np.ones(episodes, dtype=bool)
    agree = total = 0
    for _ in range(env.max_steps):
        actions = policy.predict(obs)
        ref = numpy_forward(tensors, cfg, obs).argmax(axis=1)
        agree += int((ref == actions)[running].sum())
        total += int(running.sum())
        obs, reward, terminated, truncated, _ = env.step(actions)
        steps[running] += 1
        success |= running & terminated & (reward > 0)
        running &= ~(terminated | truncated)
        if not running.any():
            break
    result = gridppo.evaluate(trained_run, episodes=episodes)
    assert success.mean() == result["success_rate"]
    assert np.where(success, steps, env.max_steps).mean() == result["mean_steps"]
    # float64 numpy against the engine's float32 kernels: only near-ties may differ.
    assert agree / total > 0.99, (agree, total)
    values = policy.value(obs)
    assert values.dtype == np.float32 and values.shape == (episodes,)
