"""laxray's gymnasium and EnvPool layer: gymnasium's own checker, gymnasium.make, the plain
spaces, ShelfEnv without gymnasium, the bench's trace hashes through ShelfEnv and
VectorShelfEnv, auto-reset, invalid actions, rewards, argument errors and determinism."""
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest


def find_gymnasium():
    # an installed gymnasium, else the vendored copy beside the project (tests only)
    try:
        import gymnasium
        return gymnasium
    except ImportError:
        pass
    source = os.environ.get("LAXRAY_SOURCE_DIR")
    for folder in (os.environ.get("LAXRAY_VENDOR_DIR"),
                   source and os.path.join(source, "..", "shared", "vendor")):
        if folder and os.path.isdir(os.path.join(folder, "gymnasium")):
            sys.path.insert(0, os.path.abspath(folder))
            import gymnasium
            return gymnasium
    return None


# before laxray: ShelfEnv is a gymnasium.Env only when gymnasium imports with laxray
gymnasium = find_gymnasium()
import laxray  # noqa: E402

SCENES = [(name, occ, k) for name in ("dar", "der1") for occ in (2, 4) for k in range(3)]
BUDGET = 10  # the bench's and the environments' default max_actions


@pytest.fixture
def gym():
    if gymnasium is None:
        pytest.skip("gymnasium is not importable (LAXRAY_VENDOR_DIR may name a folder with it)")
    if laxray.spaces.gymnasium is None:
        pytest.skip("laxray was imported before gymnasium could be")
    return gymnasium


def table_scene(occ, k):
    return {"scene_seed": laxray.scene_seed(0, occ, k), "occluders": occ}


def first_valid(mask):
    # the first candidate index, or an index with none when the mask is empty
    valid = np.flatnonzero(mask)
    return int(valid[0]) if len(valid) else 0


# --- gymnasium ----------------------------------------------------------------------------

def test_gymnasium_check_env(gym):
    from gymnasium.utils.env_checker import check_env
    env = laxray.ShelfEnv(occluders=4)
    assert isinstance(env, gym.Env)
    assert isinstance(env.observation_space, gym.spaces.Dict)
    assert isinstance(env.action_space, gym.spaces.Discrete) and env.action_space.n == 8
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    # gymnasium's warnings: only that depth has no upper bound (Box(0, inf) by design)
    said = [str(w.message) for w in caught if "WARN" in str(w.message)]
    assert all("maximum value is infinity" in s for s in said), said


def test_gymnasium_check_env_renders(gym):
    # the render check too, with render_mode="rgb_array" (the engine's colour picture)
    from gymnasium.utils.env_checker import check_env
    env = laxray.ShelfEnv(occluders=4, render_mode="rgb_array")
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        check_env(env)
    env.reset(options=table_scene(4, 0))
    frame = env.render()
    h, w = env.observation_space["depth"].shape
    assert frame.shape == (h, w, 3) and frame.dtype == np.uint8 and frame.std() > 10
    assert np.array_equal(frame, env.render())  # the same state, the same picture
    _, _, _, _, info = env.step(first_valid(info_mask(env)))
    assert laxray.ShelfEnv(occluders=4).render() is None  # render_mode None
    with pytest.raises(laxray.Error, match="render_mode must be None or 'rgb_array'"):
        laxray.ShelfEnv(render_mode="human")
    # gymnasium's frame-collecting wrapper (RecordVideo needs moviepy, not in Debian 12)
    wrapped = gym.wrappers.RenderCollection(laxray.ShelfEnv(occluders=4, render_mode="rgb_array"))
    wrapped.reset(seed=1)
    wrapped.step(0)
    frames = wrapped.render()
    assert len(frames) == 2 and all(f.shape == (h, w, 3) for f in frames)


def info_mask(env):
    return env._info()["action_mask"]


