"""Every argument form gymnasium documents for `Env.reset`, `VectorEnv.reset` (SyncVectorEnv's:
seed None, an int, a list of ints or None; options None or a dict, with "reset_mask") and the
envs' constructors (render_mode; make_vec's max_episode_steps), each tested on ShelfEnv and
VectorShelfEnv; a bad form raises a TypeError or laxray.Error naming the argument."""
import numpy as np
import pytest

# gymnasium is found (vendored or installed) before laxray is imported, as in test_gym
from test_gym import first_valid, gym, gymnasium, table_scene  # noqa: F401  (gym: a fixture)

import laxray

N = 3


def scene_seeds(env, **reset):
    return env.reset(**reset)[1]["scene_seed"].tolist()


# --- ShelfEnv.reset(*, seed=None, options=None) ------------------------------------------

def test_shelf_reset_seed_forms():
    env = laxray.ShelfEnv(occluders=[2, 4, 6])
    first = env.reset(seed=3)[1]
    # an int seed resets np_random; np.integer seeds are ints; None goes on from np_random
    assert env.reset(seed=3)[1]["scene_seed"] == first["scene_seed"]
    assert env.reset(seed=np.int64(3))[1]["scene_seed"] == first["scene_seed"]
    assert env.np_random_seed == 3
    after = env.reset(seed=None)[1]["scene_seed"]
    twin = laxray.ShelfEnv(occluders=[2, 4, 6])
    twin.reset(seed=3)
    assert twin.reset()[1]["scene_seed"] == after != first["scene_seed"]
    # no seed at all on the first reset: np_random from entropy
    assert laxray.ShelfEnv(occluders=4).reset()[1]["occluders"] == 4
    # big seeds are seeds (gymnasium: any int >= 0)
    env.reset(seed=2**70)


@pytest.mark.parametrize("seed, error", [(True, TypeError), (1.5, TypeError), ("3", TypeError),
                                         (np.array([3]), TypeError), (-1, ValueError)])
def test_shelf_reset_bad_seeds(seed, error):
    env = laxray.ShelfEnv(occluders=4)
    env.reset(seed=1)
    state = env.np_random.bit_generator.state
    with pytest.raises(error, match="seed"):
        env.reset(seed=seed)
    assert env.np_random.bit_generator.state == state  # nothing changed


def test_shelf_reset_options_forms():
    env = laxray.ShelfEnv(occluders=4)
    for options in (None, {}):
        env.reset(seed=0, options=options)
    assert env.reset(options=table_scene(4, 2))[1]["scene_seed"] == laxray.scene_seed(0, 4, 2)
    for options in ([], "scene_seed", [("occluders", 4)]):
        with pytest.raises(TypeError, match="options must be a dict or None"):
            env.reset(options=options)
    # a bad option is refused before the seed is applied
    env.reset(seed=1)
    state = env.np_random.bit_generator.state
    with pytest.raises(laxray.Error, match="options occluders"):
        env.reset(seed=2, options={"occluders": 5})
    assert env.np_random.bit_generator.state == state
    # keyword-only, as gymnasium.Env.reset
    with pytest.raises(TypeError):
        env.reset(3)


# --- the constructors: render_mode, and gymnasium.make's keywords -------------------------

def test_constructor_render_mode_forms():
    for make in (laxray.ShelfEnv, lambda **kw: laxray.VectorShelfEnv(2, **kw)):
        assert make(occluders=4).render_mode is None
        assert make(occluders=4, render_mode="rgb_array").render_mode == "rgb_array"
        with pytest.raises(TypeError, match="render_mode must be None or a str"):
            make(occluders=4, render_mode=1)
        with pytest.raises(laxray.Error, match="render_mode must be None or 'rgb_array'"):
            make(occluders=4, render_mode="human")


