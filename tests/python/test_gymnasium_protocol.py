"""gridppo.VectorEnv as gymnasium 0.29's vector API and its wrappers use it: seedless resets that go on to new
layouts (as Minigrid's do), seed lists, the async halves VectorEnvWrapper forwards, call/get_attr/set_attr, the
order (reset before step, nothing after close), seeds checked with the CLI's message, and the SB3-free defaults
(float64 rewards, Minigrid's action spaces)."""
import numpy as np
import pytest

import gridppo


def layouts(env, resets):
    return {env.reset()[0].tobytes() for _ in range(resets)}


def test_a_seedless_reset_draws_new_layouts_as_minigrid_does():
    # Minigrid gives 17-20 distinct layouts in 20 seedless resets of FourRooms; the first reset is episode 0.
    env = gridppo.VectorEnv(1, task="MiniGrid-FourRooms-v0", seed=3)
    first, _ = env.reset()
    assert len(layouts(env, 20)) >= 15
    np.testing.assert_array_equal(gridppo.VectorEnv(1, task="MiniGrid-FourRooms-v0", seed=3).reset()[0], first)


def test_a_seedless_reset_continues_the_stream_the_steps_use():
    # The next episode after a seedless reset is the one the env's autoreset would have started.
    a = gridppo.VectorEnv(2, task="MiniGrid-FourRooms-v0", seed=4)
    b = gridppo.VectorEnv(2, task="MiniGrid-FourRooms-v0", seed=4)
    a.reset()
    b.reset()
    again, _ = a.reset()
    b_obs = b.reset_envs([0, 1])
    np.testing.assert_array_equal(again, b_obs)


def test_seed_lists_are_the_batch_seed_or_refused():
    env = gridppo.VectorEnv(3, seed=1)
    by_int, _ = env.reset(seed=9)
    by_list, _ = env.reset(seed=[9, 10, 11])
    np.testing.assert_array_equal(by_int, by_list)
    env.reset(seed=[None, None, None])
    with pytest.raises(ValueError, match=r"seed\[2\] = 3: gridppo seeds the batch"):
        env.reset(seed=[2, 3, 3])
    with pytest.raises(ValueError, match="a list of 3 seeds"):
        env.reset(seed=[1, 2])


@pytest.mark.parametrize("seed", [-1, 2**63, 1.5, "3", True])
def test_bad_seeds_raise_value_error_with_the_clis_message(seed):
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 9223372036854775807\]"):
        gridppo.VectorEnv(2, seed=seed)
    env = gridppo.VectorEnv(2)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 9223372036854775807\]"):
        env.reset(seed=seed)


def test_reset_options_are_refused_by_name():
    env = gridppo.VectorEnv(2)
    env.reset(options={})
    with pytest.raises(ValueError, match=r"reset options \['level'\]"):
        env.reset(options={"level": 3})


def test_the_async_halves_give_what_step_and_reset_give():
    a, b = gridppo.VectorEnv(4, seed=2), gridppo.VectorEnv(4, seed=2)
    a.reset_async(seed=2)
    obs_a, _ = a.reset_wait()
    obs_b, _ = b.reset(seed=2)
    np.testing.assert_array_equal(obs_a, obs_b)
    for t in range(20):
        actions = np.arange(4) % 7
        a.step_async(actions)
        ra = a.step_wait()
        rb = b.step(actions)
        for x, y in zip(ra[:4], rb[:4]):
            np.testing.assert_array_equal(x, y)
    with pytest.raises(RuntimeError, match="step_wait"):
        a.step_wait()


def test_call_get_attr_and_set_attr():
    env = gridppo.VectorEnv(3, task="MiniGrid-Fetch-5x5-N2-v0", seed=1)
    env.reset()
    assert env.get_attr("max_steps") == (125, 125, 125)
    assert env.call("agent_state") == tuple(env.agent_state(i) for i in range(3))
    assert [f.shape for f in env.call("render")] == [env.render(0).shape] * 3
    with pytest.raises(ValueError, match="not a per-env method"):
        env.call("missions")
    env.set_attr("copy", False)
    env.set_attr("copy", [True, True, True])
    assert env.copy is True
    with pytest.raises(ValueError, match="share one value"):
        env.set_attr("copy", [True, False, True])
    with pytest.raises(ValueError, match="one value or 3"):
        env.set_attr("copy", [True])


def test_step_before_reset_and_anything_after_close_raise():
    env = gridppo.VectorEnv(2)
    with pytest.raises(gridppo.ResetNeeded):
        env.step(np.zeros(2, dtype=np.int64))
    obs, _ = env.reset()
    env.close()
    for call in (lambda: env.step(np.zeros(2, dtype=np.int64)), env.reset, lambda: env.render(0), env.missions):
        with pytest.raises(gridppo.ClosedEnvironmentError):
            call()
    assert issubclass(gridppo.ClosedEnvironmentError, gridppo.Error)
    env.close()  # closing twice is a no-op
    assert obs.shape == (2, 7, 7, 3)  # what was handed out stays readable


def test_metadata_names_the_autoreset_mode_as_gymnasium_does():
    # The step that ends an episode returns the next one's first obs: gymnasium 1.x's SAME_STEP.
    mode = gridppo.VectorEnv(1).metadata["autoreset_mode"]
    assert getattr(mode, "value", mode) == "SameStep"


def test_rewards_are_minigrids_float64():
    env = gridppo.VectorEnv(2, task="MiniGrid-Empty-5x5-v0", seed=1)
    env.reset()
    _, reward, *_ = env.step(np.array([2, 2]))
    assert reward.dtype == np.float64


def test_action_spaces_are_minigrids():
    assert gridppo.VectorEnv(2, task="MiniGrid-Dynamic-Obstacles-6x6-v0").single_action_space.n == 3
    assert gridppo.VectorEnv(2, task="MiniGrid-DoorKey-5x5-v0").single_action_space.n == 7
    assert {t["id"]: t["actions"] for t in gridppo.tasks()}["MiniGrid-Dynamic-Obstacles-5x5-v0"] == 3


def test_set_layout_refuses_what_replay_refuses():
    env = gridppo.VectorEnv(1, size=10)
    for walls, message in [([(1, 1)], r"walls\[0\] = \[1, 1\] is on the start"),
                           ([(2, 2), (8, 8)], r"walls\[1\] = \[8, 8\] is on the goal"),
                           ([(0, 3)], r"walls\[0\] = \[0, 3\] is outside 1..8")]:
        with pytest.raises(ValueError, match=message):
            env.set_layout(0, walls)
