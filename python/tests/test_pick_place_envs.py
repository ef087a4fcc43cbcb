"""The suction tool's pick-and-places through the gymnasium envs and BatchEnv (docs/python.md):
with actions="all" the info carries each kind's candidates and the action space both blocks; a
pick-and-place stepped through ShelfEnv, VectorShelfEnv or BatchEnv is the core Env's, for any
thread count; the built-in stacked policies driven through the envs give the bench's trace
hashes; the push-only envs are unchanged."""
import os
import warnings

import numpy as np
import pytest
# before laxray: ShelfEnv is a gymnasium.Env only when gymnasium imports with laxray
from test_gym import gym  # noqa: F401  (the fixture: gymnasium, or a skip)

import laxray  # noqa: E402

SOURCE = os.environ.get("LAXRAY_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
STACKED = os.path.join(SOURCE, "scenarios", "stacked.json")
OCCLUDERS = 8
# the stacked protocol's candidate rules (scenarios/stacked.json's "candidates" section)
CANDIDATES = {"blade_margin": False, "futile_memory": False}


def scene(k):
    return {"scene_seed": laxray.scene_seed(0, OCCLUDERS, k), "occluders": OCCLUDERS}


def core_env(k):
    env = laxray.Env()
    env.reset(laxray.scene_seed(0, OCCLUDERS, k), OCCLUDERS, STACKED)
    return env


def stacked_env(**kwargs):
    return laxray.ShelfEnv(occluders=OCCLUDERS, scenario=STACKED, actions="all", **kwargs)


@pytest.fixture(scope="module")
def picking_scenes():
    """Scenes of the stacked generator whose first observation has pick-and-place candidates."""
    found = []
    for k in range(12):
        obs = core_env(k).observe()
        if laxray.pick_place_candidates(obs):
            found.append(k)
    assert len(found) >= 3, found
    return found[:3]


def same_observation(a, b):
    return (np.array_equal(a.depth, b.depth) and np.array_equal(a.labels, b.labels)
            and np.array_equal(a.target_mask, b.target_mask))


# --- the info and the action space ----------------------------------------------------------

def test_the_info_carries_both_kinds_and_the_mask_marks_both_blocks(picking_scenes):
    env = stacked_env()
    start = env.pick_place_start
    assert start == 2 * OCCLUDERS
    # every seen object to each of the 3 x 2 floor spots and onto each other object's top
    assert env.action_space.n == start + OCCLUDERS * (6 + OCCLUDERS - 1)
    for k in picking_scenes:
        _, info = env.reset(options=scene(k))
        obs = info["observation"]
        assert info["candidates"] == laxray.candidate_pushes(obs)
        assert info["pick_places"] == laxray.pick_place_candidates(obs)
        mask = info["action_mask"]
        assert mask.dtype == np.int8 and mask.shape == (env.action_space.n,)
        want = np.zeros(env.action_space.n, np.int8)
        want[: len(info["candidates"])] = 1
        want[start: start + len(info["pick_places"])] = 1
        assert np.array_equal(mask, want)
        for p in info["pick_places"]:
            # a picked label and a destination the observation shows (0: the floor)
            assert p.label in obs.labels and (p.onto == 0 or p.onto in obs.labels)
            assert p.onto != p.label and np.isfinite([p.dx, p.dz]).all()


def test_the_candidates_options_reach_the_generator(picking_scenes):
    env = stacked_env(pick_place={"floor_x": 2, "floor_z": 1, "restack": False})
    assert env.action_space.n == env.pick_place_start + OCCLUDERS * 2
    _, info = env.reset(options=scene(picking_scenes[0]))
    want = laxray.pick_place_candidates(info["observation"], floor_x=2, floor_z=1, restack=False)
    assert info["pick_places"] == want
    assert all(p.onto == 0 for p in want)


def test_the_push_only_env_is_unchanged_on_stacked_scenes(picking_scenes):
    pushes = laxray.ShelfEnv(occluders=OCCLUDERS, scenario=STACKED)
    assert pushes.action_space.n == 2 * OCCLUDERS and pushes.pick_place_start == 2 * OCCLUDERS
    _, info = pushes.reset(options=scene(picking_scenes[0]))
    assert "pick_places" not in info
    _, both = stacked_env().reset(options=scene(picking_scenes[0]))
    assert both["candidates"] == info["candidates"]
    assert np.array_equal(both["action_mask"][: 2 * OCCLUDERS], info["action_mask"])
    # an explicit PickPlaceAction is taken by the push-only env as by the core Env
    p = both["pick_places"][0]
    _, _, _, _, stepped = pushes.step(p)
    assert stepped["step"]["kind"] == "pick_place" and stepped["action_valid"]


def test_gymnasium_checks_the_env_with_both_kinds(gym):  # noqa: F811
    from gymnasium.utils.env_checker import check_env
    env = stacked_env()
    assert isinstance(env.action_space, gym.spaces.Discrete)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    said = [str(w.message) for w in caught if "WARN" in str(w.message)]
    assert all("maximum value is infinity" in s for s in said), said
    # make_vec passes the keywords to VectorShelfEnv; the mask samples only candidates
    envs = gym.make_vec("laxray/Shelf-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        occluders=OCCLUDERS, scenario=STACKED, actions="all")
    _, info = envs.reset(seed=3)
    row = info["action_mask"][0]
    index = envs.unwrapped.single_action_space.sample(mask=row) if row.any() else 0
    _, _, _, _, info = envs.step(np.array([index, 0]))
    assert info["action_valid"][0] == bool(row.any())


# --- a pick-and-place from the info is the core Env's ---------------------------------------

def test_a_candidate_index_steps_what_the_core_env_steps(picking_scenes):
    env = stacked_env()
    for k in picking_scenes:
        _, info = env.reset(options=scene(k))
        for j in (0, len(info["pick_places"]) - 1):
            state = env.save_state_privileged()
            action = info["pick_places"][j]
            obs, reward, _, _, after = env.step(env.pick_place_start + j)
            core = core_env(k)
            core.observe()
            before = core.visible_fraction
            step = core.step(action)
            assert after["step"] == step and after["action_valid"]
            assert env.unwrapped._env.state() == core.state()
            assert same_observation(after["observation"], core.observe())
            assert reward == core.visible_fraction - before
            if step["outcome"] == "placed":
                # on the floor, or on the object the onto label shows
                assert (step["support"] == -1) == (action.onto == 0)
            env.restore_state_privileged(state)


def test_an_index_with_no_candidate_moves_nothing(picking_scenes):
    env = stacked_env()
    _, info = env.reset(options=scene(picking_scenes[0]))
    before = env.unwrapped._env.state()
    index = env.pick_place_start + len(info["pick_places"])
    _, reward, _, _, after = env.step(index)
    assert not after["action_valid"] and reward == 0.0 and after["step"]["object"] == -1
    assert env.unwrapped._env.state() == before and after["pushes"] == 1


def stacked_rollout(name, k):
    """The bench's rollout loop over ShelfEnv(actions="all"), as test_gym's over pushes."""
    env = stacked_env()
    _, info = env.reset(options=scene(k))
    policy = laxray.Policy(name, **CANDIDATES)
    initial, steps = info["visible_fraction"], []
    terminated = truncated = False
    while True:
        if terminated:
            return policy.name, initial, info["visible_fraction"], "revealed", steps
        if truncated and info["pushes"] >= laxray.DEFAULT_MAX_ACTIONS:
            return policy.name, initial, info["visible_fraction"], "budget", steps
        decision = policy.decide(info["observation"])
        if not decision["has_action"]:
            return policy.name, initial, info["visible_fraction"], "no_action", steps
        _, _, terminated, truncated, info = env.step(decision["action"])
        steps.append((decision, info["step"]))


def test_darss_through_the_env_gives_the_bench_traces():
    result = laxray.bench(policies=["darss"], config=STACKED, occluders=[OCCLUDERS], scenes=8,
                          threads=2)
    picked = 0
    for want in result["rollouts"]:
        policy, initial, final, termination, steps = stacked_rollout("darss", want["scene"])
        assert (termination, len(steps)) == (want["termination"], want["steps"])
        assert laxray.trace_hash(policy, initial, final, termination, steps) == \
            want["trace_hash"]
        picked += sum(isinstance(d["action"], laxray.PickPlaceAction) for d, _ in steps)
    # the rollouts hold pick-and-places, not only pushes
    assert picked > 0


# --- VectorShelfEnv and BatchEnv ------------------------------------------------------------

def vector_steps(threads, scenes, rounds=3):
    """Each round steps every env with its first pick-and-place candidate (or its first push):
    per round the observations' images, the outcomes and the states."""
    env = laxray.VectorShelfEnv(len(scenes), occluders=OCCLUDERS, scenario=STACKED,
                                actions="all", threads=threads)
    _, info = env.reset(options={"scene_seeds": [scene(k)["scene_seed"] for k in scenes],
                                 "occluders": [OCCLUDERS] * len(scenes)})
    out = []
    for _ in range(rounds):
        actions = np.array([env.pick_place_start if p else 0 for p in info["pick_places"]])
        _, reward, _, _, info = env.step(actions)
        states = [env._batch.env(i).state() for i in range(env.num_envs)]
        out.append((env._images["depth"].copy(), env._images["labels"].copy(),
                    info["outcome"].copy(), reward.copy(), states))
    return out


def test_the_vector_env_agrees_with_the_single_env(picking_scenes):
    vector = laxray.VectorShelfEnv(len(picking_scenes), occluders=OCCLUDERS, scenario=STACKED,
                                   actions="all", threads=2)
    assert vector.single_action_space.n == stacked_env().action_space.n
    _, info = vector.reset(options={
        "scene_seeds": [scene(k)["scene_seed"] for k in picking_scenes],
        "occluders": [OCCLUDERS] * len(picking_scenes)})
    singles = [stacked_env() for _ in picking_scenes]
    firsts = [s.reset(options=scene(k))[1] for s, k in zip(singles, picking_scenes)]
    for row, first in enumerate(firsts):
        assert info["pick_places"][row] == first["pick_places"]
        assert np.array_equal(info["action_mask"][row], first["action_mask"])
    actions = np.full(len(picking_scenes), vector.pick_place_start)
    _, reward, terminated, truncated, info = vector.step(actions)
    for row, single in enumerate(singles):
        _, r, t, tr, one = single.step(vector.pick_place_start)
        assert (reward[row], terminated[row], truncated[row]) == (r, t, tr)
        outcome = laxray.PICK_PLACE_OUTCOMES[info["outcome"][row]]
        assert outcome == one["step"]["outcome"] and info["object"][row] == one["step"]["object"]
        assert info["pick_places"][row] == one["pick_places"]
        assert same_observation(info["observations"][row], one["observation"])
        assert vector._batch.env(row).state() == single.unwrapped._env.state()


def test_the_vector_env_is_the_same_for_any_thread_count(picking_scenes):
    one, two = vector_steps(1, picking_scenes), vector_steps(2, picking_scenes)
    for (d1, l1, o1, r1, s1), (d2, l2, o2, r2, s2) in zip(one, two):
        assert np.array_equal(d1, d2) and np.array_equal(l1, l2)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and s1 == s2
    assert any((o >= 0).any() for _, _, o, _, _ in one)


def test_batch_env_steps_pick_and_places_and_pushes_together(picking_scenes):
    n = len(picking_scenes) + 1
    seeds = np.array([scene(k)["scene_seed"] for k in picking_scenes] +
                     [scene(picking_scenes[0])["scene_seed"]], np.uint64)
    results = []
    for threads in (1, 2):
        batch = laxray.BatchEnv(n, threads=threads)
        batch.reset(seeds, np.full(n, OCCLUDERS, np.int32), STACKED)
        observations = batch.observe()
        # the last env pushes, the others pick
        actions = [laxray.pick_place_candidates(o)[0] for o in observations[:-1]]
        actions.append(laxray.candidate_pushes(observations[-1])[0])
        outcome = np.zeros(n, np.int8)
        carried = np.zeros(n, np.int32)
        objects, visible, done = batch.step(actions, carried=carried, outcome=outcome)
        assert outcome[-1] == -1
        for i, a in enumerate(actions):
            core = laxray.Env()
            core.reset(int(seeds[i]), OCCLUDERS, STACKED)
            core.observe()
            step = core.step(a)
            assert objects[i] == step["object"] and visible[i] == step["visible_fraction"]
            assert carried[i] == step["carried"] and bool(done[i]) == step["done"]
            if i < n - 1:
                assert laxray.PICK_PLACE_OUTCOMES[outcome[i]] == step["outcome"]
            assert batch.env(i).state() == core.state()
        results.append(([batch.env(i).state() for i in range(n)], outcome.copy(),
                        visible.copy()))
    assert results[0][0] == results[1][0]
    assert np.array_equal(results[0][1], results[1][1])
    assert np.array_equal(results[0][2], results[1][2])


def test_decide_batch_returns_the_stacked_policies_pick_and_places(picking_scenes):
    n = len(picking_scenes)
    seeds = np.array([scene(k)["scene_seed"] for k in picking_scenes], np.uint64)
    batch = laxray.BatchEnv(n, threads=2)
    batch.reset(seeds, np.full(n, OCCLUDERS, np.int32), STACKED)
    observations = batch.observe()
    batched = [laxray.Policy("darss", **CANDIDATES) for _ in range(n)]
    actions, has = laxray.decide_batch(batched, observations, None, 2)
    singles = [laxray.Policy("darss", **CANDIDATES).decide(o) for o in observations]
    assert [bool(h) for h in has] == [d["has_action"] for d in singles]
    assert [a for a, h in zip(actions, has) if h] == [d["action"] for d in singles
                                                      if d["has_action"]]
    # what decide_batch returns, BatchEnv steps
    batch.step(actions, has)


# --- bad input: one clear error naming the field, nothing changes ---------------------------

def test_bad_actions_and_arguments_are_refused(picking_scenes):
    env = stacked_env()
    _, info = env.reset(options=scene(picking_scenes[0]))
    before = env.unwrapped._env.state()
    n = env.action_space.n
    with pytest.raises(laxray.Error, match=rf"action {n} is outside the action space \[0, {n}\)"):
        env.step(n)
    with pytest.raises(TypeError, match="a laxray.PushAction or a laxray.PickPlaceAction"):
        env.step("pick")
    target_label = laxray.PickPlaceAction(info["pick_places"][0].label, 0.0, 0.0, onto=201)
    with pytest.raises(laxray.Error, match="pick_place.onto 201 is not shown"):
        env.step(target_label)
    assert env.unwrapped._env.state() == before and env.unwrapped._pushes == 0
    with pytest.raises(laxray.Error, match="actions must be one of pushes, all"):
        laxray.ShelfEnv(occluders=OCCLUDERS, actions="picks")
    with pytest.raises(laxray.Error, match="pick_place: options .* need actions=\"all\""):
        laxray.ShelfEnv(occluders=OCCLUDERS, pick_place={"floor_x": 2})
    with pytest.raises(TypeError, match="pick_place must be a dict"):
        stacked_env(pick_place=[("floor_x", 2)])
    with pytest.raises(laxray.Error, match="floor_x must be an integer in"):
        stacked_env(pick_place={"floor_x": 0})
    with pytest.raises(laxray.Error, match="unknown pick_place_candidates key \"spots\""):
        stacked_env(pick_place={"spots": 4})
    vector = laxray.VectorShelfEnv(2, occluders=OCCLUDERS, scenario=STACKED, actions="all")
    vector.reset(seed=0)
    m = vector.single_action_space.n
    with pytest.raises(laxray.Error, match=rf"action {m} is outside the action space"):
        vector.step(np.array([0, m]))
    batch = laxray.BatchEnv(2, threads=1)
    batch.reset(np.array([1, 2], np.uint64), np.array([4, 4], np.int32))
    batch.observe()
    with pytest.raises(TypeError, match=r"pushes\[1\] must be a laxray.PushAction or "
                                        r"laxray.PickPlaceAction"):
        batch.step([laxray.PushAction(), "pick"])
    with pytest.raises(TypeError, match="BatchEnv.step: outcome must have dtype int8"):
        batch.step([None, None], np.zeros(2, np.uint8), outcome=np.zeros(2, np.int32))
