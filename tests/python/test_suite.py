"""The MiniGrid suite from Python: gridppo.tasks(), set_state / get_state on the real Minigrid's recorded states
(every suite trace replayed step for step through VectorEnv), missions in info and in the dict obs, and
gridppo.sb3.VecEnv on every id."""
import gzip
import json

import numpy as np
import pytest

import gridppo
from conftest import SHARED
from trace_replay import replay_trace

SUITE = sorted((SHARED / "golden_suite").glob("*_public.jsonl.gz"))
MINIGRID_IDS = [t["id"] for t in gridppo.tasks() if t["id"] != "RobotToExit"]


def suite_traces(path):
    with gzip.open(path, "rt") as f:
        return [json.loads(line) for line in f if line.strip()]


def test_tasks_lists_every_minigrid_id_with_its_settings():
    tasks = {t["id"]: t for t in gridppo.tasks()}
    assert len(tasks) == 76 and "RobotToExit" in tasks
    assert len(SUITE) == 70
    for path in SUITE:
        assert path.name.replace("_public.jsonl.gz", "") in tasks
    kc = tasks["MiniGrid-KeyCorridorS3R1-v0"]
    assert (kc["family"], kc["width"], kc["height"], kc["max_steps"], kc["see_through_walls"]) == (
        "KeyCorridor", 7, 3, 270, False)
    assert kc["objects"] == ["door", "key", "ball"]
    assert tasks["MiniGrid-MultiRoom-N4-S5-v0"]["max_steps"] == 120  # registered with six rooms


@pytest.mark.parametrize("path", SUITE, ids=lambda p: p.name.split("_")[0])
def test_set_state_replays_the_recorded_minigrid_states(path):
    """Each trace's recorded start state loaded with set_state, then its actions: obs, reward, flags and pose as the
    real Minigrid recorded them, up to the episode's end. Dynamic-Obstacles' balls move at random inside the step,
    so its traces only start here (the C++ replay takes their recorded moves: golden_suite_test)."""
    traces = suite_traces(path)
    task = traces[0]["env_id"]
    dynamic = "Dynamic-Obstacles" in task
    env = gridppo.VectorEnv(1, task=task, copy=True)
    checked = 0
    for trace in traces:
        obs = env.set_state(0, trace)
        steps = trace["steps"]
        np.testing.assert_array_equal(obs[0].reshape(-1), steps[0]["obs"], err_msg=trace["id"])
        assert env.missions() == [trace["mission"]]
        if dynamic:
            continue
        checked += replay_trace(env, trace)
    assert dynamic or checked > 50


def test_set_state_continues_a_live_episode_and_get_state_reads_it_back():
    trace = suite_traces(SHARED / "golden_suite" / "MiniGrid-ObstructedMaze-1Dlh-v0_public.jsonl.gz")[0]
    env = gridppo.VectorEnv(2, task=trace["env_id"])
    env.set_state(0, trace)
    for action in trace["actions"][:20]:
        env.step(np.array([action, 0]))
    state = env.get_state(0)
    twin = gridppo.VectorEnv(1, task=trace["env_id"])
    obs = twin.set_state(0, state)
    np.testing.assert_array_equal(obs[0], env._obs[0])
    assert twin.get_state(0) == state
    assert set(state) >= {"grid", "objects", "agent_pos", "agent_dir", "carrying", "mission", "env_extras"}
    # step_count continues the episode: the step limit comes at max_steps, not max_steps more.
    state["step_count"] = env.max_steps - 1
    twin.set_state(0, state)
    *_, truncated, _ = twin.step(np.array([0]))
    assert truncated[0]


@pytest.mark.parametrize("task", MINIGRID_IDS)
def test_every_task_runs_and_its_state_round_trips(task):
    env = gridppo.VectorEnv(8, task=task, seed=5)
    obs, info = env.reset()
    assert info["_mission"].all() and list(info["mission"]) == env.missions()
    rng = np.random.default_rng(0)
    for _ in range(60):
        obs, reward, terminated, truncated, info = env.step(rng.integers(0, 7, 8))
        if "mission" in info:
            began = info["_mission"]
            assert (began == (terminated | truncated)).all()
            assert [m for m, b in zip(info["mission"], began) if b] == [m for m, b in zip(env.missions(), began) if b]
    twin = gridppo.VectorEnv(1, task=task)
    for i in range(8):
        state = env.get_state(i)
        np.testing.assert_array_equal(twin.set_state(0, state)[0], env._obs[i])
        assert twin.get_state(0) == state