def test_record_video(gym, tmp_path, monkeypatch):
    # gymnasium's RecordVideo on ShelfEnv: an episode's frames, every step's, each the engine's
    # picture. It encodes with moviepy, which Debian 12 does not package: where moviepy is
    # absent the encoder alone is replaced by a stand-in that keeps the frames it is given (the
    # wrapper's triggering, capture and hand-over are gymnasium's own code)
    import types
    written = {}
    try:
        import moviepy  # noqa: F401
        real = True
    except ImportError:
        real = False

        class ImageSequenceClip:
            def __init__(self, frames, fps):
                self.frames, self.fps = [np.array(f) for f in frames], fps

            def write_videofile(self, path, logger=None):
                written[path] = self.frames
                np.save(path + ".npy", np.stack(self.frames))

        modules = {name: types.ModuleType(name) for name in
                   ("moviepy", "moviepy.video", "moviepy.video.io",
                    "moviepy.video.io.ImageSequenceClip")}
        modules["moviepy.video.io.ImageSequenceClip"].ImageSequenceClip = ImageSequenceClip
        for name, module in modules.items():
            monkeypatch.setitem(sys.modules, name, module)
    env = gym.wrappers.RecordVideo(laxray.ShelfEnv(occluders=4, render_mode="rgb_array"),
                                   str(tmp_path), episode_trigger=lambda e: e == 0,
                                   disable_logger=True)
    _, info = env.reset(options=table_scene(4, 0))
    h, w = env.observation_space["depth"].shape
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, info = env.step(first_valid(info["action_mask"]))
        steps, done = steps + 1, terminated or truncated
    env.close()
    videos = sorted(p for p in os.listdir(tmp_path) if p.endswith(".mp4") or p.endswith(".npy"))
    assert videos, os.listdir(tmp_path)
    if not real:
        (frames,) = written.values()
        assert len(frames) == steps + 1  # the reset's picture and one per step
        assert all(f.shape == (h, w, 3) and f.dtype == np.uint8 for f in frames)
        assert any(not np.array_equal(frames[0], f) for f in frames[1:])  # the pushes show


def test_action_mask_samples(gym):
    # gymnasium's Discrete.sample(mask=...) takes the int8 mask as it is
    env = laxray.ShelfEnv(occluders=4)
    env.action_space.seed(0)
    _, info = env.reset(options=table_scene(4, 1))
    assert info["action_mask"].dtype == np.int8
    for _ in range(20):
        a = env.action_space.sample(mask=info["action_mask"])
        assert info["action_mask"][a] == 1


def test_infos_pickle_and_envs_do_not_copy(gym):
    import copy
    import pickle
    env = laxray.ShelfEnv(occluders=4)
    _, info = env.reset(options=table_scene(4, 2))
    back = pickle.loads(pickle.dumps(info))
    assert back["observation"] == info["observation"]
    assert back["candidates"] == info["candidates"]
    assert laxray.candidate_pushes(back["observation"]) == info["candidates"]
    # a built-in policy decides the same on the copy as on the original
    a = laxray.Policy("dar").decide(info["observation"])
    b = laxray.Policy("dar").decide(back["observation"])
    assert a == b
    for make in (lambda: env, lambda: laxray.VectorShelfEnv(2, occluders=4)):
        e = make()
        for how in (copy.copy, copy.deepcopy, pickle.dumps):
            with pytest.raises(TypeError, match="cannot be copied or pickled"):
                how(e)


@pytest.mark.parametrize("mode", ["sync", "async", "vector_entry_point"])
def test_make_vec(gym, mode):
    kwargs = {"vector_kwargs": {"context": "spawn"}} if mode == "async" else {}
    envs = gym.make_vec(laxray.envs.ENV_ID, num_envs=2, vectorization_mode=mode, occluders=4,
                        max_actions=3, **kwargs)
    assert isinstance(envs, gym.vector.VectorEnv)
    if mode == "vector_entry_point":
        assert isinstance(envs.unwrapped, laxray.VectorShelfEnv)
    assert envs.single_action_space.n == 8 and envs.action_space.shape == (2,)
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    obs, info = envs.reset(seed=4)
    assert obs in envs.observation_space and obs["depth"].shape[0] == 2
    envs.action_space.seed(4)
    for _ in range(4):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        assert obs in envs.observation_space and reward.shape == (2,)
        assert info["_visible_fraction"].all() and len(info["visible_fraction"]) == 2
    envs.close()


def test_gymnasium_make(gym):
    env = gym.make("laxray/Shelf-v0", occluders=2, max_actions=3)
    obs, info = env.reset(seed=3)
    assert obs in env.observation_space and isinstance(env.unwrapped, laxray.ShelfEnv)
    obs, reward, terminated, truncated, info = env.step(first_valid(info["action_mask"]))
    assert obs in env.observation_space and info["pushes"] == 1
    env.close()
    assert laxray.envs.ENV_ID in gym.registry


