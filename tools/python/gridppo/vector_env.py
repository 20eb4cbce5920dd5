"""gridppo.VectorEnv: the C++ batched engine behind gymnasium 0.29's vector-env API.

    actions [N] int -> _VectorEnv.step (checked, GIL released) -> obs uint8 [N, 7, 7, 3] (Minigrid's "image"),
    reward float64 [N] (Minigrid's), terminated / truncated bool [N], info (final_observation where an episode
    ended, the mission where one began)

Autoreset is gymnasium 0.29's, "same step" in gymnasium 1.x's names: the step that ends an episode returns the next
episode's first obs, and the ended episode's last obs is in info["final_observation"][i] (with
info["_final_observation"][i] True).

Seeds: VectorEnv(n, seed=s) and reset(seed=s) give env i the layout stream (s, i), as gymnasium's reset(seed=s)
seeds env i with s + i; a seedless reset starts every env's next episode of its stream. The order is gymnasium's:
step() before the first reset() raises ResetNeeded, and every call after close() ClosedEnvironmentError.

Missions: info["mission"][i] is Minigrid's env.mission string of every env that began an episode (all of them on
reset; info["_mission"] marks which), env.missions() gives them all, and env.mission_ints the compact encoding a
policy can take ([N, 4] uint8: the target's type and colour, ...). obs_mode="dict" returns Minigrid's obs dict
instead of the image: {"image": [N, 7, 7, 3], "direction": [N], "mission": [N, 4] (the ints)}.
"""
import json

import numpy as np

from . import _gridppo
from . import spaces
from .env_errors import ClosedEnvironmentError, ResetNeeded
from .overrides import override_strings

_gym = spaces.gymnasium()
_Base = _gym.vector.VectorEnv if _gym else object

_NO_RESET = object()  # no reset_async waits for its reset_wait (a seed may be None)
SEED_MAX = 2**63 - 1  # the CLI's --seed range
# The methods that act on one env, by its index first: call() and SB3's env_method run them per env.
PER_ENV_METHODS = ("render", "get_state", "set_state", "agent_state", "set_layout")


def check_seed(value, name="seed"):
    """An int in [0, SEED_MAX] (numpy integers too), or ValueError with the CLI's message."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer in [0, {SEED_MAX}] (got {value!r})")
    if not 0 <= int(value) <= SEED_MAX:
        raise ValueError(f"{name} must be an integer in [0, {SEED_MAX}] (got {int(value)})")
    return int(value)


def _autoreset_mode():
    """gymnasium 1.x's AutoresetMode.SAME_STEP where it exists, else its value."""
    mode = getattr(getattr(_gym, "vector", None), "AutoresetMode", None)
    return mode.SAME_STEP if mode is not None else "SameStep"