def test_dict_obs_carries_the_image_direction_and_mission_ints():
    env = gridppo.VectorEnv(16, task="MiniGrid-Fetch-8x8-N3-v0", obs_mode="dict", seed=2)
    obs, info = env.reset()
    assert obs["image"].shape == (16, 7, 7, 3) and obs["direction"].shape == (16,) and obs["mission"].shape == (16, 4)
    np.testing.assert_array_equal(obs["direction"], [env.agent_state(i)[1] for i in range(16)])
    names = {"key": 5, "ball": 6}
    colors = {"red": 0, "green": 1, "blue": 2, "purple": 3, "yellow": 4, "grey": 5}
    for m, ints in zip(info["mission"], obs["mission"]):
        *_, color, kind = m.split()
        assert (ints[0], ints[1]) == (names[kind], colors[color]), m
    assert env.single_observation_space["mission"].shape == (4,)
    image_env = gridppo.VectorEnv(16, task="MiniGrid-Fetch-8x8-N3-v0", seed=2)
    np.testing.assert_array_equal(image_env.reset()[0], obs["image"])
    np.testing.assert_array_equal(image_env.mission_ints, obs["mission"])


def test_mission_obs_appends_the_mission_ints_after_the_image():
    plain = gridppo.VectorEnv(8, task="MiniGrid-GoToObject-8x8-N2-v0", seed=4)
    with_mission = gridppo.VectorEnv(8, task="MiniGrid-GoToObject-8x8-N2-v0", seed=4, mission_obs=True)
    np.testing.assert_array_equal(plain.reset()[0], with_mission.reset()[0])  # the image view skips the ints
    flat = with_mission._obs_flat
    assert flat.shape == (8, 151)
    np.testing.assert_array_equal(flat[:, :147], plain._obs_flat)
    np.testing.assert_array_equal(flat[:, 147:], plain.mission_ints)


@pytest.mark.parametrize("bad, message", [
    ({"grid": [1, 0, 0]}, "grid must be an array of 105 integers (width * height * 3)"),
    ({"agent_start": [0, 0]}, "agent_start = [0, 0] is not a free inner cell"),
    ({"mission": "pick up the red key"}, 'mission = "pick up the red key" does not name env_extras.obj [6, 2, 0]'),
    ({"mission": "fetch a red key"}, 'mission = "fetch a red key" is not a mission of MiniGrid-KeyCorridorS3R2-v0'),
    ({"env_extras": {}}, "env_extras.obj is missing (the task's step reads it)"),
    ({"carrying": [8, 1, 0]}, "carrying = [8, 1, 0] cannot be carried"),
])
def test_bad_states_are_refused_by_field_and_leave_the_env_unchanged(bad, message):
    trace = suite_traces(SHARED / "golden_suite" / "MiniGrid-KeyCorridorS3R2-v0_public.jsonl.gz")[0]
    state = {k: v for k, v in trace.items() if k not in ("steps", "actions")}
    env = gridppo.VectorEnv(2, task=trace["env_id"])
    before = env.get_state(1), env._obs.copy()
    with pytest.raises(ValueError) as e:
        env.set_state(1, {**state, **bad})
    assert str(e.value) == message
    assert env.get_state(1) == before[0]
    np.testing.assert_array_equal(env._obs, before[1])


@pytest.mark.parametrize("task", MINIGRID_IDS)
def test_sb3_vecenv_runs_every_task(task):
    venv = gridppo.sb3.VecEnv(4, task=task, seed=1)
    obs = venv.reset()
    assert obs.shape == (4, 7, 7, 3) and obs.dtype == np.uint8
    for t in range(30):
        venv.step_async(np.arange(4) % venv.action_space.n)
        obs, rewards, dones, infos = venv.step_wait()
        for i in np.flatnonzero(dones):
            assert infos[i]["terminal_observation"].shape == (7, 7, 3)
    assert gridppo.sb3.VecEnv(2, task=task, mission_obs=True, flat=True).reset().shape == (2, 151)