def test_registering_again_is_harmless(gym):
    # a reload runs the registration a second time
    code = ("import importlib, laxray, gymnasium; importlib.reload(laxray.envs); "
            "gymnasium.make('laxray/Shelf-v0', occluders=2).reset(seed=0)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    assert p.returncode == 0, p.stderr


def test_spaces_use_gymnasium_when_importable(gym):
    assert isinstance(laxray.spaces.box(0, 1, (2,), np.float32), gym.spaces.Box)
    assert isinstance(laxray.spaces.discrete(3), gym.spaces.Discrete)
    assert isinstance(laxray.spaces.dict_space({"a": laxray.spaces.discrete(2)}),
                      gym.spaces.Dict)


# --- the plain spaces ---------------------------------------------------------------------

@pytest.mark.parametrize("low,high", [(0.0, np.inf), (-np.inf, 1.0), (-np.inf, np.inf),
                                      (-2.0, 3.0)])
def test_plain_box(low, high):
    box = laxray.spaces.Box(low, high, (4, 5), np.float32)
    assert box.shape == (4, 5) and box.dtype == np.float32
    box.seed(7)
    samples = [box.sample() for _ in range(20)]
    assert all(s.dtype == np.float32 and s in box for s in samples)
    box.seed(7)
    assert np.array_equal(box.sample(), samples[0])
    assert np.zeros((4, 5), np.float64) not in box  # float64 does not cast safely to float32
    assert np.zeros((5, 4), np.float32) not in box
    assert np.full((4, 5), np.nan, np.float32) not in box
    assert box == laxray.spaces.Box(low, high, (4, 5), np.float32)
    assert box != laxray.spaces.Box(low, high, (4, 5), np.float64)


def test_plain_integer_box_and_discrete():
    labels = laxray.spaces.Box(0, 255, (3, 3), np.uint8)
    labels.seed(1)
    assert labels.sample().dtype == np.uint8 and labels.sample() in labels
    assert np.full((3, 3), 2, np.uint8) in labels and np.full((3, 3), -1) not in labels
    assert repr(labels) == "Box(0, 255, (3, 3), uint8)"
    mask = laxray.spaces.Box(0, 1, (3, 3), np.uint8)
    assert np.full((3, 3), 2, np.uint8) not in mask
    d = laxray.spaces.Discrete(4)
    d.seed(0)
    draws = {int(d.sample()) for _ in range(100)}
    assert draws == {0, 1, 2, 3} and d.shape == () and d.n == 4
    assert 3 in d and np.int64(0) in d and np.array(2) in d
    assert 4 not in d and -1 not in d and 1.0 not in d and True not in d
    assert d == laxray.spaces.Discrete(4) and d != laxray.spaces.Discrete(5)
    assert repr(d) == "Discrete(4)"
    with pytest.raises(ValueError, match="n must be"):
        laxray.spaces.Discrete(0)


def test_plain_dict():
    spaces = laxray.spaces
    space = spaces.Dict({"a": spaces.Discrete(3), "b": spaces.Box(0.0, 1.0, (2,), np.float32)})
    seeds = space.seed(5)
    first = space.sample()
    space.seed(5)
    second = space.sample()
    assert len(seeds) == 3 and first["a"] == second["a"]
    assert np.array_equal(first["b"], second["b"])
    assert first in space and {"a": 0} not in space and "a" not in space
    assert {"a": 3, "b": np.zeros(2, np.float32)} not in space
    assert space["a"] == spaces.Discrete(3) and list(space.keys()) == ["a", "b"]
    assert space.shape is None and space.dtype is None
    assert repr(space).startswith("Dict('a': Discrete(3), 'b': Box(")
    with pytest.raises(TypeError, match="'c' is not a space"):
        spaces.Dict({"c": 3})


WITHOUT_GYMNASIUM = """
import sys
sys.modules["gymnasium"] = None
import numpy as np
import laxray
assert laxray.spaces.gymnasium is None
env = laxray.ShelfEnv(occluders=[2, 4], max_actions=4)
assert type(env.action_space) is laxray.spaces.Discrete and env.action_space.n == 8
assert type(env.observation_space) is laxray.spaces.Dict
assert env.unwrapped is env and env.metadata["render_modes"] == ["rgb_array"] and env.render_mode is None
obs, info = env.reset(seed=5)
assert obs in env.observation_space
print(info["scene_seed"], info["occluders"])
done = False
while not done:
    mask = info["action_mask"]
    action = int(np.flatnonzero(mask)[0]) if mask.any() else 0
    obs, reward, terminated, truncated, info = env.step(action)
    assert obs in env.observation_space and isinstance(reward, float)
    done = terminated or truncated
assert isinstance(env.np_random, np.random.Generator)
env.close()
vec = laxray.VectorShelfEnv(3, occluders=4)
assert vec.action_space.shape == (3,) and vec.single_action_space.n == 8
assert vec.observation_space["depth"].shape[0] == 3
obs, info = vec.reset(seed=2)
assert obs in vec.observation_space and info["_env_id"].all()
obs, reward, terminated, truncated, info = vec.step(vec.action_space.sample())
assert obs in vec.observation_space and reward.shape == (3,)
"""


def test_shelf_env_without_gymnasium():
    p = subprocess.run([sys.executable, "-c", WITHOUT_GYMNASIUM], capture_output=True,
                       text=True, env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    assert p.returncode == 0, p.stderr
    # the plain np_random is seeded as gymnasium's: the same scene for the same seed
    _, info = laxray.ShelfEnv(occluders=[2, 4], max_actions=4).reset(seed=5)
    assert p.stdout.split() == [str(info["scene_seed"]), str(info["occluders"])]


# --- the bench's rollouts through ShelfEnv and VectorShelfEnv ------------------------------

@pytest.fixture(scope="module")
def bench_rollouts():
    result = laxray.bench(policies=["dar", "der1"], occluders=[2, 4], scenes=3, seed=0,
                          threads=2)
    return {(r["policy"], r["occluders"], r["scene"]): r for r in result["rollouts"]}


def shelf_rollout(name, occ, k):
    """The bench's rollout loop over ShelfEnv: (policy, initial and final visible fraction,
    termination, [(decision, step)])."""
    env = laxray.ShelfEnv(occluders=occ)
    _, info = env.reset(options=table_scene(occ, k))
    assert info["scene_seed"] == laxray.scene_seed(0, occ, k) and info["occluders"] == occ
    policy = laxray.Policy(name)
    initial, steps = info["visible_fraction"], []
    terminated = truncated = False
    while True:
        if terminated:
            termination = "revealed"
            break
        if truncated and info["pushes"] >= BUDGET:
            termination = "budget"
            break
        decision = policy.decide(info["observation"])
        if not decision["has_action"]:
            termination = "no_action"
            break
        # truncated for want of a candidate: the policy has none either
        assert not truncated
        _, _, terminated, truncated, info = env.step(decision["action"])
        steps.append((decision, info["step"]))
    return policy.name, initial, info["visible_fraction"], termination, steps


@pytest.fixture(scope="module")
def shelf_rollouts():
    return {scene: shelf_rollout(*scene) for scene in SCENES}


def test_shelf_env_gives_the_bench_traces(bench_rollouts, shelf_rollouts):
    for scene, (policy, initial, final, termination, steps) in shelf_rollouts.items():
        want = bench_rollouts[scene]
        assert (termination, len(steps), final) == \
            (want["termination"], want["steps"], want["final_visible_fraction"]), scene
        assert laxray.trace_hash(policy, initial, final, termination, steps) == \
            want["trace_hash"], scene


def vector_rollouts(scenes, threads):
    """The bench's rollout loop over one VectorShelfEnv, every scene at once, the running envs
    pushed in one step: per scene (policy, initial and final visible fraction, termination,
    [(decision, step)]), each step the env's per-row info as ShelfEnv's info["step"]."""
    n = len(scenes)
    env = laxray.VectorShelfEnv(n, occluders=[2, 4], threads=threads)
    _, info = env.reset(options={"scene_seeds": [laxray.scene_seed(0, o, k) for _, o, k in scenes],
                                 "occluders": [o for _, o, _ in scenes]})
    # Policy.decide, not decide_batch: the trace hash needs each decision's entropy and count
    policies = [laxray.Policy(name) for name, _, _ in scenes]
    observations, visible = list(info["observations"]), list(info["visible_fraction"])
    traces = [[p.name, v, None, None, []] for p, v in zip(policies, visible)]
    running, truncated = np.ones(n, bool), np.zeros(n, bool)
    decisions = [None] * n
    while running.any():
        for i in np.flatnonzero(running):
            decisions[i] = policies[i].decide(observations[i])
            if not decisions[i]["has_action"]:
                traces[i][2:4] = visible[i], "no_action"
                running[i] = False
        assert not (running & truncated).any()
        ids = np.flatnonzero(running)
        if not len(ids):
            break
        _, _, terminated, trunc, info = env.step([decisions[i]["action"] for i in ids],
                                                 env_id=ids)
        assert info["action_valid"].all()
        for row, i in enumerate(info["env_id"]):
            observations[i], visible[i] = info["observations"][row], info["visible_fraction"][row]
            step = {key: info[key][row]
                    for key in ("object", "actual_distance", "carried", "visible_fraction")}
            traces[i][4].append((decisions[i], step))
            truncated[i] = trunc[row]
            if terminated[row] or (trunc[row] and info["elapsed_step"][row] >= BUDGET):
                traces[i][2:4] = visible[i], "revealed" if terminated[row] else "budget"
                running[i] = False
    return {scene: tuple(t) for scene, t in zip(scenes, traces)}


def test_vector_env_gives_the_bench_traces(bench_rollouts, shelf_rollouts):
    vector = vector_rollouts(SCENES, threads=2)
    for scene, (policy, initial, final, termination, steps) in vector.items():
        want = bench_rollouts[scene]
        assert (termination, len(steps), final) == \
            (want["termination"], want["steps"], want["final_visible_fraction"]), scene
        assert laxray.trace_hash(policy, initial, final, termination, steps) == \
            want["trace_hash"], scene
        # the per-env step data are ShelfEnv's info["step"]
        shelf_steps = shelf_rollouts[scene][4]
        for (_, got), (_, step) in zip(steps, shelf_steps):
            assert got == {key: step[key] for key in got}, scene


# --- episodes: auto-reset, invalid actions, rewards ----------------------------------------

def test_auto_reset():
    env = laxray.VectorShelfEnv(3, occluders=4, max_actions=1, seed=7, threads=2)
    obs, info = env.reset()
    first_seeds = info["scene_seed"].copy()
    # one action each: every episode ends
    _, _, terminated, truncated, info = env.step(np.zeros(3, np.int64))
    assert (terminated | truncated).all() and (info["elapsed_step"] == 1).all()
    # the next step resets them and ignores the actions
    obs, reward, terminated, truncated, info = env.step(np.zeros(3, np.int64))
    assert not terminated.any() and not truncated.any() and (reward == 0).all()
    assert (info["elapsed_step"] == 0).all() and not info["action_valid"].any()
    assert (info["object"] == -1).all() and (info["scene_seed"] != first_seeds).all()
    assert (info["actual_distance"] == 0).all() and (info["carried"] == 0).all()
    # each new first observation is that scene's
    for row, seed in enumerate(info["scene_seed"]):
        _, alone = laxray.ShelfEnv(occluders=4).reset(
            options={"scene_seed": int(seed), "occluders": 4})
        assert np.array_equal(obs["depth"][row], alone["observation"].depth)
        assert info["observations"][row] == alone["observation"]
    _, _, _, _, info = env.step(np.zeros(3, np.int64))
    assert (info["elapsed_step"] == 1).all()


def test_vector_subsets_and_buffers():
    env = laxray.VectorShelfEnv(3, occluders=4, seed=1)
    obs, info = env.reset()
    # all envs in order: the env's own buffers, rewritten by each call
    again, info = env.reset()
    assert again["depth"] is obs["depth"] and obs["depth"].shape == (3, 256, 256)
    seeds = info["scene_seed"].copy()
    sub, info = env.reset(env_id=[2, 0])
    assert list(info["env_id"]) == [2, 0] and sub["labels"].shape == (2, 256, 256)
    assert not np.shares_memory(sub["depth"], obs["depth"])
    assert np.array_equal(sub["depth"][1], obs["depth"][0])
    assert info["scene_seed"][0] != seeds[2]
    _, _, _, _, info = env.step([first_valid(info["action_mask"][1])], env_id=[0])
    assert list(info["env_id"]) == [0] and list(info["elapsed_step"]) == [1]
    # env 1, left out of both, is still in the scene of the full reset, untouched
    alone = laxray.ShelfEnv(occluders=4)
    alone.reset(options={"scene_seed": int(seeds[1]), "occluders": 4})
    pushed, _, _, _, info = env.step([0], env_id=[1])
    assert info["action_valid"][0] and info["scene_seed"][0] == seeds[1]
    after, _, _, _, step = alone.step(0)
    assert np.array_equal(pushed["depth"][0], after["depth"])
    assert (info["object"][0], info["actual_distance"][0], info["carried"][0]) == \
        (step["step"]["object"], step["step"]["actual_distance"], step["step"]["carried"])
    # options name the scenes of the envs reset
    _, info = env.reset(env_id=[1], options=dict(scene_seeds=[laxray.scene_seed(0, 4, 2)],
                                                 occluders=[4]))
    assert info["scene_seed"][0] == laxray.scene_seed(0, 4, 2)


def test_invalid_index():
    env = laxray.ShelfEnv(occluders=4, max_actions=2)
    obs, info = env.reset(options=table_scene(4, 0))
    empty = len(info["candidates"])
    assert 0 < empty < env.action_space.n and info["action_mask"].sum() == empty
    policy = laxray.Policy("dar")
    policy.decide(info["observation"])
    # an index with no candidate: no push, but one action of the budget
    for pushes in (1, 2):
        first = info["observation"]
        after, reward, terminated, truncated, info = env.step(empty)
        assert not info["action_valid"] and info["step"]["object"] == -1 and reward == 0.0
        assert info["step"]["stop"] == "none" and info["step"]["carried"] == 0
        assert info["pushes"] == pushes and not terminated and truncated == (pushes == 2)
        assert all(np.array_equal(after[k], obs[k]) for k in obs)
        # the same observation: a built-in policy has decided on it already
        assert info["observation"] is first
        with pytest.raises(laxray.Error, match="already decided at step"):
            policy.decide(info["observation"])
    with pytest.raises(laxray.Error, match="episode has ended"):
        env.step(0)
    env.reset(options=table_scene(4, 0))
    for bad, error in ((8, ValueError), (-1, ValueError), (1.5, TypeError), ("0", TypeError)):
        with pytest.raises(error, match="action"):
            env.step(bad)
    # the vector env the same
    venv = laxray.VectorShelfEnv(2, occluders=4)
    venv.reset(options={"scene_seeds": [laxray.scene_seed(0, 4, 0)] * 2, "occluders": [4, 4]})
    _, reward, _, _, info = venv.step(np.array([empty, 0]))
    assert list(info["action_valid"]) == [False, True] and info["object"][0] == -1
    assert info["actual_distance"][0] == 0 and info["carried"][0] == 0
    assert info["object"][1] >= 0 and info["carried"][1] >= 1
    assert reward[0] == 0 and list(info["elapsed_step"]) == [1, 1]
    with pytest.raises(ValueError, match="outside the action space"):
        venv.step(np.array([8, 0]))


def test_unseen_label_is_refused():
    env = laxray.ShelfEnv(occluders=4)
    _, info = env.reset(options=table_scene(4, 0))
    unseen = max(c.label for c in info["candidates"]) + 50
    with pytest.raises(laxray.Error):
        env.step(laxray.PushAction(unseen, 0.05, -1))
    # nothing was spent
    _, _, _, _, info = env.step(info["candidates"][0])
    assert info["pushes"] == 1 and info["action_valid"]


def test_rewards():
    occ, k = 2, 0  # DAR reveals this scene's target
    runs = {}
    for reward in ("visibility", "success"):
        env = laxray.ShelfEnv(occluders=occ, reward=reward)
        _, info = env.reset(options=table_scene(occ, k))
        policy, visible, rewards = laxray.Policy("dar"), [info["visible_fraction"]], []
        terminated = truncated = False
        while not (terminated or truncated):
            d = policy.decide(info["observation"])
            _, r, terminated, truncated, info = env.step(d["action"])
            rewards.append(r)
            visible.append(info["visible_fraction"])
        assert terminated
        runs[reward] = rewards, visible
    rewards, visible = runs["visibility"]
    assert rewards == [b - a for a, b in zip(visible, visible[1:])]
    rewards, _ = runs["success"]
    assert rewards == [0.0] * (len(rewards) - 1) + [1.0]
    # the vector env: the same definitions
    venv = laxray.VectorShelfEnv(2, occluders=occ, reward="success")
    _, info = venv.reset(options={"scene_seeds": [laxray.scene_seed(0, occ, k)] * 2,
                                  "occluders": [occ] * 2})
    d = laxray.Policy("dar").decide(info["observations"][0])
    _, reward, terminated, _, _ = venv.step([d["action"]], env_id=[0])
    assert list(reward) == [float(terminated[0])]


# --- arguments -------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs,error,match", [
    (dict(occluders=0), ValueError, "occluders"),
    (dict(occluders="4"), TypeError, "occluders"),
    (dict(occluders=True), TypeError, "occluders"),
    (dict(occluders=[]), ValueError, "occluders"),
    (dict(occluders=[2, 0]), ValueError, "occluders"),
    (dict(max_actions=0), ValueError, "max_actions"),
    (dict(max_actions=1.5), TypeError, "max_actions"),
    (dict(reveal=0), ValueError, "reveal"),
    (dict(reveal=1.5), ValueError, "reveal"),
    (dict(reveal="0.9"), TypeError, "reveal"),
    (dict(noise=3), TypeError, "noise"),
    (dict(scenario=None), TypeError, "scenario"),
    (dict(reward="dense"), ValueError, "reward"),
])
def test_argument_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        laxray.ShelfEnv(**kwargs)
    with pytest.raises(error, match=match):
        laxray.VectorShelfEnv(2, **kwargs)


