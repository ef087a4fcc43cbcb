"""The suction tool's pick-and-place through Python: Env.step takes a laxray.PickPlaceAction,
reports its kind and outcome, and refuses malformed ones with one clear error, changing
nothing (docs/stacked.md)."""
import pickle

import numpy as np
import pytest

import laxray

SEED = laxray.scene_seed(0, 4, 0)


def fresh_env():
    env = laxray.Env()
    env.reset(SEED, 4)
    return env


def shown_label(obs):
    return int(np.unique(obs.labels[obs.labels > 0])[0])


def test_the_action_type():
    a = laxray.PickPlaceAction(3, 0.05, -0.02, onto=4)
    assert (a.label, a.dx, a.dz, a.onto) == (3, 0.05, -0.02, 4)
    assert pickle.loads(pickle.dumps(a)) == a
    assert "PickPlaceAction(label=3" in repr(a)
    with pytest.raises(laxray.Error, match="PickPlaceAction.dx must be finite"):
        laxray.PickPlaceAction(3, float("nan"), 0.0)
    with pytest.raises(TypeError, match="PickPlaceAction.dz must be a number"):
        laxray.PickPlaceAction(3, 0.0, "far")
    with pytest.raises(laxray.Error, match="PickPlaceAction.onto"):
        laxray.PickPlaceAction(3, 0.0, 0.0, onto=256)


def test_a_step_reports_its_kind_and_outcome():
    env = fresh_env()
    obs = env.observe()
    before = env.state()
    assert before["support"] == [-1] * len(before["x"])
    # lift an object and set it down where it is: the swept volume is over its own top
    s = env.step(laxray.PickPlaceAction(shown_label(obs), 0.0, 0.0))
    assert s["kind"] == "pick_place"
    assert s["outcome"] in ("placed", "covered", "unseen", "blocked", "missed")
    assert "stop" not in s and "actual_distance" not in s
    assert env.steps == 1
    if s["outcome"] != "placed":
        assert s["reason"] and s["carried"] == 0
        assert env.state() == before


def test_malformed_pick_and_places_change_nothing():
    env = fresh_env()
    obs = env.observe()
    label = shown_label(obs)
    before = env.state()
    with pytest.raises(laxray.Error, match="pick_place.label 200 is not shown"):
        env.step(laxray.PickPlaceAction(200, 0.0, 0.0))
    with pytest.raises(laxray.Error, match="pick_place.label 0 names no object"):
        env.step(laxray.PickPlaceAction(0, 0.0, 0.0))
    with pytest.raises(laxray.Error, match="pick_place.onto 201 is not shown"):
        env.step(laxray.PickPlaceAction(label, 0.0, 0.0, onto=201))
    with pytest.raises(TypeError, match="PushAction or laxray.PickPlaceAction"):
        env.step("pick")
    assert env.steps == 0 and env.state() == before


class Lifter:
    """Lifts the first object it sees and sets it down where it was (a pick-and-place the rule
    refuses as unseen: its own body hides the place), then gives up."""
    name = "lifter_py"

    def decide(self, observation, memory):
        memory["calls"] = memory.get("calls", 0) + 1
        if memory["calls"] > 2:
            return None
        return laxray.PickPlaceAction(shown_label(observation), 0.0, 0.0)


def test_a_python_policy_picks_in_the_bench_and_hashes_as_an_env_loop():
    result = laxray.bench(policies=[Lifter()], occluders=[4], scenes=1, threads=1)
    (rollout,) = result["rollouts"]
    assert rollout["steps"] == 2 and rollout["termination"] == "no_action"
    # the same rollout stepped from Python: the bench's trace hash
    env = fresh_env()
    assert rollout["scene_seed"] == SEED
    initial = env.visible_fraction
    steps, memory = [], {}
    while True:
        action = Lifter().decide(env.observe(), memory)
        if action is None:
            break
        decision = {"action": action, "entropy": 0.0, "candidates": 0}
        steps.append((decision, env.step(action)))
    assert [s["outcome"] for _, s in steps] == ["unseen", "unseen"]
    assert laxray.trace_hash("lifter_py", initial, env.visible_fraction, "no_action", steps) == \
        rollout["trace_hash"]
