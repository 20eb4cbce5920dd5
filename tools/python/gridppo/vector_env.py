"""gridppo.VectorEnv: the C++ batched engine behind gymnasium 0.29's vector-env API.

    actions [N] int -> _VectorEnv.step (checked, GIL released) -> obs uint8 [N, 7, 7, 3] (Minigrid's "image"),
    reward float32 [N], terminated / truncated bool [N], info (final_observation where an episode ended)

Autoreset is gymnasium 0.29's: the step that ends an episode returns the next episode's first obs, and the ended
episode's last obs is in info["final_observation"][i] (with info["_final_observation"][i] True).
"""
import numpy as np

from . import _gridppo
from . import spaces
from .overrides import override_strings

_gym = spaces.gymnasium()
_Base = _gym.vector.VectorEnv if _gym else object




class VectorEnv(_Base):
    """num_envs RobotToExit envs stepped together by the C++ engine.

    Any env.* config key is a keyword (task, size, wall_prob, max_steps, view_size, see_through_walls,
    ensure_solvable); task is a Minigrid id (e.g. "MiniGrid-DoorKey-8x8-v0") or "RobotToExit", the default;
    a bad key or value raises ValueError with the CLI's message. threads=0 uses every core.

    copy=True (default) returns fresh arrays. copy=False returns read-only views into the engine's buffers: they
    are valid until the next step() or reset() call, which overwrites them in place.
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": "next_step"}

    def __init__(self, num_envs, *, seed=0, threads=0, copy=True, **env_config):
        self._env = _gridppo._VectorEnv(int(num_envs), int(seed), int(threads),
                                        override_strings(env_config, "env."))
        self.num_envs = int(num_envs)
        self.copy = bool(copy)
        self.render_mode = "rgb_array"
        v = self._env.view_size
        self.single_observation_space = spaces.box(0, 255, (v, v, 3), np.uint8)
        self.single_action_space = spaces.discrete(7)
        if _gym is not None and _gym.__version__.startswith("0."):
            _Base.__init__(self, self.num_envs, self.single_observation_space, self.single_action_space)
        self.observation_space = spaces.box(0, 255, (self.num_envs, v, v, 3), np.uint8)
        self.action_space = spaces.multi_discrete([7] * self.num_envs)
        self.closed = False
        self._views()

    def _views(self):
        # The engine's buffers move only when reset(seed=...) rebuilds the env, so the views are made once per reset.
        e = self._env
        self._obs, self._terminal = e.obs, e.terminal_obs
        self._reward, self._terminated, self._truncated = e.reward, e.terminated, e.truncated

    def _out(self, a):
        return a.copy() if self.copy else a

    def reset(self, *, seed=None, options=None):
        """-> (obs, info). A seed restarts every env's layout stream from its first episode."""
        self._env.reset(None if seed is None else int(seed))
        self._views()
        return self._out(self._obs), {}

    def step(self, actions):
        """actions: int array [num_envs] in 0..6 -> (obs, reward, terminated, truncated, info)."""
        info = {}
        if self._env.step(actions):
            done = self._terminated | self._truncated
            idx = done.nonzero()[0]
            final_obs = np.empty(self.num_envs, dtype=object)
            final_info = np.empty(self.num_envs, dtype=object)
            # One gather copies every ended episode's last obs; the object array then holds views of that copy.
            for i, o in zip(idx.tolist(), self._terminal[idx]):
                final_obs[i] = o
                final_info[i] = {}
            info = {"final_observation": final_obs, "_final_observation": done,
                    "final_info": final_info, "_final_info": done.copy()}
        return (self._out(self._obs), self._out(self._reward), self._out(self._terminated),
                self._out(self._truncated), info)

    def render(self, index=0):
        """An RGB uint8 [H, W, 3] frame of env `index`, as `gridppo render` draws it."""
        return self._env.render(int(index))

    def set_layout(self, index, walls):
        """Replay: env `index` restarts its episode with these inner walls [(x, y), ...]; -> every env's obs."""
        self._env.set_layout(int(index), [tuple(w) for w in walls])
        return self._obs.copy()

    def agent_state(self, index):
        """((x, y), dir) of env `index`."""
        return self._env.agent_state(int(index))

    @property
    def max_steps(self):
        """The episode step limit in force (a Minigrid task's own unless env.max_steps overrides it)."""
        return self._env.max_steps

    @property
    def size(self):
        """The grid's side, border included."""
        return self._env.size

    def close(self, **kwargs):
        self.closed = True

    def __repr__(self):
        return f"gridppo.VectorEnv({self.num_envs})"