def test_more_argument_errors():
    with pytest.raises(ValueError, match="render_mode"):
        laxray.ShelfEnv(render_mode="human")
    for kwargs, error, match in ((dict(num_envs=0), ValueError, "num_envs"),
                                 (dict(num_envs=2, threads=-1), ValueError, "threads"),
                                 (dict(num_envs=2, seed=-1), ValueError, "seed"),
                                 (dict(num_envs=2.0), TypeError, "num_envs")):
        with pytest.raises(error, match=match):
            laxray.VectorShelfEnv(**kwargs)
    env = laxray.ShelfEnv(occluders=4)
    with pytest.raises(laxray.Error, match="reset"):
        env.step(0)
    for options, match in (({"scene_seed": -1}, "scene_seed"), ({"occluders": 5}, "occluders"),
                           ({"seed": 1}, "unknown keys")):
        with pytest.raises(ValueError, match=match):
            env.reset(options=options)
    venv = laxray.VectorShelfEnv(2, occluders=4)
    with pytest.raises(laxray.Error, match="reset"):
        venv.step(np.zeros(2, np.int64))
    venv.reset()
    for env_id, match in (([2], "env_id"), ([0, 0], "env_id")):
        with pytest.raises(ValueError, match=match):
            venv.reset(env_id=env_id)
    with pytest.raises(ValueError, match="one entry per env"):
        venv.step(np.zeros(3, np.int64))
    with pytest.raises(TypeError, match="actions"):
        venv.step(np.zeros(2))
    with pytest.raises(ValueError, match="scene_seeds"):
        venv.reset(options={"scene_seeds": [1]})


