"""Privileged save and restore (a planner's ALE cloneState / MuJoCo mjData copy): Env,
ShelfEnv and VectorShelfEnv go back to a saved state, and the same actions then give the same
observations, rewards and infos, bit for bit; a state restores into another env of the same
arguments, and a mismatching env or a wrong object is refused by name."""
import copy
import os
import pickle

import numpy as np
import pytest

import laxray

SOURCE = os.environ.get("LAXRAY_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
NOISE = os.path.join(SOURCE, "scenarios", "noise", "high.json")  # camera jitter included


def first_valid(mask):
    valid = np.flatnonzero(mask)
    return int(valid[0]) if len(valid) else 0


def same(a, b):
    # exact equality of what an env returns: arrays bit for bit, Observations by images, reveal,
    # episode and step, PushActions by value, the rest by ==
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, laxray.Observation):
        return a == b and (a.episode, a.step) == (b.episode, b.step) and all(
            same(getattr(a, k), getattr(b, k)) for k in ("depth", "labels", "target_mask"))
    if isinstance(a, float):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    return type(a) is type(b) and a == b


def frozen(value):
    # a deep copy of what an env returned (its buffers are overwritten by the next call)
    if isinstance(value, dict):
        return {k: frozen(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(frozen(v) for v in value)
    if isinstance(value, np.ndarray):
        return value.copy()
    return value


# --- the core Env -------------------------------------------------------------------------

def core_run(env, steps):
    # first candidates until done: observations and step dicts
    out = []
    for _ in range(steps):
        obs = env.observe()
        pushes = laxray.candidate_pushes(obs)
        if env.done or not pushes:
            break
        out.append((obs, env.step(pushes[-1])))
    return out


@pytest.mark.parametrize("noise", ["", NOISE])
def test_core_env_restores_bit_for_bit(noise):
    env = laxray.Env(noise=noise)
    env.reset(laxray.scene_seed(0, 6, 3), 6)
    core_run(env, 2)
    saved = env.save_state_privileged()
    assert saved.ready and saved.steps == 2
    first = core_run(env, 10)
    assert first, "the scene ended before the replay"
    for _ in range(2):  # a state restores any number of times
        env.restore_state_privileged(saved)
        assert env.steps == 2
        assert same(core_run(env, 10), first)
    # into a fresh env of the same configuration (never reset), and its renders agree
    other = laxray.Env(noise=noise)
    other.restore_state_privileged(saved)
    env.restore_state_privileged(saved)
    assert same(other.render_rgb(), env.render_rgb())
    assert same(core_run(other, 10), first)


def test_core_env_restore_across_a_reset():
    # a snapshot of another episode: the env goes back to that scene and its episode ids go on
    # as the saved env's would
    env, twin = laxray.Env(), laxray.Env()
    for e in (env, twin):
        e.reset(7, 4)
    saved = env.save_state_privileged()
    env.reset(8, 6)
    core_run(env, 3)
    env.restore_state_privileged(saved)
    assert same(core_run(env, 10), core_run(twin, 10))
    env.reset(9, 4)
    twin.reset(9, 4)
    assert same(env.observe(), twin.observe())


def test_core_env_restore_refusals():
    env = laxray.Env(reveal=0.5)
    env.reset(1, 4)
    saved = env.save_state_privileged()
    for other, field in ((laxray.Env(), "reveal"), (laxray.Env(reveal=0.5, max_actions=3),
                                                    "max_actions"),
                         (laxray.Env(reveal=0.5, noise=NOISE), "noise.depth_sigma_base")):
        with pytest.raises(laxray.Error, match=f"restore_state_privileged.*{field}"):
            other.restore_state_privileged(saved)
        assert not other.ready  # nothing changed
    with pytest.raises(TypeError, match="snapshot must be a laxray.EnvSnapshot"):
        env.restore_state_privileged({"x": []})
    with pytest.raises(TypeError):
        laxray.EnvSnapshot()
    for clone in (pickle.dumps, copy.deepcopy):
        with pytest.raises(TypeError):
            clone(saved)
    # an unreset env's snapshot restores an unreset env
    blank = laxray.Env(reveal=0.5).save_state_privileged()
    assert not blank.ready
    env.restore_state_privileged(blank)
    assert not env.ready
    with pytest.raises(laxray.Error, match="before reset"):
        env.observe()


# --- ShelfEnv -------------------------------------------------------------------------------

def shelf_run(env, steps, info):
    # first valid actions for `steps` steps, a reset (from np_random) whenever an episode ends
    out = []
    for _ in range(steps):
        result = env.step(first_valid(info["action_mask"]))
        info = result[4]
        out.append(frozen(result))
        if result[2] or result[3]:
            reset = env.reset()
            info = reset[1]
            out.append(frozen(reset))
    return out, info


@pytest.mark.parametrize("noise", ["", NOISE])
def test_shelf_env_restores_bit_for_bit(noise):
    env = laxray.ShelfEnv(occluders=[4, 6], max_actions=3, noise=noise, render_mode="rgb_array")
    _, info = env.reset(seed=11)
    _, info = shelf_run(env, 2, info)
    saved = env.save_state_privileged()
    picture = env.render()
    # past the episode's end: the next episodes' scenes come from the restored np_random
    first, _ = shelf_run(env, 9, info)
    assert any(len(r) == 2 for r in first), "no reset on the way"
    for _ in range(2):
        env.restore_state_privileged(saved)
        assert same(env.render(), picture)
        again, _ = shelf_run(env, 9, info)
        assert same(again, first)
    # into another ShelfEnv of the same arguments (render_mode may differ)
    other = laxray.ShelfEnv(occluders=[4, 6], max_actions=3, noise=noise)
    other.restore_state_privileged(saved)
    assert same(shelf_run(other, 9, info)[0], first)


def test_shelf_env_saving_changes_nothing():
    # a run that saves at every step equals one that never does (same seed)
    runs = []
    for save in (False, True):
        env = laxray.ShelfEnv(occluders=4, max_actions=4)
        _, info = env.reset(seed=5)
        out = []
        for _ in range(10):
            if save:
                env.save_state_privileged()
            part, info = shelf_run(env, 1, info)
            out += part
        runs.append(out)
    assert same(runs[0], runs[1])


def test_shelf_env_restore_refusals():
    env = laxray.ShelfEnv(occluders=4)
    env.reset(seed=0)
    saved = env.save_state_privileged()
    for kwargs, name in ((dict(occluders=6), "occluders"), (dict(occluders=4, reveal=0.5),
                                                           "reveal"),
                         (dict(occluders=4, reward="success"), "reward"),
                         (dict(occluders=4, max_actions=3), "max_actions")):
        other = laxray.ShelfEnv(**kwargs)
        with pytest.raises(laxray.Error, match=f"ShelfEnv.restore_state_privileged.*{name}"):
            other.restore_state_privileged(saved)
        with pytest.raises(laxray.Error, match="reset"):
            other.step(0)  # nothing changed: still before its first reset
    with pytest.raises(TypeError, match="state must be a ShelfEnvState"):
        env.restore_state_privileged(saved.core)
    vec = laxray.VectorShelfEnv(2, occluders=4)
    vec.reset()
    with pytest.raises(TypeError, match="state must be a VectorShelfEnvState"):
        vec.restore_state_privileged(saved)
    with pytest.raises(TypeError):
        pickle.dumps(saved)


# --- VectorShelfEnv -------------------------------------------------------------------------

def vector_run(env, info, steps):
    out = []
    for _ in range(steps):
        actions = np.array([first_valid(m) for m in info["action_mask"]])
        result = env.step(actions)
        info = result[4]
        out.append(frozen(result))
    return out, info


def test_vector_env_restores_bit_for_bit():
    env = laxray.VectorShelfEnv(3, occluders=[4, 8], max_actions=2, threads=2, seed=4,
                                noise=NOISE)
    _, info = env.reset()
    _, info = vector_run(env, info, 3)
    saved = env.save_state_privileged()
    first, _ = vector_run(env, info, 6)  # auto-resets on the way
    assert len({tuple(r[4]["scene_seed"]) for r in first}) > 1
    env.restore_state_privileged(saved)
    assert same(vector_run(env, info, 6)[0], first)
    # into another one of the same arguments but threads
    other = laxray.VectorShelfEnv(3, occluders=[4, 8], max_actions=2, threads=1, seed=4,
                                  noise=NOISE)
    other.restore_state_privileged(saved)
    assert same(vector_run(other, info, 6)[0], first)
    # a partial reset after the restore draws as after the save
    env.restore_state_privileged(saved)
    other.restore_state_privileged(saved)
    assert same(frozen(env.reset(env_id=[1])), frozen(other.reset(env_id=[1])))


def test_vector_env_restore_refusals():
    env = laxray.VectorShelfEnv(2, occluders=4)
    env.reset()
    saved = env.save_state_privileged()
    for kwargs, name in ((dict(num_envs=3, occluders=4), "num_envs"),
                         (dict(num_envs=2, occluders=4, max_actions=3), "max_actions"),
                         (dict(num_envs=2, occluders=4, max_episode_steps=3),
                          "max_episode_steps")):
        other = laxray.VectorShelfEnv(**kwargs)
        with pytest.raises(laxray.Error,
                           match=f"VectorShelfEnv.restore_state_privileged.*{name}"):
            other.restore_state_privileged(saved)
    with pytest.raises(TypeError, match="VectorShelfEnvState"):
        env.restore_state_privileged(None)
