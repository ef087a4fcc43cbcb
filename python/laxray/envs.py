"""laxray's engine in gymnasium's shape (`ShelfEnv`) and in EnvPool's (`VectorShelfEnv`).

An action is an index into `candidate_pushes(observation)` of the current observation (the
candidate pushes are ordered by object label, left blade before right blade, at most two per
seen object), or a `laxray.PushAction` such as the built-in policies return. With
`actions="all"` the indices go on past the pushes' block into
`pick_place_candidates(observation)` (the suction tool's candidates, docs/stacked.md), and a
`laxray.PickPlaceAction` is taken too. The observation is a dict of the camera's images:
"depth" (float32, metres), "labels" (uint8 occluder label, 0 = none) and "target_mask" (uint8,
1 where the target is seen).

With gymnasium importable, `ShelfEnv` is a `gymnasium.Env` registered as `ENV_ID`
("laxray/Shelf-v0") and the spaces are gymnasium's; without it, a plain class with the same
methods and attributes over `laxray.spaces`. `REWARDS` names the reward definitions.
"""
import copy
import dataclasses
import functools
import operator
import threading
from dataclasses import dataclass

import numpy as np

from . import _core, spaces
from .spaces import gymnasium as _gymnasium

ENV_ID = "laxray/Shelf-v0"
_NO_COPY = ("a {0} cannot be copied or pickled: it drives its own core env, which a copy would "
            "share; make another {0} with the same arguments and reset it with the same seed")
REWARDS = ("visibility", "success")
# the actions an env offers: the blade's pushes only (the paper's), or pushes and the suction
# tool's pick-and-places
ACTIONS = ("pushes", "all")
# scene seeds drawn for an episode lie in [0, 2**63)
_SEED_RANGE = 2**63


# --- argument checks shared by both environments

def _integer(name, value, low, high=None):
    # bool is an int to Python, never a count here
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer (got {value!r})")
    if value < low or (high is not None and value > high):
        bounds = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise _core.Error(f"{name} must be {bounds} (got {value})")
    return int(value)


def _occluder_counts(occluders):
    # one count, or a non-empty list of counts to draw from per episode
    counts = occluders if isinstance(occluders, (list, tuple)) else [occluders]
    if not counts:
        raise _core.Error("occluders must be an integer or a non-empty list of integers")
    return tuple(_integer("occluders", c, 1) for c in counts)


def _seed(name, value):
    # gymnasium's seed: a non-negative integer (np.integer too; bool never), or None
    return None if value is None else _integer(name, value, 0)


def _options(value):
    # gymnasium's options: a dict, or None for none
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise TypeError(f"options must be a dict or None (got {value!r})")
    return value


def _render_mode(value, modes):
    # gymnasium's constructor convention: None, or one of metadata["render_modes"]
    if value is not None and not isinstance(value, str):
        raise TypeError(f"render_mode must be None or a str (got {value!r})")
    if value is not None and value not in modes:
        allowed = " or ".join(["None"] + [repr(m) for m in modes])
        raise _core.Error(f"render_mode must be {allowed} (got {value!r})")
    return value


def _text(name, value):
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str (a file path, or \"\" for none; got {value!r})")
    return value


@dataclass(frozen=True)
class _Settings:
    """The episode settings both environments share, checked on construction."""

    max_actions: int
    reveal: float
    noise: str
    scenario: str
    reward: str
    actions: str = "pushes"
    # the pick-and-place candidates' options (pick_place_candidates' keywords), sorted items
    pick_place: tuple = ()

    def __post_init__(self):
        # an episode needs a push (the core's range, the protocol's row, allows 0); reveal's
        # range is the core's alone (_core.Env checks it)
        _integer("max_actions", self.max_actions, 1)
        _text("noise", self.noise)
        _text("scenario", self.scenario)
        if self.reward not in REWARDS:
            raise _core.Error(f"reward must be one of {', '.join(REWARDS)} (got {self.reward!r})")
        if self.actions not in ACTIONS:
            raise _core.Error(f"actions must be one of {', '.join(ACTIONS)} "
                              f"(got {self.actions!r})")
        if self.pick_place and self.actions != "all":
            raise _core.Error("pick_place: options of the pick-and-place candidates need "
                              "actions=\"all\"")

    @property
    def picks(self):
        """Does the env offer pick-and-places?"""
        return self.actions == "all"

    def pick_places(self, observation):
        """The observation's candidate pick-and-places (none with actions="pushes")."""
        if not self.picks:
            return []
        return _core.pick_place_candidates(observation, **dict(self.pick_place))

    def pick_places_of(self, observations, threads):
        """Each observation's candidate pick-and-places (None: none), in parallel."""
        if not self.picks:
            return [[] for _ in observations]
        return _core._pick_place_candidates_batch(observations, threads, **dict(self.pick_place))

    def reward_of(self, before, after, terminated):
        """The step's reward: the visible fraction's change, or 1 on revealing (`success`)."""
        if self.reward == "success":
            return np.where(terminated, 1.0, 0.0)
        return after - before


@dataclass(frozen=True)
class ShelfEnvState:
    """Privileged: a ShelfEnv's whole state, from `ShelfEnv.save_state_privileged()`. Opaque:
    restore it with `restore_state_privileged`; it does not pickle (the core's snapshot does
    not)."""

    settings: tuple
    core: object  # laxray.EnvSnapshot
    np_random: object
    np_random_seed: object
    observation: object
    scene_seed: object
    scene_occluders: object
    pushes: int
    ended: bool


@dataclass(frozen=True)
class VectorShelfEnvState:
    """Privileged: a VectorShelfEnv's whole state, from
    `VectorShelfEnv.save_state_privileged()`. Opaque: restore it with
    `restore_state_privileged`; it does not pickle."""

    settings: tuple
    cores: tuple  # laxray.EnvSnapshot per env
    seeds: tuple
    observations: tuple
    arrays: dict


