"""The class behind gridppo.sb3.VecEnv: gridppo's engine under Stable-Baselines3 2.3.2's VecEnv protocol, as the
study's DummyVecEnv over a Minigrid env gives it.

    reset() -> obs uint8 [N, 7, 7, 3]          (the image, as DummyVecEnv stacks Minigrid's; flat=True: float32
                                                [N, 3 V^2], with mission_obs=True the 4 mission ints after it)
    step_async(actions); step_wait() -> (obs, rewards float32 [N], dones bool [N], infos: list of N dicts)

Importing this module imports stable_baselines3 where it is installed (the class then subclasses SB3's VecEnv, so
SB3 does not wrap it again); gridppo.sb3 imports it on first use, so importing gridppo never needs SB3. The class
lives at module level and names itself gridppo.sb3.VecEnv, so pickle finds it.
"""

import numpy as np

from . import spaces
from .vector_env import PER_ENV_METHODS, VectorEnv as _VectorEnv

try:  # pragma: no cover - depends on the machine
    from stable_baselines3.common.vec_env import VecEnv as _Base
except ImportError:
    _Base = object


class VecEnv(_Base):
    """SB3 VecEnv over num_envs gridppo envs. flat=False (default): uint8 image obs [7, 7, 3], the space of the
    study's DummyVecEnv; flat=True: float32 [3 V^2] (+4 with mission_obs=True). Other kwargs are
    gridppo.VectorEnv's (seed, threads, task and the env options)."""

    def __init__(self, num_envs, *, flat=False, **kwargs):
        if kwargs.get("obs_mode", "image") != "image":
            raise ValueError("gridppo.sb3.VecEnv takes image obs: flat=True flattens them (and carries mission_obs)")
        if kwargs.get("mission_obs") and not flat:
            raise ValueError("mission_obs=True needs flat=True: the mission's 4 ints follow the flattened image")
        self._venv = _VectorEnv(num_envs, copy=False, **kwargs)
        self.flat = bool(flat)
        v = self._venv._env.view_size
        if self.flat:
            observation_space = spaces.box(0, 255, (int(self._venv._obs_flat.shape[1]),), np.float32)
        else:
            observation_space = spaces.box(0, 255, (v, v, 3), np.uint8)
        action_space = spaces.discrete(self._venv._env.num_actions)
        n = int(num_envs)
        if _Base is object:
            # SB3 2.3.2 VecEnv.__init__'s fields.
            self.num_envs = n
            self.observation_space = observation_space
            self.action_space = action_space
            self.reset_infos = [{} for _ in range(n)]
            self._seeds = [None for _ in range(n)]
            self._options = [{} for _ in range(n)]
            self.render_mode = None
        else:
            _Base.__init__(self, n, observation_space, action_space)
        self._actions = None

    def _obs(self, flat_rows, image_rows):
        return flat_rows.astype(np.float32) if self.flat else image_rows.copy()

    def reset(self):
        """DummyVecEnv.reset: the seeds of seed() and the options of set_options() are used once."""
        seeds = list(self._seeds)
        self._venv.reset(seed=None if all(s is None for s in seeds) else seeds, options=self._options[0] or None)
        self._seeds = [None for _ in range(self.num_envs)]
        self._options = [{} for _ in range(self.num_envs)]
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._obs(self._venv._obs_flat, self._venv._obs)

    def step_async(self, actions):
        self._actions = np.asarray(actions).reshape(self.num_envs)

    def step_wait(self):
        _, reward, terminated, truncated, _ = self._venv.step(self._actions)
        dones = terminated | truncated
        infos = [{"TimeLimit.truncated": bool(truncated[i] and not terminated[i])} for i in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = self._obs(self._venv._terminal_flat[i], self._venv._terminal[i])
        # DummyVecEnv's reward buffer is float32.
        return self._obs(self._venv._obs_flat, self._venv._obs), reward.astype(np.float32), dones.copy(), infos

    def step(self, actions):
        self.step_async(actions)
        return self.step_wait()

    def seed(self, seed=None):
        """SB3's VecEnv.seed: env i gets seed + i at the next reset (a random seed when None)."""
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._seeds = [seed + i for i in range(self.num_envs)]
        return self._seeds

    def set_options(self, options=None):
        """SB3's VecEnv.set_options, checked here: a Minigrid env's reset takes no options."""
        options = {} if options is None else options
        for o in (options if isinstance(options, list) else [options]):
            _VectorEnv._check_options(o)
        self._options = [{} for _ in range(self.num_envs)]

    def close(self):
        self._venv.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self._venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        if sorted(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError(f"set_attr({attr_name!r}, indices={indices!r}): the envs share one value of each "
                             "attribute, so set it on all of them (indices=None)")
        setattr(self._venv, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        """One result per listed env. "reset" starts those envs' next episodes (each result (obs, {})); a per-env
        method (render, get_state, set_state, agent_state, set_layout) runs with each env's index first."""
        idx = self._get_indices(indices)
        if method_name == "reset":
            if method_args or method_kwargs:
                raise ValueError("env_method('reset') takes no arguments here: seed() seeds the next reset")
            self._venv.reset_envs(idx)
            return [(self._obs(self._venv._obs_flat[i], self._venv._obs[i]), {}) for i in idx]
        if method_name not in PER_ENV_METHODS:
            raise ValueError(f"env_method({method_name!r}): not a per-env method; those are reset, "
                             f"{', '.join(PER_ENV_METHODS)}")
        method = getattr(self._venv, method_name)
        return [method(i, *method_args, **method_kwargs) for i in idx]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        return [self._venv.render(i) for i in range(self.num_envs)]

    def _get_indices(self, indices):
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]


VecEnv.__module__ = "gridppo.sb3"