# --- determinism -----------------------------------------------------------------------------

def vector_run(threads, seed=3, steps=8):
    # first valid candidates for a few steps (auto-resets included), everything returned
    env = laxray.VectorShelfEnv(4, occluders=[4, 8], threads=threads, max_actions=3, seed=seed)
    obs, info = env.reset()
    out = []
    for _ in range(steps):
        actions = [first_valid(m) for m in info["action_mask"]]
        obs, reward, terminated, truncated, info = env.step(np.array(actions))
        out.append(({k: v.copy() for k, v in obs.items()}, reward, terminated, truncated,
                    info["scene_seed"].copy(), info["object"].copy()))
    return out


def test_vector_env_is_deterministic_across_threads():
    one, two = vector_run(threads=1), vector_run(threads=2)
    for a, b in zip(one, two):
        assert all(np.array_equal(a[0][k], b[0][k]) for k in a[0])
        assert all(np.array_equal(x, y) for x, y in zip(a[1:], b[1:]))
    # episodes ended and began again on the way
    assert len({tuple(step[4]) for step in one}) > 1
    other = vector_run(threads=2, seed=4, steps=1)
    assert not np.array_equal(other[0][4], one[0][4])


def test_belief_plans_for_the_envs_reveal(gym):
    # the env's success threshold reaches the policy in each observation: belief's first push at
    # reveal=0.3 differs from its push at 0.9 on some scenes, on the same images
    differ = 0
    for k in range(12):
        decisions = []
        for reveal in (0.3, 0.9):
            env = laxray.ShelfEnv(occluders=6, reveal=reveal)
            _, info = env.reset(options=table_scene(6, k))
            obs = info["observation"]
            assert obs.reveal == reveal
            decisions.append(laxray.Policy("belief").decide(obs))
        low, high = decisions
        assert low["candidates"] == high["candidates"]
        differ += low["action"] != high["action"]
    assert differ > 0
