"""gridppo.sb3.VecEnv: gridppo's engine behind Stable-Baselines3's VecEnv protocol (SB3 2.3.2's DummyVecEnv).

    reset() -> obs uint8 [N, 7, 7, 3]          (as the study's DummyVecEnv over Minigrid gives it; flat=True:
                                                float32 [N, 147], [N, 151] with mission_obs=True)
    step_async(actions); step_wait() -> (obs, rewards float32 [N], dones bool [N], infos: list of N dicts)

As DummyVecEnv gives them: every info has "TimeLimit.truncated" (truncated and not terminated); an env whose
episode ended has "terminal_observation" (the ended episode's last obs) and the returned obs is the next episode's
first. seed(s) seeds the next reset, a seedless reset goes on to each env's next episode, and env_method("reset",
indices=...) resets the listed envs only. The class (gridppo/sb3_vec_env.py) subclasses stable_baselines3's VecEnv
where SB3 is importable, and is imported on first use of gridppo.sb3.VecEnv, so importing gridppo never needs SB3.
"""


def __getattr__(name):
    if name == "VecEnv":
        from .sb3_vec_env import VecEnv
        return VecEnv
    raise AttributeError(f"module 'gridppo.sb3' has no attribute {name!r}")
