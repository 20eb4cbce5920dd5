"""gridppo.sb3.VecEnv against SB3 2.3.2's DummyVecEnv semantics over the study's Minigrid env, field by field (SB3
itself is not installed here: importing gridppo must not need it, and the adapter falls back to a duck-typed
class with SB3 VecEnv's fields)."""
import pickle
import sys

import numpy as np
import pytest

import gridppo


def test_importing_gridppo_does_not_import_sb3():
    assert "stable_baselines3" not in sys.modules


def test_reset_gives_the_studys_image_obs():
    # The study's DummyVecEnv over Minigrid's image: Box(0, 255, (7, 7, 3), uint8), stacked as uint8 [N, 7, 7, 3].
    venv = gridppo.sb3.VecEnv(3, seed=2)
    obs = venv.reset()
    assert obs.dtype == np.uint8 and obs.shape == (3, 7, 7, 3)
    raw, _ = gridppo.VectorEnv(3, seed=2).reset()
    np.testing.assert_array_equal(obs, raw)
    space = venv.observation_space
    assert space.shape == (7, 7, 3) and space.dtype == np.uint8 and venv.action_space.n == 7
    assert venv.num_envs == 3
    assert isinstance(gridppo.sb3.VecEnv, type) and isinstance(venv, gridppo.sb3.VecEnv)


def test_flat_obs_are_an_option():
    venv = gridppo.sb3.VecEnv(3, seed=2, flat=True)
    obs = venv.reset()
    assert obs.dtype == np.float32 and obs.shape == (3, 147) and venv.observation_space.shape == (147,)
    raw, _ = gridppo.VectorEnv(3, seed=2).reset()
    np.testing.assert_array_equal(obs, raw.reshape(3, -1).astype(np.float32))
    with pytest.raises(ValueError, match="mission_obs=True needs flat=True"):
        gridppo.sb3.VecEnv(2, task="MiniGrid-GoToDoor-5x5-v0", mission_obs=True)


@pytest.mark.parametrize("flat", [False, True])
def test_step_wait_matches_dummy_vec_env_field_by_field(flat):
    # DummyVecEnv: done = terminated or truncated; info["TimeLimit.truncated"] = truncated and not terminated on
    # every step; on done, info["terminal_observation"] = the ended episode's last obs and obs = the next first obs;
    # rewards float32 (its buffer's dtype).
    n = 4
    venv = gridppo.sb3.VecEnv(n, seed=5, max_steps=3, flat=flat)
    ref = gridppo.VectorEnv(n, seed=5, max_steps=3)
    venv.reset()
    ref.reset()
    shape = lambda o: o.reshape(o.shape[0], -1).astype(np.float32) if flat else o
    actions = np.array([2, 1, 0, 2])
    saw_done = False
    for t in range(7):
        venv.step_async(actions)
        obs, rewards, dones, infos = venv.step_wait()
        r_obs, r_rew, r_term, r_trunc, r_info = ref.step(actions)
        np.testing.assert_array_equal(obs, shape(r_obs))
        assert rewards.dtype == np.float32
        np.testing.assert_array_equal(rewards, r_rew.astype(np.float32))
        assert dones.dtype == np.bool_
        np.testing.assert_array_equal(dones, r_term | r_trunc)
        assert isinstance(infos, list) and len(infos) == n
        for i, info in enumerate(infos):
            assert info["TimeLimit.truncated"] == bool(r_trunc[i] and not r_term[i])
            if dones[i]:
                saw_done = True
                term = info["terminal_observation"]
                want = r_info["final_observation"][i]
                np.testing.assert_array_equal(term, want.reshape(-1).astype(np.float32) if flat else want)
            else:
                assert "terminal_observation" not in info
    assert saw_done


def test_returned_arrays_are_the_callers():
    venv = gridppo.sb3.VecEnv(2, seed=1)
    venv.reset()
    obs, rewards, dones, _ = venv.step(np.array([2, 2]))
    obs2, rewards2, dones2, _ = venv.step(np.array([1, 1]))
    assert not np.shares_memory(obs, obs2) and not np.shares_memory(rewards, rewards2)
    assert not np.shares_memory(dones, dones2)


def test_a_seedless_reset_goes_on_to_new_layouts():
    # What every SB3 learn() call does: reset() without a seed. Minigrid then draws a new layout each time.
    venv = gridppo.sb3.VecEnv(1, task="MiniGrid-FourRooms-v0", seed=1)
    layouts = {venv.reset().tobytes() for _ in range(20)}
    assert len(layouts) >= 15


def test_seed_seeds_the_next_reset_only():
    venv = gridppo.sb3.VecEnv(3, task="MiniGrid-FourRooms-v0", seed=1)
    venv.reset()
    assert venv.seed(7) == [7, 8, 9]
    first = venv.reset()
    np.testing.assert_array_equal(first, gridppo.VectorEnv(3, task="MiniGrid-FourRooms-v0", seed=7).reset()[0])
    assert not np.array_equal(venv.reset(), first)  # the seed was used once
    venv.seed(7)
    np.testing.assert_array_equal(venv.reset(), first)


def test_set_options_is_checked():
    venv = gridppo.sb3.VecEnv(2, seed=1)
    venv.set_options({})
    venv.set_options(None)
    with pytest.raises(ValueError, match="reset options"):
        venv.set_options({"difficulty": 2})


def test_env_method_and_set_attr_honour_indices():
    venv = gridppo.sb3.VecEnv(3, task="MiniGrid-FourRooms-v0", seed=1)
    before = venv.reset()
    (obs, info), = venv.env_method("reset", indices=[1])
    now = venv._venv._obs.copy()
    np.testing.assert_array_equal(now[[0, 2]], before[[0, 2]])
    assert not np.array_equal(now[1], before[1]) and info == {}
    np.testing.assert_array_equal(obs, now[1])
    assert [s["agent_pos"] for s in venv.env_method("get_state", indices=[0, 2])] == [
        venv._venv.get_state(0)["agent_pos"], venv._venv.get_state(2)["agent_pos"]]
    assert len(venv.env_method("render", indices=2)) == 1
    with pytest.raises(ValueError, match="not a per-env method"):
        venv.env_method("missions", indices=[0])
    venv.set_attr("copy", False)
    with pytest.raises(ValueError, match="share one value"):
        venv.set_attr("copy", True, indices=[0])


def test_vec_env_helpers():
    venv = gridppo.sb3.VecEnv(2, seed=1)
    assert venv.env_is_wrapped(object) == [False, False]
    assert venv.get_attr("max_steps") == [400, 400]
    assert venv.get_attr("max_steps", indices=1) == [400]
    assert len(venv.get_images()) == 2
    venv.close()


def test_the_class_pickles_by_name():
    cls = gridppo.sb3.VecEnv
    assert cls.__module__ == "gridppo.sb3" and cls.__qualname__ == "VecEnv"
    assert pickle.loads(pickle.dumps(cls)) is cls


def test_dynamic_obstacles_has_minigrids_three_actions():
    venv = gridppo.sb3.VecEnv(2, task="MiniGrid-Dynamic-Obstacles-5x5-v0")
    assert venv.action_space.n == 3
