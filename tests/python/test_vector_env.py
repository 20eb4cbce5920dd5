"""gridppo.VectorEnv: parity with the real Minigrid traces, gymnasium 0.29's autoreset, views, bad input, the GIL,
and memory over a million steps."""
import json
import resource
import sys
import threading
import time

import numpy as np
import pytest

import gridppo
from conftest import SHARED
from trace_replay import replay_trace


def traces():
    with open(SHARED / "golden" / "public.jsonl") as f:
        return [json.loads(line) for line in f if line.strip()]


def test_golden_traces_step_for_step():
    checked = 0
    for trace in traces():
        env = gridppo.VectorEnv(1, see_through_walls=trace.get("see_through_walls", True))
        obs = env.set_layout(0, trace["walls"])
        steps = trace["steps"]
        np.testing.assert_array_equal(obs[0].reshape(-1), steps[0]["obs"], err_msg=trace["id"])
        checked += replay_trace(env, trace)
    assert checked > 1000


def test_autoreset_returns_the_next_episodes_first_obs_and_the_final_one_in_info():
    actions = np.array([2, 0, 2, 1])  # forward, left, forward, right
    env = gridppo.VectorEnv(4, seed=7, max_steps=3)
    twin = gridppo.VectorEnv(4, seed=7, max_steps=4)  # the same episode 0, one step longer
    env.reset()
    twin.reset()
    for t in range(3):
        obs, reward, terminated, truncated, info = env.step(actions)
        twin_obs, *_ = twin.step(actions)
        if t < 2:
            assert info == {}
            np.testing.assert_array_equal(obs, twin_obs)
    assert truncated.all() and not terminated.any()
    assert info["_final_observation"].all() and info["_final_info"].all()
    for i in range(4):
        np.testing.assert_array_equal(info["final_observation"][i], twin_obs[i])
        assert env.agent_state(i) == ((1, 1), 0)  # the next episode's start
    assert obs.dtype == np.uint8 and obs.shape == (4, 7, 7, 3)
    assert reward.dtype == np.float64 and terminated.dtype == np.bool_ and truncated.dtype == np.bool_


def test_reset_with_a_seed_restarts_the_layout_stream():
    a = gridppo.VectorEnv(3, seed=1)
    first, _ = a.reset(seed=5)
    a.step(np.zeros(3, dtype=np.int64))
    again, _ = a.reset(seed=5)
    np.testing.assert_array_equal(first, again)
    other, _ = gridppo.VectorEnv(3, seed=5).reset()
    np.testing.assert_array_equal(first, other)


def test_copy_false_gives_read_only_views_that_the_next_step_overwrites():
    env = gridppo.VectorEnv(8, seed=2, copy=False)
    obs, _ = env.reset()
    with pytest.raises(ValueError):
        obs[0, 0, 0, 0] = 1
    before = obs.copy()
    obs2, reward, *_ = env.step(np.full(8, 2))
    assert np.shares_memory(obs, obs2)
    assert not np.array_equal(before, obs2)
    assert not reward.flags.writeable
    copied = gridppo.VectorEnv(8, seed=2)
    c1, _ = copied.reset()
    c2, *_ = copied.step(np.full(8, 2))
    assert not np.shares_memory(c1, c2) and c1.flags.writeable


def test_spaces_and_render():
    env = gridppo.VectorEnv(5)
    assert env.single_observation_space.shape == (7, 7, 3)
    assert env.single_observation_space.dtype == np.uint8
    assert env.single_action_space.n == 7
    assert env.observation_space.shape == (5, 7, 7, 3)
    assert list(env.action_space.nvec) == [7] * 5
    assert env.num_envs == 5
    frame = env.render(2)
    assert frame.dtype == np.uint8 and frame.shape == (320, 320, 3)
    env.close()