def _same_configuration(who, mine, saved):
    # a state restores into an env of the same arguments only: the first that differs is named
    for (name, value), (_, saved_value) in zip(mine, saved):
        if value != saved_value:
            raise _core.Error(f"{who}.restore_state_privileged: state was saved from an env "
                              f"with another {name} ({saved_value!r}, this env: {value!r})")


def _camera_size(env, occluders, settings):
    # the images' (height, width): one probe scene (the most occluders: the fastest to hide
    # the target behind); its pick-and-places check the candidates' options at once
    env.reset(0, max(occluders), settings.scenario)
    obs = env.observe()
    settings.pick_places(obs)
    return obs.height, obs.width


def _pick_place_settings(pick_place):
    # the candidates' options, a dict of pick_place_candidates' keywords (None: the defaults)
    if pick_place is None:
        return ()
    if not isinstance(pick_place, dict):
        raise TypeError(f"pick_place must be a dict of options or None (got {pick_place!r})")
    for key in pick_place:
        if not isinstance(key, str):
            raise TypeError(f"pick_place's keys must be str (got {key!r})")
    return tuple(sorted(pick_place.items()))


def _pick_place_slots(occluders, settings):
    # the pick-and-place block of the action space: every seen object (at most the occluder
    # count) to each floor spot and, restacking, onto each other object's top
    if not settings.picks:
        return 0
    return _core._pick_place_slots(occluders, **dict(settings.pick_place))


def _bounded(pick_places, slots):
    # a candidate list longer than its block would leave some out of the action space
    if len(pick_places) > slots:
        raise _core.Error(f"pick_place_candidates gave {len(pick_places)} candidates, more than "
                          f"the action space's {slots} pick-and-place slots")
    return pick_places


def _observation_space(height, width):
    shape = (height, width)
    return spaces.dict_space({
        "depth": spaces.box(0.0, np.inf, shape, np.float32),
        "labels": spaces.box(0, 255, shape, np.uint8),
        "target_mask": spaces.box(0, 1, shape, np.uint8),
    })


def _action_mask(candidates, n, pick_places=(), start=None):
    # int8, as gymnasium's Discrete.sample(mask=...) wants it: the pushes' block, then the
    # pick-and-places' from `start`
    mask = np.zeros(n, dtype=np.int8)
    mask[: len(candidates)] = 1
    if pick_places:
        mask[start: start + len(pick_places)] = 1
    return mask


def _index(action, n):
    # a candidate index inside the action space (beyond the candidates is allowed: no push)
    try:
        index = operator.index(action)
    except TypeError:
        raise TypeError(f"action must be a candidate index, a laxray.PushAction or a "
                        f"laxray.PickPlaceAction (got {action!r})") from None
    if not 0 <= index < n:
        raise _core.Error(f"action {index} is outside the action space [0, {n})")
    return index


def _candidate(index, start, candidates, pick_places):
    # the action of an index: the pushes' block below `start`, the pick-and-places' from it;
    # None where the block has no candidate
    if index < start:
        return candidates[index] if index < len(candidates) else None
    j = index - start
    return pick_places[j] if j < len(pick_places) else None


_ACTION_TYPES = (_core.PushAction, _core.PickPlaceAction)


def _claimed(method):
    # one thread at a time in an env, as the core's Env: a call from a second thread while one
    # runs raises at once (a step is several core calls; interleaved, a step could run on the
    # other thread's scene)
    @functools.wraps(method)
    def claimed(self, *args, **kwargs):
        lock = self.__dict__.setdefault("_claim", threading.Lock())
        if not lock.acquire(blocking=False):
            raise _core.Error(f"this {type(self).__name__} is in use by another thread (one env "
                              "per thread)")
        try:
            return method(self, *args, **kwargs)
        finally:
            lock.release()
    return claimed


class _Uncopyable:
    """An env drives its own core env, which a copy would share: copy, deepcopy and pickle
    raise TypeError, saying what to do instead."""

    def __copy__(self):
        raise TypeError(_NO_COPY.format(type(self).__name__))

    def __deepcopy__(self, memo):
        raise TypeError(_NO_COPY.format(type(self).__name__))

    def __reduce_ex__(self, protocol):
        raise TypeError(_NO_COPY.format(type(self).__name__))


class _PlainEnv:
    """What ShelfEnv has of gymnasium.Env when gymnasium is absent: metadata, render_mode, spec,
    np_random (seeded by reset(seed=...) as gymnasium seeds it), close and unwrapped."""

    metadata = {"render_modes": []}
    render_mode = None
    spec = None
    _np_random = None
    _np_random_seed = None

    @property
    def np_random(self):
        """The environment's Generator (seeded from entropy on first use)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @property
    def np_random_seed(self):
        """The seed of the last reset(seed=...), -1 when np_random came from entropy."""
        return -1 if self._np_random_seed is None else self._np_random_seed

    def reset(self, *, seed=None, options=None):
        """With `seed`, a new Generator: PCG64 over SeedSequence(seed), as gymnasium's."""
        if seed is not None:
            self._np_random = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
            self._np_random_seed = seed

    def close(self):
        """Nothing to release."""

    @property
    def unwrapped(self):
        """The environment itself (nothing wraps it)."""
        return self