def test_vector_render():
    env = laxray.VectorShelfEnv(N, occluders=4, render_mode="rgb_array")
    assert env.metadata["render_modes"] == ["rgb_array"]
    with pytest.raises(laxray.Error, match="reset"):
        env.render()
    env.reset(seed=0)
    pictures = env.render()
    assert isinstance(pictures, tuple) and len(pictures) == N
    for i, p in enumerate(pictures):
        assert p.dtype == np.uint8 and p.shape == (*env.single_observation_space["depth"].shape, 3)
        single = laxray.ShelfEnv(occluders=4, render_mode="rgb_array")
        single.reset(options={"scene_seed": int(env.reset(env_id=[i])[1]["scene_seed"][0]),
                              "occluders": 4})
        assert np.array_equal(env.render()[i], single.render())
    assert laxray.VectorShelfEnv(2, occluders=4).render() is None


def test_max_episode_steps():
    # gymnasium's time limit on the vector env (make_vec passes a registered one)
    env = laxray.VectorShelfEnv(N, occluders=8, max_actions=10, max_episode_steps=2, seed=1)
    _, info = env.reset()
    ends = []
    for _ in range(2):
        _, _, terminated, truncated, info = env.step(
            np.array([first_valid(m) for m in info["action_mask"]]))
        ends.append(terminated | truncated)
    assert ends[1].all() and info["elapsed_step"].tolist() == [2] * N
    for value, error in ((0, ValueError), (1.5, TypeError), (True, TypeError)):
        with pytest.raises(error, match="max_episode_steps"):
            laxray.VectorShelfEnv(2, max_episode_steps=value)


def test_make_forms(gym):
    # gymnasium.make: render_mode, its "_list" form (RenderCollection) and max_episode_steps
    # (TimeLimit)
    env = gym.make("laxray/Shelf-v0", occluders=4, render_mode="rgb_array_list",
                   max_episode_steps=1)
    _, info = env.reset(seed=0)
    _, _, terminated, truncated, _ = env.step(first_valid(info["action_mask"]))
    assert terminated or truncated
    assert len(env.render()) == 2
    # make_vec's vector entry point: render_mode and max_episode_steps reach VectorShelfEnv
    envs = gym.make_vec("laxray/Shelf-v0", num_envs=N, vectorization_mode="vector_entry_point",
                        occluders=8, render_mode="rgb_array", max_episode_steps=1)
    _, info = envs.reset(seed=0)
    assert len(envs.render()) == N
    _, _, terminated, truncated, _ = envs.step(
        np.array([first_valid(m) for m in info["action_mask"]]))
    assert (terminated | truncated).all()


# --- VectorShelfEnv.reset(seed=None, env_id=None, options=None) ---------------------------

def test_vector_reset_seed_forms():
    env = laxray.VectorShelfEnv(N, occluders=[4, 8])
    base = scene_seeds(env, seed=5)
    # an int: every env's base seed, as the constructor's; np.integer too; [s] * n is the same
    assert scene_seeds(laxray.VectorShelfEnv(N, occluders=[4, 8], seed=5)) == base
    assert scene_seeds(env, seed=np.int64(5)) == base
    assert scene_seeds(env, seed=[5] * N) == base
    assert scene_seeds(env, seed=(5,) * N) == base
    assert scene_seeds(env, seed=np.full(N, 5)) == base
    # None: the sequences go on (episode 1 of each env)
    env.reset(seed=5)
    nxt = scene_seeds(env, seed=None)
    assert all(a != b for a, b in zip(nxt, base))
    # a list: env by env; None leaves that env's sequence going on
    env.reset(seed=5)
    mixed = scene_seeds(env, seed=[7, None, 9])
    assert mixed[0] == scene_seeds(laxray.VectorShelfEnv(N, occluders=[4, 8], seed=7))[0]
    assert mixed[1] == nxt[1]
    assert mixed[2] == scene_seeds(laxray.VectorShelfEnv(N, occluders=[4, 8], seed=9))[2]
    # gymnasium's keyword call, options None
    env.reset(seed=0, options=None)