@pytest.mark.parametrize("actions, message", [
    (np.array([0, 1, 7, 2]), "actions[2] = 7 is not an action (0..6)"),
    (np.array([0, -1, 0, 0]), "actions[1] = -1 is not an action (0..6)"),
    (np.array([0, 1, 2]), "actions must have shape (4,) (got (3,))"),
    (np.zeros((2, 2), dtype=np.int64), "actions must have shape (4,) (got (2, 2))"),
    (np.array([0.0, 1.0, 2.0, 3.0]), "actions must be integers (got dtype float64)"),
    ([0, 1, 2, 9], "actions[3] = 9 is not an action (0..6)"),
    (np.array([0, 2**64 - 1, 0, 0], dtype=np.uint64), "actions[1] = 18446744073709551615 is not an action (0..6)"),
])
def test_bad_actions_raise_and_leave_the_state_unchanged(actions, message):
    env = gridppo.VectorEnv(4, seed=3)
    twin = gridppo.VectorEnv(4, seed=3)
    env.reset()
    twin.reset()
    good = np.array([2, 1, 2, 0])
    env.step(good)
    twin.step(good)
    states = [env.agent_state(i) for i in range(4)]
    with pytest.raises(ValueError) as e:
        env.step(actions)
    assert str(e.value) == message
    assert [env.agent_state(i) for i in range(4)] == states
    for _ in range(5):
        a = env.step(good)
        b = twin.step(good)
        for x, y in zip(a[:4], b[:4]):
            np.testing.assert_array_equal(x, y)


def test_bad_env_options_raise_the_clis_messages():
    with pytest.raises(ValueError, match="did you mean 'env.size'"):
        gridppo.VectorEnv(2, sise=10)
    with pytest.raises(ValueError, match="env.size"):
        gridppo.VectorEnv(2, size=3)
    with pytest.raises(ValueError, match="num_envs"):
        gridppo.VectorEnv(2, n_envs=4)
    with pytest.raises(ValueError, match="threads"):
        gridppo.VectorEnv(2, threads=-1)


def count_while(call, n_calls):
    """How many of n_calls calls of `call` let another Python thread run during them.

    The switch interval is set far beyond the test's length, so the interpreter never takes the GIL from a thread
    that holds it: the counting thread can only run while the main thread has released the GIL itself, that is,
    inside a call that releases it (the counting thread gives it back at every tick with a zero sleep).
    """
    ticks = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    t = threading.Thread(target=count)
    t.start()
    try:
        moved = 0
        for _ in range(n_calls):
            before = ticks[0]
            call()
            moved += ticks[0] > before
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)
    return moved


def test_step_releases_the_gil():
    env = gridppo.VectorEnv(65536, seed=1, copy=False, threads=1)  # a core left for the counting thread
    env.reset()
    actions = np.full(65536, 2)
    moved = count_while(lambda: env.step(actions), 40)
    # Held, it would be 0 (the control below); released, the OS still has to schedule the counting thread inside a
    # 2 ms step on a loaded machine, so not every step shows it.
    assert moved >= 10, moved
    # The same counter around a call that holds the GIL does not move: the measurement can fail.
    assert count_while(lambda: sum(range(200_000)), 10) == 0


def rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() // 1024


def test_rss_stays_flat_over_a_million_steps():
    env = gridppo.VectorEnv(1000, seed=4)
    env.reset()
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 7, size=(50, 1000))
    for k in range(100):
        env.step(actions[k % 50])
    start = rss_kib()
    for k in range(900):
        env.step(actions[k % 50])
    growth = rss_kib() - start
    assert growth < 4096, f"RSS grew by {growth} KiB over 900,000 steps"


@pytest.mark.parametrize("task", ["MiniGrid-Empty-8x8-v0", "MiniGrid-DoorKey-8x8-v0", "MiniGrid-LavaGapS7-v0"])
def test_minigrid_tasks_step_and_render(task):
    env = gridppo.VectorEnv(16, seed=3, task=task)
    obs, _ = env.reset()
    assert obs.shape == (16, 7, 7, 3)
    rng = np.random.default_rng(0)
    for _ in range(50):
        obs, reward, terminated, truncated, info = env.step(rng.integers(0, 7, 16))
    assert reward.dtype == np.float64
    frame = env.render(0)
    assert frame.ndim == 3 and frame.shape[0] == frame.shape[1] == 32 * env.size
    with pytest.raises(ValueError, match="RobotToExit"):
        env.set_layout(0, [])
    with pytest.raises(ValueError, match="env.task"):
        gridppo.VectorEnv(2, task="MiniGrid-Foo-v0")