class ShelfEnv(_Uncopyable, _gymnasium.Env if _gymnasium else _PlainEnv):
    """One shelf: find the hidden target by pushing occluders sideways (gymnasium's Env API).

    Arguments: `occluders` (an int, or a list to draw one from per episode with `np_random`),
    `max_actions` (the action budget), `reveal` (the visible fraction that counts as revealed),
    `noise` (a sensor noise JSON file, "" none), `scenario` (a scenario file whose "generator"
    to use, "" the default), `reward`, `render_mode` (None, or "rgb_array": `render()` returns
    the shaded colour picture of the shelf now, (height x width x 3) uint8, from the engine's
    renderer), `actions` ("pushes", or "all": pick-and-places too, below) and `pick_place`
    (None, or a dict of the pick-and-place candidates' options: pick_place_candidates'
    keywords).

    Observation: {"depth", "labels", "target_mask"}, each (height x width), read-only views of
    the core's Observation. Action: `Discrete(2 * max occluders)`, an index into the current
    candidate pushes (`info["candidates"]`, valid ones set in `info["action_mask"]`), or a
    `laxray.PushAction`. An index with no candidate pushes nothing (reward 0,
    `info["action_valid"]` False) but spends one action of the budget; the observation is
    unchanged (the same `info["observation"]`, of the same step), so a built-in
    `laxray.Policy` that decided on it refuses to decide on it again ("already decided at step
    k"). Invalid indices are for learning agents: a built-in policy's action, a PushAction, is
    always valid.

    Reward, `reward="visibility"` (the default): the change of the target's visible fraction by
    the step (negative when a push hides more of it). `reward="success"`: 1.0 on the step that
    reveals the target, else 0.0.

    Episode end: `terminated` when the target is revealed (visible fraction >= reveal);
    `truncated` when not, but the budget is spent or no candidate push is left.

    Pick-and-places (the suction tool, docs/stacked.md): with `actions="all"` the action space
    is `Discrete(pick_place_start + P)`: indices below `pick_place_start` (2 * max occluders)
    are the pushes as above, index `pick_place_start + j` is `info["pick_places"][j]` (the
    observation's `laxray.pick_place_candidates`, with the options of the dict `pick_place`),
    and P = max occluders * (floor spots + max occluders - 1) bounds their count;
    `info["action_mask"]` marks the valid indices of both blocks, and a
    `laxray.PickPlaceAction` is taken as is. `truncated` then needs no candidate of either
    kind. With `actions="pushes"` (the default) the env is the push-only env above.

    A ShelfEnv drives one core env: it cannot be copied or pickled (a copy would share it); make
    another ShelfEnv with the same arguments and reset it with the same seed instead. A planner
    goes back to a state with the privileged `save_state_privileged()` /
    `restore_state_privileged(state)`.

    `reset(*, seed=None, options=None)` takes gymnasium's forms: seed None or an int >= 0,
    options None or a dict; `render_mode` None or one of metadata["render_modes"].
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, occluders=8, max_actions=_core.DEFAULT_MAX_ACTIONS,
                 reveal=_core.DEFAULT_REVEAL, noise="", scenario="",
                 reward="visibility", render_mode=None, actions="pushes", pick_place=None):
        self.render_mode = _render_mode(render_mode, self.metadata["render_modes"])
        self._occluders = _occluder_counts(occluders)
        self._settings = _Settings(max_actions, reveal, noise, scenario, reward, actions,
                                   _pick_place_settings(pick_place))
        self._env = _core.Env(max_actions, reveal, noise)
        self.observation_space = _observation_space(
            *_camera_size(self._env, self._occluders, self._settings))
        # the pushes' block, then (actions="all") the pick-and-places'
        self.pick_place_start = 2 * max(self._occluders)
        self._pick_place_slots = _pick_place_slots(max(self._occluders), self._settings)
        self.action_space = spaces.discrete(self.pick_place_start + self._pick_place_slots)
        # the episode: nothing until reset()
        self._observation = None
        self._candidates = []
        self._pick_places = []
        self._scene_seed = self._scene_occluders = None
        self._pushes = 0
        self._ended = True

    @_claimed
    def reset(self, *, seed=None, options=None):
        """Start an episode: seed `np_random` with `seed` (if given), then draw the scene.

        `options` may name the scene: {"scene_seed": int in [0, 2**64), "occluders": int} (e.g.
        a Table I scene: `laxray.scene_seed(seed, occluders, scene)`); what it leaves out is
        drawn from `np_random` (occluders from the given list, scene seed in [0, 2**63)).
        Returns (observation, info); info: visible_fraction, scene_seed, occluders,
        observation (the laxray.Observation, for the built-in policies), action_mask,
        candidates, pushes; with actions="all" also pick_places."""
        # checked before anything changes (gymnasium's own seed check takes True as 1)
        seed, named = _seed("seed", seed), self._named_scene(_options(options))
        super().reset(seed=seed)
        occluders, scene_seed = self._scene(named)
        self._env.reset(scene_seed, occluders, self._settings.scenario)
        self._scene_occluders, self._scene_seed = occluders, scene_seed
        self._pushes = 0
        self._ended = False
        self._look()
        return self._obs(), self._info()

    def _named_scene(self, options):
        # the scene `options` names (checked before the reset seeds anything)
        unknown = set(options) - {"scene_seed", "occluders"}
        if unknown:
            raise _core.Error(f"options: unknown keys {sorted(unknown)} "
                              f"(known: scene_seed, occluders)")
        named = {}
        if "occluders" in options:
            named["occluders"] = _integer("options occluders", options["occluders"], 1,
                                          max(self._occluders))
        if "scene_seed" in options:
            named["scene_seed"] = _integer("options scene_seed", options["scene_seed"], 0,
                                           2**64 - 1)
        return named

    def _scene(self, named):
        # the draws come first, so that a named scene leaves np_random as it would be
        occluders = self._occluders[self.np_random.integers(len(self._occluders))]
        scene_seed = int(self.np_random.integers(_SEED_RANGE))
        return named.get("occluders", occluders), named.get("scene_seed", scene_seed)

    @_claimed
    def step(self, action):
        """Push or pick-and-place: `action` a candidate index (see the class), a
        laxray.PushAction or a laxray.PickPlaceAction (passed to the core as is). Returns
        (observation, reward, terminated, truncated, info); info as reset()'s, and "step" (the
        core's step dict, a pick-and-place's with kind, outcome, reason and support; when the
        index had no candidate a push's keys with object -1, actual_distance 0, carried 0,
        chain [], stop "none"), "action_valid". laxray.Error after the episode ended (reset
        first)."""
        if self._ended:
            raise _core.Error("ShelfEnv.step: the episode has ended (or never began); "
                              "call reset()")
        push = self._push_of(action)
        before = self._env.visible_fraction
        result = None if push is None else self._env.step(push)
        self._pushes += 1
        if push is not None:
            self._look()
        terminated = bool(self._env.revealed)
        truncated = not terminated and (self._pushes >= self._settings.max_actions
                                        or not (self._candidates or self._pick_places))
        self._ended = terminated or truncated
        reward = float(self._settings.reward_of(before, self._env.visible_fraction, terminated))
        if result is None:
            # no push: the same keys as the core's step dict (gymnasium's vector envs batch
            # infos key by key, so a key keeps its type from step to step)
            result = {"object": -1, "actual_distance": 0.0, "carried": 0, "chain": [],
                      "stop": "none", "visible_fraction": self._env.visible_fraction,
                      "done": self._ended}
        info = self._info()
        info.update(step=result, action_valid=push is not None)
        return self._obs(), reward, terminated, truncated, info

    @_claimed
    def render(self):
        """With render_mode "rgb_array": the shaded colour picture of the shelf now, (height x
        width x 3) uint8 (laxray.Error before reset()); with render_mode None: None."""
        if self.render_mode is None:
            return None
        if self._observation is None:
            raise _core.Error("ShelfEnv.render: reset() first")
        return self._env.render_rgb()

    @_claimed
    def save_state_privileged(self):
        """Privileged (a planner's or a tool's, never a policy's: it holds the hidden scene):
        the env's whole state as a `ShelfEnvState`, the core env's (`laxray.EnvSnapshot`: scene,
        true poses, frame, noise keys and counters) with the episode's and `np_random`'s.
        `restore_state_privileged(state)` goes back to it, any number of times."""
        return ShelfEnvState(
            settings=self._configuration(), core=self._env.save_state_privileged(),
            np_random=copy.deepcopy(self._np_random), np_random_seed=self._np_random_seed,
            observation=self._observation, scene_seed=self._scene_seed,
            scene_occluders=self._scene_occluders, pushes=self._pushes, ended=self._ended)

    @_claimed
    def restore_state_privileged(self, state):
        """Privileged: the env as it was when `state` (from `save_state_privileged()`, of this
        env or of another ShelfEnv of the same arguments) was saved; then the same actions give
        the same observations, rewards and infos, bit for bit. TypeError for anything but a
        ShelfEnvState; laxray.Error naming the argument that differs (nothing changes)."""
        if not isinstance(state, ShelfEnvState):
            raise TypeError(f"ShelfEnv.restore_state_privileged: state must be a ShelfEnvState "
                            f"(from save_state_privileged()), not {type(state).__name__}")
        _same_configuration("ShelfEnv", self._configuration(), state.settings)
        self._env.restore_state_privileged(state.core)
        # copies again: the saved state stays as it was, for the next restore
        self._np_random = copy.deepcopy(state.np_random)
        self._np_random_seed = state.np_random_seed
        self._observation = state.observation
        self._candidates = ([] if state.observation is None
                            else _core.candidate_pushes(state.observation))
        self._pick_places = ([] if state.observation is None
                             else self._settings.pick_places(state.observation))
        self._scene_seed, self._scene_occluders = state.scene_seed, state.scene_occluders
        self._pushes, self._ended = state.pushes, state.ended

    def _configuration(self):
        # what a restored state must match: the constructor's arguments but render_mode
        return (("occluders", self._occluders),) + tuple(
            (f.name, getattr(self._settings, f.name)) for f in dataclasses.fields(_Settings))

    def _push_of(self, action):
        # the PushAction or PickPlaceAction to execute, None for an index with no candidate
        if isinstance(action, _ACTION_TYPES):
            return action
        index = _index(action, self.action_space.n)
        return _candidate(index, self.pick_place_start, self._candidates, self._pick_places)

    def _look(self):
        self._observation = self._env.observe()
        self._candidates = _core.candidate_pushes(self._observation)
        self._pick_places = _bounded(self._settings.pick_places(self._observation),
                                     self._pick_place_slots)

    def _obs(self):
        o = self._observation
        return {"depth": o.depth, "labels": o.labels, "target_mask": o.target_mask}

    def _info(self):
        info = {
            "visible_fraction": self._env.visible_fraction,
            "scene_seed": self._scene_seed,
            "occluders": self._scene_occluders,
            "observation": self._observation,
            "action_mask": _action_mask(self._candidates, self.action_space.n,
                                        self._pick_places, self.pick_place_start),
            "candidates": list(self._candidates),
            "pushes": self._pushes,
        }
        if self._settings.picks:
            info["pick_places"] = list(self._pick_places)
        return info


def _batched_spaces(single_observation, single_action, n):
    # gymnasium's batched spaces (a Dict of (n, H, W) Boxes, MultiDiscrete(n x A)); without
    # gymnasium the plain spaces of the same shapes (an int Box of n indices)
    if _gymnasium is not None:
        batch = _gymnasium.vector.utils.batch_space
        return batch(single_observation, n), batch(single_action, n)
    observation = spaces.dict_space({
        key: spaces.box(np.broadcast_to(box.low, (n, *box.shape)),
                        np.broadcast_to(box.high, (n, *box.shape)), (n, *box.shape), box.dtype)
        for key, box in single_observation.spaces.items()})
    return observation, spaces.box(0, single_action.n - 1, (n,), np.int64)


class VectorShelfEnv(_Uncopyable, _gymnasium.vector.VectorEnv if _gymnasium else object):
    """`num_envs` shelves stepped in parallel through one `laxray.BatchEnv`: EnvPool's API
    (`env_id`), and, with gymnasium importable, a `gymnasium.vector.VectorEnv` (the vector entry
    point of "laxray/Shelf-v0": `gymnasium.make_vec(ENV_ID, num_envs,
    vectorization_mode="vector_entry_point")`).

    Spaces: `single_observation_space` and `single_action_space` are one env's (ShelfEnv's);
    `observation_space` and `action_space` are batched over the `num_envs` envs (images
    (num_envs, H, W); `MultiDiscrete([A] * num_envs)` without gymnasium an int Box of shape
    (num_envs,)), so `step(action_space.sample())` steps every env.

    Arguments as ShelfEnv's, and `threads` (the BatchEnv's; 0: the OpenMP default; results do
    not depend on it) and `seed` (the base seed of the scene seeds: episode k of env i plays
    the scene drawn from SeedSequence(seed, spawn_key=(i, k)), its occluder count from the
    list too). Rewards and episode ends as ShelfEnv's.

    `reset(env_id=None)` and `step(actions, env_id=None)` act on the envs in `env_id` (default
    all) and return their rows, in env_id's order: observation dict (images (n_sel, H, W),
    written into buffers the env owns: the whole buffers when env_id is all envs in order,
    overwritten by the next call; else copies of their rows), reward (float64), terminated,
    truncated (bool) and info: env_id (int32), observations (laxray.Observation per row),
    candidates, visible_fraction, scene_seed (uint64), occluders (int32), action_mask
    (n_sel x A uint8), elapsed_step (actions spent this episode); step also gives
    action_valid and the per-env step data of ShelfEnv's info["step"]: object (int32, the
    simulator object pushed), actual_distance (float64, the signed distance it moved, m) and
    carried (int32, the objects that moved), with visible_fraction (after the step) above; a
    row that pushed nothing (an index with no candidate, or an auto-reset) has object -1,
    actual_distance 0 and carried 0.

    With `actions="all"` (and `pick_place`, as ShelfEnv's), each env's action space and
    action_mask hold the pick-and-places' block too, info has pick_places (each row's
    candidate pick-and-places), and step's info outcome (int8: a pick-and-place's index in
    laxray.PICK_PLACE_OUTCOMES, -1 for a push or no action); actions may also be a list of
    laxray.PushAction and laxray.PickPlaceAction. The actions of one call run in one parallel
    BatchEnv.step, pushes and pick-and-places alike.

    Auto-reset as EnvPool, gymnasium's next-step mode (`metadata["autoreset_mode"]`): an env
    whose episode ended is reset on its next step (its action ignored), which returns its new
    first observation with reward 0, terminated and truncated False. Every info key has
    gymnasium's `_key` mask beside it (True for each row returned). Like ShelfEnv, it cannot be
    copied or pickled; `save_state_privileged()` / `restore_state_privileged(state)` save and
    restore every env (privileged).

    `reset` takes gymnasium's SyncVectorEnv forms (seed None, an int, a list of num_envs ints or
    None; options["reset_mask"]). `render_mode="rgb_array"`: `render()` returns every env's
    picture. `max_episode_steps` (make_vec passes a registered one) truncates an episode after
    that many steps too.
    """

    metadata = {"autoreset_mode": (_gymnasium.vector.AutoresetMode.NEXT_STEP if _gymnasium
                                   else "NextStep"),
                "render_modes": ["rgb_array"], "render_fps": 2}
    render_mode = None
    spec = None
    closed = False

    def __init__(self, num_envs, occluders=8, threads=0, max_actions=_core.DEFAULT_MAX_ACTIONS,
                 reveal=_core.DEFAULT_REVEAL, noise="",
                 scenario="", reward="visibility", seed=0, render_mode=None,
                 max_episode_steps=None, actions="pushes", pick_place=None):
        self.render_mode = _render_mode(render_mode, self.metadata["render_modes"])
        self.num_envs = n = _integer("num_envs", num_envs, 1)
        # each env's base seed (reset(seed=[...]) gives each its own)
        self._seeds = [_integer("seed", seed, 0)] * n
        # gymnasium's time limit (make_vec passes a registered one): None, or truncation after
        # that many steps, as well as after max_actions
        self._max_episode_steps = (None if max_episode_steps is None else
                                   _integer("max_episode_steps", max_episode_steps, 1))
        self._occluders = _occluder_counts(occluders)
        self._settings = _Settings(max_actions, reveal, noise, scenario, reward, actions,
                                   _pick_place_settings(pick_place))
        self._batch = _core.BatchEnv(n, _integer("threads", threads, 0), max_actions, reveal,
                                     noise)
        height, width = _camera_size(self._batch.env(0), self._occluders, self._settings)
        self.single_observation_space = _observation_space(height, width)
        # the pushes' block, then (actions="all") the pick-and-places' (ShelfEnv's)
        self.pick_place_start = 2 * max(self._occluders)
        self._pick_place_slots = _pick_place_slots(max(self._occluders), self._settings)
        self.single_action_space = spaces.discrete(self.pick_place_start +
                                                   self._pick_place_slots)
        self.observation_space, self.action_space = _batched_spaces(
            self.single_observation_space, self.single_action_space, n)
        # the images every call writes, EnvPool's preallocated output
        self._images = {"depth": np.zeros((n, height, width), np.float32),
                        "labels": np.zeros((n, height, width), np.uint8),
                        "target_mask": np.zeros((n, height, width), np.uint8)}
        self._observations = [None] * n
        self._candidates = [[] for _ in range(n)]
        self._pick_places = [[] for _ in range(n)]
        self._visible = np.zeros(n, np.float64)
        self._scene_seeds = np.zeros(n, np.uint64)
        self._scene_occluders = np.zeros(n, np.int32)
        self._episodes = np.zeros(n, np.int64)  # episodes begun per env (for the seeds)
        self._elapsed = np.zeros(n, np.int32)
        self._ended = np.zeros(n, bool)
        self._ready = np.zeros(n, bool)  # reset at least once
        # BatchEnv.step's outputs, filled in place
        self._object = np.zeros(n, np.int32)
        self._actual = np.zeros(n, np.float64)
        self._carried = np.zeros(n, np.int32)
        self._pick_outcome = np.full(n, -1, np.int8)
        self._stepped_visible = np.zeros(n, np.float64)
        self._done = np.zeros(n, np.uint8)

    def __len__(self):
        """The number of environments."""
        return self.num_envs

    @_claimed
    def reset(self, seed=None, env_id=None, options=None):
        """Start a new episode in the envs of `env_id` (default all); returns (observation,
        info) for them. `seed` (gymnasium's forms): None (the seed sequences go on), an int (a
        new base seed for every env; every env's episode count restarts), or a list of
        num_envs ints or None (env i's own base seed, its episode count restarted; None leaves
        env i's sequence as it is; an env not reset takes None). `options` may name their
        scenes: {"scene_seeds": (n_sel) ints, "occluders": (n_sel) ints}; what it leaves out
        is drawn from the seed sequence. gymnasium's {"reset_mask": (num_envs) bool array}
        resets the envs it marks instead of `env_id`, and returns every env's row, the info
        masks (`_key`) marking the reset ones."""
        # every argument checked before anything changes
        options = dict(_options(options))
        mask = self._reset_mask(options.pop("reset_mask"), env_id) if "reset_mask" in options \
            else None
        ids = np.flatnonzero(mask).astype(np.int32) if mask is not None else self._ids(env_id)
        named = self._named(options, len(ids))
        reseed = self._reseeding(seed, ids)
        for i, base in reseed.items():
            self._seeds[i] = base
            self._episodes[i] = 0
        seeds, occluders = self._draw(ids)
        self._restart(ids, named.get("scene_seeds", seeds), named.get("occluders", occluders))
        self._observe(ids)
        if mask is None:
            return self._obs(ids), self._info(ids)
        # gymnasium's partial reset: every env's row, the masks marking the reset ones
        every = np.arange(self.num_envs, dtype=np.int32)
        info = self._info(every)
        for key in list(info):
            if key.startswith("_"):
                info[key] = mask.copy()
        return self._obs(every), info

    def _reset_mask(self, mask, env_id):
        # gymnasium's options["reset_mask"]: a (num_envs) bool array with at least one True
        if env_id is not None:
            raise _core.Error("options reset_mask and env_id name the envs to reset both; "
                              "give one")
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
            raise TypeError(f"options reset_mask must be a NumPy bool array (got {mask!r})")
        if mask.shape != (self.num_envs,):
            raise _core.Error(f"options reset_mask must have shape ({self.num_envs},) "
                              f"(got {mask.shape})")
        if not mask.any():
            raise _core.Error("options reset_mask must mark at least one env")
        return mask.copy()

    def _reseeding(self, seed, ids):
        # {env: its new base seed} for the reset's `seed`: an int reseeds every env (the
        # episode counts of all restart), a list env by env
        if seed is None:
            return {}
        if isinstance(seed, np.ndarray) and seed.ndim != 1:
            raise TypeError(f"seed must be an int, None or a list of num_envs ints or None "
                            f"(got a {seed.ndim}-D array)")
        if not isinstance(seed, (list, tuple, np.ndarray)):
            return dict.fromkeys(range(self.num_envs), _integer("seed", seed, 0))
        if len(seed) != self.num_envs:
            raise _core.Error(f"seed: a list of seeds must have num_envs={self.num_envs} "
                              f"entries (got {len(seed)})")
        reset = set(int(i) for i in ids)
        out = {}
        for i, value in enumerate(seed):
            if value is None:
                continue
            out[i] = _integer(f"seed[{i}]", value, 0)
            if i not in reset:
                raise _core.Error(f"seed[{i}]: env {i} is not reset by this call (give None)")
        return out

    @_claimed
    def step(self, actions, env_id=None):
        """One action per env of `env_id` (default all), in its order: candidate indices (an
        int array) or a list of laxray.PushAction (and laxray.PickPlaceAction). The actions run
        in parallel in one BatchEnv.step; envs whose episode had ended are reset instead.
        Returns (observation, reward, terminated, truncated, info) for those envs (see the
        class)."""
        ids = self._ids(env_id)
        if not self._ready[ids].all():
            raise _core.Error("VectorShelfEnv.step: reset() these envs first")
        pushes, valid = self._pushes_of(ids, actions)
        restart = self._ended[ids]
        valid &= ~restart
        before = self._visible[ids]
        self._push(ids[valid], pushes)
        self._restart(ids[restart], *self._draw(ids[restart]))
        self._elapsed[ids[~restart]] += 1
        self._observe(ids[valid | restart])
        return self._outcome(ids, restart, valid, before)

    def _outcome(self, ids, restart, valid, before):
        # rewards and episode ends of the stepped envs; the restarted ones begin anew
        after = self._visible[ids]
        terminated = ~restart & (after >= self._settings.reveal)
        no_push_left = np.array([not (self._candidates[i] or self._pick_places[i]) for i in ids],
                                bool)
        limit = self._settings.max_actions
        if self._max_episode_steps is not None:
            limit = min(limit, self._max_episode_steps)
        truncated = ~restart & ~terminated & ((self._elapsed[ids] >= limit) | no_push_left)
        self._ended[ids] = terminated | truncated
        reward = np.where(restart, 0.0, self._settings.reward_of(before, after, terminated))
        info = self._info(ids)
        stepped = dict(object=self._object[ids], actual_distance=self._actual[ids],
                       carried=self._carried[ids], action_valid=valid)
        if self._settings.picks:
            stepped["outcome"] = np.where(valid, self._pick_outcome[ids], -1).astype(np.int8)
        info.update(_with_masks(stepped))
        return self._obs(ids), reward, terminated, truncated, info

    @_claimed
    def render(self):
        """With render_mode "rgb_array": a tuple of every env's shaded colour picture now,
        (height x width x 3) uint8 each (ShelfEnv.render's; laxray.Error before every env was
        reset); with render_mode None: None."""
        if self.render_mode is None:
            return None
        if not self._ready.all():
            raise _core.Error("VectorShelfEnv.render: reset() every env first")
        return tuple(self._batch.env(i).render_rgb() for i in range(self.num_envs))

    def close(self, **kwargs):
        """Nothing to release."""
        self.closed = True

    # what save_state_privileged copies besides the core envs: every per-env array
    _STATE_ARRAYS = ("_visible", "_scene_seeds", "_scene_occluders", "_episodes", "_elapsed",
                     "_ended", "_ready", "_object", "_actual", "_carried", "_stepped_visible",
                     "_done", "_pick_outcome")

    @_claimed
    def save_state_privileged(self):
        """Privileged (a planner's or a tool's, never a policy's): every env's whole state as a
        `VectorShelfEnvState` (each core env's `laxray.EnvSnapshot`, the seed sequences, the
        episodes, the image buffers). `restore_state_privileged(state)` goes back to it."""
        arrays = {name: getattr(self, name).copy() for name in self._STATE_ARRAYS}
        arrays.update({"image_" + k: v.copy() for k, v in self._images.items()})
        return VectorShelfEnvState(
            settings=self._configuration(),
            cores=tuple(self._batch.env(i).save_state_privileged() for i in range(self.num_envs)),
            seeds=tuple(self._seeds), observations=tuple(self._observations), arrays=arrays)

    @_claimed
    def restore_state_privileged(self, state):
        """Privileged: every env as it was when `state` (from `save_state_privileged()`, of
        this env or of another VectorShelfEnv of the same arguments but threads) was saved;
        then the same actions give the same observations, rewards and infos, bit for bit.
        TypeError for anything but a VectorShelfEnvState; laxray.Error naming the argument
        that differs (nothing changes)."""
        if not isinstance(state, VectorShelfEnvState):
            raise TypeError(f"VectorShelfEnv.restore_state_privileged: state must be a "
                            f"VectorShelfEnvState (from save_state_privileged()), not "
                            f"{type(state).__name__}")
        _same_configuration("VectorShelfEnv", self._configuration(), state.settings)
        for i, core in enumerate(state.cores):
            self._batch.env(i).restore_state_privileged(core)
        for name in self._STATE_ARRAYS:
            getattr(self, name)[:] = state.arrays[name]
        for key, image in self._images.items():
            image[:] = state.arrays["image_" + key]
        self._seeds = list(state.seeds)
        self._observations = list(state.observations)
        self._candidates = [[] if o is None else _core.candidate_pushes(o)
                            for o in self._observations]
        self._pick_places = [[] if o is None else self._settings.pick_places(o)
                             for o in self._observations]

    def _configuration(self):
        # what a restored state must match: the constructor's arguments but threads and
        # render_mode (results do not depend on them)
        return (("num_envs", self.num_envs), ("occluders", self._occluders)) + tuple(
            (f.name, getattr(self._settings, f.name)) for f in dataclasses.fields(_Settings)) + (
            ("max_episode_steps", self._max_episode_steps),)

    def _ids(self, env_id):
        if env_id is None:
            return np.arange(self.num_envs, dtype=np.int32)
        ids = np.asarray(env_id)
        if ids.ndim != 1 or (ids.size and not np.issubdtype(ids.dtype, np.integer)):
            raise TypeError(f"env_id must be a 1-D array of env indices (got {env_id!r})")
        ids = ids.astype(np.int32)
        if ids.size and (ids.min() < 0 or ids.max() >= self.num_envs):
            raise _core.Error(f"env_id must lie in [0, {self.num_envs}) (got {env_id!r})")
        if len(np.unique(ids)) != len(ids):
            raise _core.Error(f"env_id must not repeat an env (got {env_id!r})")
        return ids

    def _draw(self, ids):
        # the next episode's scene of each env, from (seed, env id, episode index)
        seeds = np.zeros(len(ids), np.uint64)
        occluders = np.zeros(len(ids), np.int32)
        for row, i in enumerate(ids):
            key = (int(i), int(self._episodes[i]))
            rng = np.random.default_rng(np.random.SeedSequence(self._seeds[i], spawn_key=key))
            occluders[row] = self._occluders[rng.integers(len(self._occluders))]
            seeds[row] = rng.integers(_SEED_RANGE)
        return seeds, occluders

    def _named(self, options, count):
        # the scene seeds and occluder counts `options` names, to use instead of the drawn ones
        bounds = {"scene_seeds": (0, 2**64 - 1, np.uint64),
                  "occluders": (1, max(self._occluders), np.int32)}
        unknown = set(options) - set(bounds)
        if unknown:
            raise _core.Error(f"options: unknown keys {sorted(unknown)} "
                              f"(known: scene_seeds, occluders)")
        return {key: self._option_array(options, key, count, *bounds[key]) for key in options}

    @staticmethod
    def _option_array(options, key, count, low, high, dtype):
        # element by element: NumPy would turn a list of seeds >= 2**63 and smaller ones to
        # float64
        given = options[key]
        if not (isinstance(given, (list, tuple)) or getattr(given, "ndim", 0) == 1) \
                or len(given) != count:
            raise _core.Error(f"options {key} must have one entry per env reset ({count})")
        return np.array([_integer(f"options {key}", v, low, high) for v in given], dtype=dtype)

    def _restart(self, ids, seeds, occluders):
        # the envs of `ids` in parallel, in one BatchEnv.reset (all or nothing); the others'
        # entries are ignored (but must be valid: 0)
        if len(ids):
            active = np.zeros(self.num_envs, np.uint8)
            active[ids] = 1
            all_seeds = np.zeros(self.num_envs, np.uint64)
            all_occluders = np.zeros(self.num_envs, np.int32)
            all_seeds[ids] = seeds
            all_occluders[ids] = occluders
            self._batch.reset(all_seeds, all_occluders, self._settings.scenario, active)
        self._scene_seeds[ids] = seeds
        self._scene_occluders[ids] = occluders
        self._episodes[ids] += 1
        self._elapsed[ids] = 0
        self._ended[ids] = False
        self._ready[ids] = True

    def _pushes_of(self, ids, actions):
        # the BatchEnv's action list (one per env) and which rows act at all
        pushes = [_core.PushAction()] * self.num_envs
        if isinstance(actions, (list, tuple)) and actions and all(
                isinstance(a, _ACTION_TYPES) for a in actions):
            self._check_count(actions, ids)
            for i, a in zip(ids, actions):
                pushes[i] = a
            return pushes, np.ones(len(ids), bool)
        indices = np.asarray(actions)
        if indices.ndim != 1 or (indices.size and not np.issubdtype(indices.dtype, np.integer)):
            raise TypeError("actions must be a 1-D int array of candidate indices or a list "
                            "of laxray.PushAction (or laxray.PickPlaceAction)")
        self._check_count(indices, ids)
        valid = np.zeros(len(ids), bool)
        for row, (i, a) in enumerate(zip(ids, indices)):
            index = _index(a, self.single_action_space.n)
            action = _candidate(index, self.pick_place_start, self._candidates[i],
                                self._pick_places[i])
            valid[row] = action is not None
            if valid[row]:
                pushes[i] = action
        return pushes, valid

    @staticmethod
    def _check_count(actions, ids):
        if len(actions) != len(ids):
            raise _core.Error(f"actions must have one entry per env ({len(ids)}), "
                              f"got {len(actions)}")

    def _push(self, ids, pushes):
        active = np.zeros(self.num_envs, np.uint8)
        active[ids] = 1
        # the envs not pushed report object -1, actual distance 0, carried 0 (outcome -1)
        self._batch.step(pushes, active, self._object, self._stepped_visible, self._done,
                         self._actual, self._carried, self._pick_outcome)

    def _observe(self, ids):
        # the envs' observations in parallel, copied into the buffers, with their candidates
        active = np.zeros(self.num_envs, np.uint8)
        active[ids] = 1
        observations = self._batch.observe(active)
        pick_places = self._settings.pick_places_of(observations, self._batch.threads)
        for i in ids:
            o = observations[i]
            self._observations[i] = o
            for key, image in (("depth", o.depth), ("labels", o.labels),
                               ("target_mask", o.target_mask)):
                self._images[key][i] = image
            self._candidates[i] = _core.candidate_pushes(o)
            self._pick_places[i] = _bounded(pick_places[i], self._pick_place_slots)
            self._visible[i] = self._batch.env(int(i)).visible_fraction

    def _all(self, ids):
        return len(ids) == self.num_envs and np.array_equal(ids, np.arange(self.num_envs))

    def _obs(self, ids):
        if self._all(ids):
            return dict(self._images)
        return {key: image[ids] for key, image in self._images.items()}

    def _info(self, ids):
        mask = np.zeros((len(ids), self.single_action_space.n), np.int8)
        for row, i in enumerate(ids):
            mask[row] = _action_mask(self._candidates[i], self.single_action_space.n,
                                     self._pick_places[i], self.pick_place_start)
        info = {
            "env_id": ids,
            "observations": [self._observations[i] for i in ids],
            "candidates": [list(self._candidates[i]) for i in ids],
            "visible_fraction": self._visible[ids],
            "scene_seed": self._scene_seeds[ids],
            "occluders": self._scene_occluders[ids],
            "action_mask": mask,
            "elapsed_step": self._elapsed[ids],
        }
        if self._settings.picks:
            info["pick_places"] = [list(self._pick_places[i]) for i in ids]
        return _with_masks(info)


def _with_masks(info):
    # gymnasium's vector info layout: beside each key, "_key", True for every row returned
    rows = len(info["env_id"]) if "env_id" in info else len(next(iter(info.values())))
    out = dict(info)
    for key in info:
        out["_" + key] = np.ones(rows, bool)
    return out


# gymnasium.make("laxray/Shelf-v0") and make_vec(..., vectorization_mode="vector_entry_point");
# importing laxray twice (or reloading) must not fail
if _gymnasium is not None and ENV_ID not in _gymnasium.registry:
    _gymnasium.register(id=ENV_ID, entry_point="laxray.envs:ShelfEnv",
                        vector_entry_point="laxray.envs:VectorShelfEnv")
