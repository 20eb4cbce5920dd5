"""gridppo.sb3.VecEnv against SB3 2.3.2's DummyVecEnv semantics, field by field (SB3 itself is not installed here:
importing gridppo must not need it, and the adapter falls back to a duck-typed class)."""
import sys

import numpy as np

import gridppo


def test_importing_gridppo_does_not_import_sb3():
    assert "stable_baselines3" not in sys.modules


def test_reset_gives_flat_float32_obs():
    venv = gridppo.sb3.VecEnv(3, seed=2)
    obs = venv.reset()
    assert obs.dtype == np.float32 and obs.shape == (3, 147)
    raw, _ = gridppo.VectorEnv(3, seed=2).reset()
    np.testing.assert_array_equal(obs, raw.reshape(3, -1).astype(np.float32))
    assert venv.num_envs == 3
    assert venv.observation_space.shape == (147,) and venv.action_space.n == 7
    assert isinstance(gridppo.sb3.VecEnv, type) and isinstance(venv, gridppo.sb3.VecEnv)


def test_step_wait_matches_dummy_vec_env_field_by_field():
    # DummyVecEnv: done = terminated or truncated; info["TimeLimit.truncated"] = truncated and not terminated on
    # every step; on done, info["terminal_observation"] = the ended episode's last obs and obs = the next first obs.
    n = 4
    venv = gridppo.sb3.VecEnv(n, seed=5, max_steps=3)
    ref = gridppo.VectorEnv(n, seed=5, max_steps=3)
    venv.reset()
    ref.reset()
    actions = np.array([2, 1, 0, 2])
    saw_done = False
    for t in range(7):
        venv.step_async(actions)
        obs, rewards, dones, infos = venv.step_wait()
        r_obs, r_rew, r_term, r_trunc, r_info = ref.step(actions)
        assert obs.dtype == np.float32 and obs.shape == (n, 147)
        np.testing.assert_array_equal(obs, r_obs.reshape(n, -1).astype(np.float32))
        assert rewards.dtype == np.float32
        np.testing.assert_array_equal(rewards, r_rew)
        assert dones.dtype == np.bool_
        np.testing.assert_array_equal(dones, r_term | r_trunc)
        assert isinstance(infos, list) and len(infos) == n
        for i, info in enumerate(infos):
            assert info["TimeLimit.truncated"] == bool(r_trunc[i] and not r_term[i])
            if dones[i]:
                saw_done = True
                term = info["terminal_observation"]
                assert term.dtype == np.float32 and term.shape == (147,)
                np.testing.assert_array_equal(term, r_info["final_observation"][i].reshape(-1).astype(np.float32))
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


def test_vec_env_helpers():
    venv = gridppo.sb3.VecEnv(2, seed=1)
    assert venv.env_is_wrapped(object) == [False, False]
    assert venv.get_attr("max_steps") == [400, 400]
    assert len(venv.get_images()) == 2
    venv.close()