class VectorEnv(_Base):
    """num_envs envs of one task stepped together by the C++ engine.

    Any env.* config key is a keyword (task, size, wall_prob, max_steps, view_size, see_through_walls,
    ensure_solvable, mission_obs); task is any id of gridppo.tasks(): a MiniGrid-* id of Minigrid 2.3.1 (e.g.
    "MiniGrid-KeyCorridorS3R1-v0") or "RobotToExit", the default; a bad key or value raises ValueError with the
    CLI's message. threads=0 uses every core. obs_mode is "image" (default) or "dict" (Minigrid's obs dict).

    copy=True (default) returns fresh arrays. copy=False returns read-only views into the engine's buffers: they
    are valid until the next step() or reset() call, which overwrites them in place.
    """

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": _autoreset_mode()}

    def __init__(self, num_envs, *, seed=0, threads=0, copy=True, obs_mode="image", **env_config):
        if obs_mode not in ("image", "dict"):
            raise ValueError(f"obs_mode must be 'image' or 'dict' (got {obs_mode!r})")
        if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer (got {num_envs!r})")
        if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)):
            raise ValueError(f"threads must be an integer (got {threads!r})")
        self._env = _gridppo._VectorEnv(int(num_envs), check_seed(seed), int(threads),
                                        override_strings(env_config, "env."))
        self.num_envs = int(num_envs)
        self.copy = bool(copy)
        self.obs_mode = obs_mode
        self.render_mode = "rgb_array"
        v = self._env.view_size
        image = spaces.box(0, 255, (v, v, 3), np.uint8)
        if obs_mode == "dict":
            self.single_observation_space = spaces.dict_space(
                {"image": image, "direction": spaces.discrete(4), "mission": spaces.box(0, 255, (4,), np.uint8)})
            self.observation_space = spaces.dict_space(
                {"image": spaces.box(0, 255, (self.num_envs, v, v, 3), np.uint8),
                 "direction": spaces.multi_discrete([4] * self.num_envs),
                 "mission": spaces.box(0, 255, (self.num_envs, 4), np.uint8)})
        else:
            self.single_observation_space = image
            self.observation_space = spaces.box(0, 255, (self.num_envs, v, v, 3), np.uint8)
        # Minigrid's action space: Discrete(7), Dynamic-Obstacles' Discrete(3); step() takes 0..6 on every task.
        self.single_action_space = spaces.discrete(self._env.num_actions)
        if _gym is not None and _gym.__version__.startswith("0."):
            _Base.__init__(self, self.num_envs, self.single_observation_space, self.single_action_space)
            self.observation_space = (self.observation_space if obs_mode == "dict" else
                                      spaces.box(0, 255, (self.num_envs, v, v, 3), np.uint8))
        self.action_space = spaces.multi_discrete([self._env.num_actions] * self.num_envs)
        self.closed = False
        self._needs_reset = True
        self._pending_actions = None
        self._pending_reset = _NO_RESET
        self._views()

    def _views(self):
        # The engine's buffers move only when reset(seed=...) rebuilds the env, so the views are made once per reset.
        e = self._env
        self._obs, self._terminal = e.obs, e.terminal_obs
        self._obs_flat, self._terminal_flat = e.obs_flat, e.terminal_obs_flat
        self._reward, self._terminated, self._truncated = e.reward, e.terminated, e.truncated
        self._done = e.done
        self._direction, self._mission_ints = e.direction, e.mission_ints
        # copy=False hands out the info's object arrays too, valid until the next step like the views: made once,
        # only the entries of the envs that ended are set and cleared (a fresh object array costs more than a
        # 4096-env step's info otherwise).
        n = self.num_envs
        self._info_arrays = None if self.copy else tuple(np.empty(n, dtype=object) for _ in range(3))
        self._info_set = np.empty(0, dtype=np.int64)

    def _out(self, a):
        return a.copy() if self.copy else a

    def _observation(self):
        if self.obs_mode == "dict":
            return {"image": self._out(self._obs), "direction": self._direction.astype(np.int64),
                    "mission": self._out(self._mission_ints)}
        return self._out(self._obs)

    def _missions_into(self, missions, rows):
        """Minigrid's env.mission of the envs `rows` (a list) into the object array `missions`; -> missions."""
        for i, m in zip(rows, self._env.missions(rows)):
            missions[i] = m
        return missions

    def _ended_info(self, idx):
        """gymnasium 0.29's info for the envs idx whose episode ended (and the missions of those that began)."""
        rows = idx.tolist()
        if self._info_arrays is None:
            final_obs, final_info, missions = (np.empty(self.num_envs, dtype=object) for _ in range(3))
            # One gather; the object array holds views of the caller's copy.
            ended = zip(rows, self._terminal[idx])
        else:
            final_obs, final_info, missions = self._info_arrays
            old = self._info_set
            final_obs[old] = None
            final_info[old] = None
            missions[old] = None
            self._info_set = idx
            ended = ((i, self._terminal[i]) for i in rows)
        for i, o in ended:
            final_obs[i] = o
            final_info[i] = {}
        self._missions_into(missions, rows)
        done = self._out(self._done)
        return {"final_observation": final_obs, "_final_observation": done,
                "final_info": final_info, "_final_info": done.copy(),
                "mission": missions, "_mission": done.copy()}

    def _open(self):
        if self.closed:
            raise ClosedEnvironmentError(f"{self!r} is closed: make a new env")
        return self._env

    def _batch_seed(self, seed):
        """reset's seed as the batch's: None, an int, or gymnasium's per-env list, which gridppo takes where it is
        [s, s + 1, ..., s + N - 1] (what reset(seed=s) gives) or all None."""
        if seed is None:
            return None
        if not isinstance(seed, (list, tuple, np.ndarray)):
            return check_seed(seed)
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed must be an int or a list of {self.num_envs} seeds, one per env (got {len(seeds)})")
        if all(v is None for v in seeds):
            return None
        first = check_seed(seeds[0], "seed[0]")
        for i, v in enumerate(seeds):
            if v is None or check_seed(v, f"seed[{i}]") != first + i:
                raise ValueError(
                    f"seed[{i}] = {v!r}: gridppo seeds the batch, so a seed list must be [s, s + 1, ..., "
                    f"s + {self.num_envs - 1}] (env i then draws from (s, i), as gymnasium's reset(seed=s) seeds "
                    f"env i with s + i); pass seed={first} for that")
        return first

    @staticmethod
    def _check_options(options):
        if options is None or (isinstance(options, dict) and not options):
            return
        if not isinstance(options, dict):
            raise ValueError(f"options must be a dict or None (got {type(options).__name__})")
        raise ValueError(f"reset options {sorted(map(str, options))} are not supported: a Minigrid env's reset "
                         "takes none")

    def reset_async(self, seed=None, options=None):
        """gymnasium's first half of reset(): the arguments are checked here, before anything changes."""
        self._open()
        self._check_options(options)
        self._pending_reset = self._batch_seed(seed)

    def reset_wait(self, seed=None, options=None):
        """-> (obs, info): the reset reset_async asked for."""
        env = self._open()
        if self._pending_reset is _NO_RESET:
            raise RuntimeError("reset_wait() must follow reset_async()")
        batch_seed, self._pending_reset = self._pending_reset, _NO_RESET
        env.reset(batch_seed)
        self._needs_reset = False
        self._views()
        n = self.num_envs
        return self._observation(), {"mission": self._missions_into(np.empty(n, dtype=object), list(range(n))),
                                     "_mission": np.ones(n, dtype=bool)}

    def reset(self, *, seed=None, options=None):
        """-> (obs, info). A seed restarts every env's layout stream from its first episode; without one, every env
        starts its next episode (the first reset gives episode 0 of the construction seed)."""
        self.reset_async(seed=seed, options=options)
        return self.reset_wait(seed=seed, options=options)

    def step_async(self, actions):
        """gymnasium's first half of step(): the actions wait for step_wait()."""
        self._open()
        if self._needs_reset:
            raise ResetNeeded("Cannot call step() before calling reset()")
        self._pending_actions = actions

    def step_wait(self):
        """-> (obs, reward, terminated, truncated, info) of the actions step_async took."""
        env = self._open()
        if self._pending_actions is None:
            raise RuntimeError("step_wait() must follow step_async()")
        actions, self._pending_actions = self._pending_actions, None
        idx = env.step(actions)
        info = self._ended_info(idx) if idx.size else {}
        return (self._observation(), self._out(self._reward), self._out(self._terminated),
                self._out(self._truncated), info)

    def step(self, actions):
        """actions: int array [num_envs] in 0..6 -> (obs, reward, terminated, truncated, info)."""
        self.step_async(actions)
        return self.step_wait()

    def reset_envs(self, indices):
        """The listed envs start their next episode; the others go on. -> every env's obs."""
        self._open().reset_envs([int(i) for i in indices])
        return self._observation()

    def call(self, name, *args, **kwargs):
        """gymnasium's call: a tuple with one result per env. A per-env method (render, get_state, set_state,
        agent_state, set_layout) runs with each env's index first; an attribute gives its value for every env."""
        self._open()
        attr = getattr(self, name)
        if not callable(attr):
            return tuple(attr for _ in range(self.num_envs))
        if name not in PER_ENV_METHODS:
            raise ValueError(f"call({name!r}): not a per-env method; those are {', '.join(PER_ENV_METHODS)}")
        return tuple(attr(i, *args, **kwargs) for i in range(self.num_envs))

    def get_attr(self, name):
        """gymnasium's get_attr: the attribute's value for every env, as a tuple."""
        return self.call(name)

    def set_attr(self, name, values):
        """gymnasium's set_attr: one value, or a list of one per env. gridppo's attributes are the batch's, so the
        values must be equal."""
        self._open()
        if isinstance(values, (list, tuple)):
            if len(values) != self.num_envs:
                raise ValueError(f"set_attr({name!r}) takes one value or {self.num_envs} (got {len(values)})")
            if any(v != values[0] for v in values):
                raise ValueError(f"set_attr({name!r}): the envs share one value of each attribute (got {values!r})")
            values = values[0]
        setattr(self, name, values)

    def missions(self):
        """Minigrid's env.mission of every env, as a list of strings."""
        return self._open().missions(list(range(self.num_envs)))

    @property
    def mission_ints(self):
        """[num_envs, 4] uint8: each env's mission as integers (OBJECT_TO_IDX / COLOR_TO_IDX values; see
        gridppo.tasks() for what each family puts there)."""
        return self._mission_ints.copy()

    def set_state(self, index, state):
        """Env `index` restarts on a Minigrid state and returns every env's obs. state is a dict of a trace
        header's fields (FORMAT_SUITE.md): "grid" (env.grid.encode(), x-major), "objects" (for the boxes'
        contents), "agent_pos", "agent_dir", "carrying", "carrying_contains", "mission", "env_extras", and
        optionally "step_count" to continue a live episode. Bad input raises ValueError naming the field; the env
        is then left as it was."""
        state = dict(state)
        step_count = int(state.pop("step_count", 0))
        self._open().set_state(int(index), json.dumps(state, default=_jsonable), step_count)
        self._needs_reset = False
        return self._observation()

    def get_state(self, index):
        """Env `index`'s state in set_state's format (grid, objects, agent, carrying, mission, env_extras)."""
        return json.loads(self._open().get_state(int(index)))

    def render(self, index=0):
        """An RGB uint8 [H, W, 3] frame of env `index`, as `gridppo render` draws it."""
        return self._open().render(int(index))

    def set_layout(self, index, walls):
        """Replay: env `index` restarts its episode with these inner walls [(x, y), ...]; -> every env's obs."""
        self._open().set_layout(int(index), [tuple(w) for w in walls])
        self._needs_reset = False
        return self._obs.copy()

    def agent_state(self, index):
        """((x, y), dir) of env `index`."""
        return self._open().agent_state(int(index))

    @property
    def max_steps(self):
        """The episode step limit in force (a Minigrid task's own unless env.max_steps overrides it)."""
        return self._open().max_steps

    @property
    def size(self):
        """The grid's longer side, border included (RobotToExit's env.size)."""
        return self._open().size

    @property
    def width(self):
        return self._open().width

    @property
    def height(self):
        return self._open().height

    @property
    def task(self):
        """The task id."""
        return self._open().task

    def close(self, **kwargs):
        """Frees the engine; any later call raises ClosedEnvironmentError (views handed out stay readable)."""
        if not self.closed:
            self.closed = True
            self._env = None

    def __repr__(self):
        if self.closed:
            return f"gridppo.VectorEnv({self.num_envs}, closed)"
        return f"gridppo.VectorEnv({self.num_envs}, task={self.task!r})"


def _jsonable(value):
    """numpy values (grid arrays, positions) as JSON takes them."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not a state value")


def tasks():
    """Every task id gridppo runs, each a dict: id, family, width, height, max_steps, actions (its action space's
    size), see_through_walls, objects (the object types its grids hold) and mission (what its mission ints
    carry)."""
    return _gridppo._tasks()
