"""The one comparison of a gridppo VectorEnv with a recorded Minigrid trace, for the test modules that replay the
shared golden files: the trace's actions from its loaded start, each step's obs (the final observation where the
episode ends), reward (float64, Minigrid's, exactly), flags and pose."""
import numpy as np


def replay_trace(env, trace):
    """Steps env 0 through the trace's actions up to its episode's end; -> the number of steps compared."""
    steps = trace["steps"]
    checked = 0
    for t, action in enumerate(trace["actions"]):
        want = steps[t + 1]
        obs, reward, terminated, truncated, info = env.step(np.array([action]))
        done = terminated[0] or truncated[0]
        seen = info["final_observation"][0] if done else obs[0]
        where = f"{trace['id']} step {t + 1}"
        np.testing.assert_array_equal(seen.reshape(-1), want["obs"], err_msg=where)
        assert reward.dtype == np.float64 and reward[0] == want["reward"], where
        assert (terminated[0], truncated[0]) == (want["terminated"], want["truncated"]), where
        if not done:
            assert env.agent_state(0) == (tuple(want["agent_pos"]), want["agent_dir"]), where
        checked += 1
        if done:  # the trace goes on without autoreset; the vector env starts the next episode here
            break
    return checked