@pytest.mark.parametrize("seed, error, match", [
    ([1, 2], ValueError, "num_envs=3 entries"),
    ([1, True, 2], TypeError, r"seed\[1\]"),
    ([1, -2, 2], ValueError, r"seed\[1\]"),
    ([1, 2.5, 2], TypeError, r"seed\[1\]"),
    (np.ones((N, 1), np.int64), TypeError, "seed"),
    (1.5, TypeError, "seed"),
    (-1, ValueError, "seed"),
    ("7", TypeError, "seed"),
])
def test_vector_reset_bad_seeds(seed, error, match):
    env = laxray.VectorShelfEnv(N, occluders=4, seed=2)
    before = scene_seeds(env)
    with pytest.raises(error, match=match):
        env.reset(seed=seed)
    # nothing changed: the next reset continues as a twin's
    twin = laxray.VectorShelfEnv(N, occluders=4, seed=2)
    twin.reset()
    assert scene_seeds(env) == scene_seeds(twin) and before


def test_vector_reset_seed_list_with_env_id():
    env = laxray.VectorShelfEnv(N, occluders=4)
    env.reset()
    row = env.reset(seed=[None, 7, None], env_id=[1])[1]["scene_seed"]
    assert row.tolist() == [scene_seeds(laxray.VectorShelfEnv(N, occluders=4, seed=7))[1]]
    with pytest.raises(laxray.Error, match=r"seed\[0\]: env 0 is not reset"):
        env.reset(seed=[3, 7, None], env_id=[1])


def test_vector_reset_mask():
    env = laxray.VectorShelfEnv(N, occluders=4, seed=1)
    twin = laxray.VectorShelfEnv(N, occluders=4, seed=1)
    first = scene_seeds(env)
    twin.reset()
    mask = np.array([False, True, False])
    options = {"reset_mask": mask}
    obs, info = env.reset(options=options)
    assert "reset_mask" in options  # the caller's dict is left as it was
    # every env's row; the reset one as env_id=[1] resets it, the others unchanged
    _, alone = twin.reset(env_id=[1])
    assert obs["depth"].shape[0] == N and info["_scene_seed"].tolist() == mask.tolist()
    assert info["scene_seed"].tolist() == [first[0], alone["scene_seed"][0], first[2]]
    assert all(info[k].tolist() == mask.tolist() for k in info if k.startswith("_"))
    # with named scenes: one entry per env it resets
    _, info = env.reset(options={"reset_mask": mask, "scene_seeds": [11], "occluders": [2]})
    assert info["scene_seed"][1] == 11 and info["occluders"][1] == 2
    for options, error, match in (({"reset_mask": [False, True, False]}, TypeError, "bool array"),
                                  ({"reset_mask": np.array([0, 1, 0])}, TypeError, "bool array"),
                                  ({"reset_mask": np.ones(2, bool)}, ValueError, "shape"),
                                  ({"reset_mask": np.zeros(N, bool)}, ValueError, "at least one"),
                                  ({"reset_mask": mask, "scene_seeds": [1, 2]}, ValueError,
                                   "scene_seeds")):
        with pytest.raises(error, match=match):
            env.reset(options=options)
    with pytest.raises(laxray.Error, match="reset_mask and env_id"):
        env.reset(env_id=[1], options={"reset_mask": mask})
    for options in ([], "x"):
        with pytest.raises(TypeError, match="options must be a dict or None"):
            env.reset(options=options)


def test_sync_vector_env_forms(gym):
    # gymnasium's own vector envs over ShelfEnv pass each form on: seed lists, reset_mask
    envs = gym.make_vec("laxray/Shelf-v0", num_envs=N, vectorization_mode="sync", occluders=4)
    _, info = envs.reset(seed=[1, None, 3])
    single = laxray.ShelfEnv(occluders=4)
    assert info["scene_seed"][0] == single.reset(seed=1)[1]["scene_seed"]
    assert info["scene_seed"][2] == single.reset(seed=3)[1]["scene_seed"]
    envs.reset(seed=0)
    _, info = envs.reset(options={"reset_mask": np.array([True, False, False])})
    assert info["_scene_seed"].tolist() == [True, False, False]
