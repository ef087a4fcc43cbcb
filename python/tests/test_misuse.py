"""The package under misuse: each ordinary mistake is a clear exception naming the argument
(TypeError for a wrong type, laxray.Error, a ValueError, for a bad value), changes no state,
and never crashes. Also run under AddressSanitizer (scripts/test-sanitize)."""
import os
import pickle
import re
import subprocess
import sys
import threading

import numpy as np
import pytest

import laxray

SEED4 = laxray.scene_seed(0, 4, 0)


def fresh_env(seed=SEED4, occluders=4):
    env = laxray.Env()
    env.reset(seed, occluders)
    return env


def batch(n=4):
    b = laxray.BatchEnv(n, threads=2)
    b.reset(np.array([laxray.scene_seed(0, 4, k) for k in range(n)], np.uint64),
            np.full(n, 4, np.int32))
    return b


# --- crashes the issue found, now errors ---------------------------------------------------

def test_oracle_of_an_env_before_reset():
    with pytest.raises(laxray.Error, match="not been reset"):
        laxray.OraclePerception(laxray.Env())


def test_inactive_observations_are_none():
    b = batch()
    obs = b.observe(np.array([0, 1, 1, 1], np.uint8))
    assert obs[0] is None and all(o is not None for o in obs[1:])
    with pytest.raises(TypeError, match="candidate_pushes: observation"):
        laxray.candidate_pushes(obs[0])
    with pytest.raises(TypeError, match="Policy.decide: observation"):
        laxray.Policy("dar").decide(None)


@pytest.mark.parametrize("index", [4, 10, -1, 2**40])
def test_batch_env_index_is_checked(index):
    b = batch()
    with pytest.raises(laxray.Error, match="env index|BatchEnv.env: i"):
        b.env(index)
    with pytest.raises(TypeError, match="BatchEnv.env: i must be an integer"):
        b.env(1.0)


# --- silent wrong results, now errors ---------------------------------------------------

@pytest.mark.parametrize("label", [259, -1, 256])
def test_push_label_range(label):
    with pytest.raises(laxray.Error, match=r"PushAction.label must be in \[0, 255\]"):
        laxray.PushAction(label, 0.05)
    a = laxray.PushAction(3, 0.05)
    with pytest.raises(laxray.Error, match="PushAction.label"):
        a.label = label
    assert a.label == 3


def test_push_fields_are_checked():
    with pytest.raises(laxray.Error, match="PushAction.distance must be finite"):
        laxray.PushAction(3, float("nan"))
    with pytest.raises(laxray.Error, match="PushAction.side"):
        laxray.PushAction(3, 0.05, 2)
    with pytest.raises(TypeError, match="PushAction.label must be an integer"):
        laxray.PushAction("3", 0.05)
    with pytest.raises(TypeError, match="PushAction.distance must be a number"):
        laxray.PushAction(3, "0.05")


@pytest.mark.parametrize("seeds, err, match", [
    ([-5, 1, 2, 3], laxray.Error, r"seeds\[0\] must be in \[0, 2\*\*64\)"),
    (["7", "1", "2", "3"], TypeError, "seeds must hold integers"),
    ([1.99, 1, 2, 3], TypeError, "seeds must hold integers"),
    ([[1, 2], [3, 4]], laxray.Error, "seeds must be a 1-D array of 4"),
    ([1, 2, 3], laxray.Error, "seeds must be a 1-D array of 4"),
])
def test_batch_reset_seeds(seeds, err, match):
    b = batch()
    before = [b.env(i).visible_fraction for i in range(4)]
    with pytest.raises(err, match=match):
        b.reset(seeds, np.full(4, 4, np.int32))
    assert [b.env(i).visible_fraction for i in range(4)] == before


def test_batch_reset_occluders():
    b = laxray.BatchEnv(2)
    with pytest.raises(laxray.Error, match=r"occluders\[1\] must be in"):
        b.reset([1, 2], [4, 2**32 + 3])
    with pytest.raises(TypeError, match="occluders must hold integers"):
        b.reset([1, 2], [4.0, 2.0])
    assert not b.env(0).ready


def test_scalar_arguments():
    env = laxray.Env()
    with pytest.raises(laxray.Error, match=r"Env.reset: seed must be in \[0, 2\*\*64\)"):
        env.reset(-5, 6)
    with pytest.raises(TypeError, match="Env.reset: seed must be an integer, not float"):
        env.reset(1.5, 6)
    with pytest.raises(TypeError, match="Env.reset: occluders must be an integer"):
        env.reset(1, "6")
    with pytest.raises(laxray.Error, match="Env: max_actions"):
        laxray.Env(max_actions=-1)
    with pytest.raises(TypeError, match="Env: max_actions must be an integer"):
        laxray.Env(max_actions=1.5)
    with pytest.raises(laxray.Error, match="Env: reveal must be in"):
        laxray.Env(reveal=2.0)
    with pytest.raises(laxray.Error, match="BatchEnv: threads"):
        laxray.BatchEnv(2, threads=-1)
    with pytest.raises(laxray.Error, match="BatchEnv: n"):
        laxray.BatchEnv(0)
    with pytest.raises(laxray.Error, match="scene_seed: scene"):
        laxray.scene_seed(0, 4, -1)


def test_corrupt_pickled_observation():
    # a corrupt pickle state is one laxray.Error naming the type, whatever field is wrong
    state = list(fresh_env().observe().__getstate__())
    for index, value in ((0, "{"), (3, "x"), (4, b"xx"), (7, -1)):
        bad = list(state)
        bad[index] = value
        with pytest.raises(laxray.Error, match="Observation: "):
            laxray.Observation.__new__(laxray.Observation).__setstate__(tuple(bad))
    with pytest.raises(laxray.Error, match="not a pickled laxray.Observation"):
        laxray.Observation.__new__(laxray.Observation).__setstate__((1, 2))


def test_numpy_scalars():
    # NumPy scalars are taken where their Python counterparts are: integers as ints, float32
    # and float64 as numbers; np.bool_, like bool, is never a number, label or count
    env = laxray.Env(max_actions=np.int32(5), reveal=np.float32(0.5))
    env.reset(np.uint64(laxray.scene_seed(0, 4, 0)), np.int64(4))
    push = laxray.PushAction(np.uint8(1), np.float32(0.25), np.int8(-1))
    assert push.label == 1 and push.distance == pytest.approx(0.25) and push.side == -1
    for make, name in ((lambda: laxray.PushAction(np.bool_(True), 0.1), "PushAction.label"),
                       (lambda: laxray.PushAction(1, np.bool_(True)), "PushAction.distance"),
                       (lambda: laxray.Env(max_actions=np.bool_(True)), "Env: max_actions"),
                       (lambda: laxray.Env(reveal=np.bool_(True)), "Env: reveal"),
                       (lambda: env.reset(np.bool_(True), 4), "Env.reset: seed")):
        with pytest.raises(TypeError, match=name + ".* not bool_"):
            make()


def test_bench_arguments():
    with pytest.raises(laxray.Error, match=r"bench: seed must be in \[0, 2\*\*64\)"):
        laxray.bench(policies=["dar"], seed=-1, scenes=1, occluders=[2])
    with pytest.raises(TypeError, match="bench: policies must be a list"):
        laxray.bench(policies="dar", scenes=1, occluders=[2])
    with pytest.raises(laxray.Error, match="bench: threads must be in"):
        laxray.bench(policies=["dar"], threads=-1, scenes=1, occluders=[2])
    with pytest.raises(TypeError, match="bench: occluders must be a list"):
        laxray.bench(policies=["dar"], occluders="2", scenes=1)
    # the list rows' ranges, in the tables' one form
    with pytest.raises(laxray.Error, match=r"bench: occluders must be a list of integers in "
                                           r"\[0, 200\] \(got \[2, 300\]\)"):
        laxray.bench(policies=["dar"], occluders=[2, 300], scenes=1)
    with pytest.raises(laxray.Error, match=r"bench: horizons must be a list of integers in "
                                           r"\[1, 10\] \(got \[0\]\)"):
        laxray.bench(policies=["dar"], occluders=[2], horizons=[0], scenes=1)
    with pytest.raises(TypeError, match=r"bench: occluders\[1\] must be an integer"):
        laxray.bench(policies=["dar"], occluders=[2, 4.5], scenes=1)
    with pytest.raises(TypeError, match="bench: scenes must be an integer"):
        laxray.bench(policies=["dar"], occluders=[2], scenes=1.5)
    with pytest.raises(laxray.Error, match="unknown argument"):
        laxray.bench(policies=["dar"], scene=3)


def test_policy_options_are_checked_like_the_scenario_files():
    # every built-in policy's options are keywords, through the same tables as the scenario
    # files (docs/options.md): a wrong key or value names itself
    assert laxray.Policy("belief", samples=4, hidden_max=0, vote=True).name == "belief"
    assert laxray.Policy("der2", entropy="normalised", blade_margin=True).name == "der2"
    assert laxray.Policy("unveil", horizon=2, visible=np.float32(0.8)).name == "unveil"
    with pytest.raises(laxray.Error, match=r'unknown option "samples" of policy dar'):
        laxray.Policy("dar", samples=4)
    with pytest.raises(laxray.Error, match=r"samples must be an integer in \[1, 256\] \(got 0\)"):
        laxray.Policy("belief", samples=0)
    with pytest.raises(laxray.Error, match=r'entropy must be one of "paper", "normalised"'):
        laxray.Policy("der1", entropy="shannon")
    with pytest.raises(TypeError, match="vote must be True or False"):
        laxray.Policy("belief", vote=1)
    with pytest.raises(TypeError, match="samples must be an integer"):
        laxray.Policy("belief", samples=np.bool_(True))
    with pytest.raises(laxray.Error, match="optimal.*bench"):
        laxray.Policy("optimal")


def test_bench_option_sections():
    one = dict(policies=["belief"], occluders=[2], scenes=1, threads=1)
    a = laxray.bench(**one, belief={"samples": 2, "hidden_max": 0})
    assert a["config"]["belief"]["samples"] == 2 and a["config"]["belief"]["hidden_max"] == 0
    with pytest.raises(laxray.Error, match=r'bench: belief: unknown belief key "sample"'):
        laxray.bench(**one, belief={"sample": 2})
    with pytest.raises(laxray.Error, match=r"bench: oracle.nx must be an integer in \[1, 200\]"):
        laxray.bench(**one, oracle={"nx": 500})
    with pytest.raises(TypeError, match="bench: unveil must be a dict"):
        laxray.bench(**one, unveil=3)
    # every section of the bench is a keyword: history and perception_error too
    b = laxray.bench(policies=["dar"], occluders=[2], scenes=1, threads=1,
                     history={"renormalise": True},
                     perception_error={"kind": "missed", "strength": 0.3})
    assert b["config"]["history"]["renormalise"] is True
    assert b["config"]["perception_error"]["kind"] == "missed"
    assert 0 < b["rollouts"][0]["perception_iou"] <= 1
    with pytest.raises(laxray.Error, match=r"perception_error.strength must be in \[0, 1\]"):
        laxray.bench(policies=["dar"], occluders=[2], scenes=1,
                     perception_error={"kind": "missed", "strength": 3})
    with pytest.raises(laxray.Error, match=r"Policy dar: slot_width must be a number in \[1, 4\]"):
        laxray.Policy("dar", slot_width=9)


def test_policy_registry_lists_every_built_in():
    names = laxray.policies()
    for p in ["scan", "gupta", "mdar", "dar", "der1", "unveil", "belief", "optimal"]:
        assert p in names
    info = {p["name"]: p for p in laxray.policy_info()}
    assert info["belief"]["sections"] == ["candidates", "history", "belief"]
    assert info["optimal"]["bench_only"] and not info["dar"]["bench_only"]


def test_batch_step_is_all_or_nothing():
    b = batch()
    obs = b.observe()
    pushes = [laxray.candidate_pushes(o)[0] for o in obs]
    # (a NaN distance cannot be made in Python any more; test_env.cpp steps one from C++)
    hidden = next(k for k in range(1, 256) if not (obs[0].labels == k).any())
    bad = laxray.PushAction(hidden, 0.05)
    with pytest.raises(laxray.Error, match=f"env 0: env: push.label {hidden} is not shown"):
        b.step([bad] + pushes[1:])
    assert [b.env(i).steps for i in range(4)] == [0, 0, 0, 0]
    with pytest.raises(TypeError, match="BatchEnv.step: active must hold integers"):
        b.step(pushes, [0.5] * 4)
    with pytest.raises(laxray.Error, match=r"BatchEnv.step: active\[0\] must be in \[0, 1\]"):
        b.step(pushes, [2, 1, 1, 1])
    with pytest.raises(TypeError, match=r"pushes\[1\] must be a laxray.PushAction"):
        b.step([pushes[0], None, pushes[2], pushes[3]])
    with pytest.raises(TypeError, match="visible_fraction must have dtype float64"):
        b.step(pushes, visible_fraction=np.zeros(4, np.float32))
    assert [b.env(i).steps for i in range(4)] == [0, 0, 0, 0]
    # a valid step still works, with None where inactive
    b.step([pushes[0], None, None, None], [1, 0, 0, 0])
    assert [b.env(i).steps for i in range(4)] == [1, 0, 0, 0]


def test_env_step_refuses_what_was_not_seen():
    env = fresh_env(0, 8)
    obs = env.observe()
    shown = set(np.unique(obs.labels)) - {0}
    hidden = next(k for k in range(1, 10) if k not in shown)
    with pytest.raises(laxray.Error, match=f"push.label {hidden} is not shown"):
        env.step(laxray.PushAction(hidden, 0.03))
    for label in (0, 1) if 1 not in shown else (0,):
        with pytest.raises(laxray.Error, match=f"push.label {label}"):
            env.step(laxray.PushAction(label, 0.03))
    with pytest.raises(TypeError, match="Env.step: push must be a laxray.PushAction"):
        env.step((3, 0.03))
    assert env.steps == 0 and env.state()["x"] == fresh_env(0, 8).state()["x"]
    push = laxray.candidate_pushes(obs)[0]
    env.step(push)
    # the next push needs a new look
    with pytest.raises(laxray.Error, match="without an observe"):
        env.step(push)
    assert env.steps == 1


def test_policy_across_episodes_needs_reset():
    env = fresh_env()
    policy = laxray.Policy("dar")
    obs = env.observe()
    first = policy.decide(obs)
    with pytest.raises(laxray.Error, match="already decided at step 0"):
        policy.decide(obs)
    env.reset(laxray.scene_seed(0, 4, 1), 4)
    with pytest.raises(laxray.Error, match="new episode; call reset"):
        policy.decide(env.observe())
    policy.reset()
    env.reset(SEED4, 4)
    assert policy.decide(env.observe())["action"] == first["action"]


def test_decide_batch_refuses_a_shared_policy():
    b = batch(8)
    p = laxray.Policy("dar")
    with pytest.raises(laxray.Error, match=r"policies\[1\] appears twice"):
        laxray.decide_batch([p] * 8, b.observe())
    # nothing was decided: the policy is still fresh
    fresh = laxray.Policy("dar").decide(b.env(0).observe())
    assert p.decide(b.env(0).observe())["action"] == fresh["action"]
    with pytest.raises(laxray.Error, match="one observation per policy"):
        laxray.decide_batch([laxray.Policy("dar")], [])
    shared = laxray.OraclePerception()
    first = laxray.Policy("dar", shared)
    with pytest.raises(laxray.Error, match="already serves another policy"):
        laxray.Policy("mdar", shared)
    # once that policy is gone, the perception may serve another
    del first
    assert laxray.Policy("mdar", shared).name == "mdar"


def in_threads(count, repeats, call):
    """call() from `count` threads at once, `repeats` times each: its results, or the
    laxray.Error messages of the calls refused."""
    outcomes, start = [], threading.Barrier(count)

    def run():
        start.wait()
        for _ in range(repeats):
            try:
                outcomes.append(call())
            except laxray.Error as e:
                outcomes.append(str(e))

    threads = [threading.Thread(target=run) for _ in range(count)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return outcomes


def test_one_policy_from_two_threads():
    obs = fresh_env().observe()
    policy = laxray.Policy("der1")
    outcomes = in_threads(2, 1, lambda: policy.decide(obs)["action"])
    actions = [o for o in outcomes if isinstance(o, laxray.PushAction)]
    errors = [o for o in outcomes if isinstance(o, str)]
    # one decision, the other refused (busy, or that step is decided): never two racing
    assert len(actions) == 1 and len(errors) == 1
    assert re.search("in use by another thread|already decided", errors[0])
    assert actions[0] == laxray.Policy("der1").decide(obs)["action"]


def test_one_env_from_two_threads():
    env = fresh_env()
    want = env.observe().depth.copy()
    for s in in_threads(4, 5, lambda: env.observe().depth.copy()):
        assert (isinstance(s, str) and "in use by another thread" in s) or np.array_equal(s, want)


def test_one_shelf_env_from_two_threads():
    # a ShelfEnv step is several core calls: a second thread is refused at once, never
    # interleaved (each step that ran saw its own episode's scene); likewise VectorShelfEnv
    env = laxray.ShelfEnv(occluders=4, max_actions=50)
    env.reset(options={"scene_seed": SEED4, "occluders": 4})

    def step():
        _, _, terminated, truncated, info = env.step(0)
        if terminated or truncated:
            env.reset(options={"scene_seed": SEED4, "occluders": 4})
        return info["scene_seed"]
    outcomes = in_threads(4, 20, step)
    # (another thread may find the episode ended before its stepper reset it)
    assert all((isinstance(o, str) and ("this ShelfEnv is in use by another thread" in o
                                        or "the episode has ended" in o))
               or o == SEED4 for o in outcomes)
    assert SEED4 in outcomes
    vector = laxray.VectorShelfEnv(2, occluders=4)
    vector.reset()
    outcomes = in_threads(4, 5, lambda: vector.step(np.zeros(2, np.int64))[1].shape)
    assert all((isinstance(o, str) and "in use by another thread" in o) or o == (2,)
               for o in outcomes)


FORK_AFTER_THREADS = """
import os, numpy as np, laxray
def batch(threads):
    b = laxray.BatchEnv(2, threads=threads)
    b.reset(np.array([laxray.scene_seed(0, 4, 0), laxray.scene_seed(0, 4, 1)], np.uint64),
            np.array([4, 4], np.int32))
    return b.observe()
batch(2)  # the parent runs OpenMP threads
pid = os.fork()
if pid == 0:
    code = 0
    for call in (lambda: batch(2), lambda: laxray.bench(policies=["dar"], scenes=1, threads=2)):
        try:
            call()
            code = 3
        except laxray.Error as e:
            code = code or (0 if "forked after its parent ran threads" in str(e) else 4)
    batch(1)  # one thread is always allowed
    os._exit(code)
_, status = os.waitpid(pid, 0)
print("child", os.waitstatus_to_exitcode(status))
"""


def test_fork_after_threads_raises_at_once():
    # GNU libgomp hangs in a forked child's first parallel region once the parent ran one: the
    # child's threaded calls raise, naming the reason and the way out; one thread still runs
    p = subprocess.run([sys.executable, "-c", FORK_AFTER_THREADS], capture_output=True,
                       text=True, timeout=120, env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    assert p.returncode == 0 and p.stdout.strip() == "child 0", p.stdout + p.stderr


# --- the package ---------------------------------------------------------------------------

def test_push_action_equality_and_pickle():
    a = laxray.candidate_pushes(fresh_env().observe())[0]
    b = pickle.loads(pickle.dumps(a))
    assert a == b and not (a != b) and a.q_shelf == b.q_shelf
    b.distance = b.distance + 0.01
    assert a != b and a != "x"
    assert "PushAction(label=" in repr(a)
    with pytest.raises(TypeError):
        pickle.dumps(laxray.Env())


def test_version_and_docstrings():
    text = open(os.path.join(os.environ["LAXRAY_SOURCE_DIR"], "CMakeLists.txt")).read()
    assert laxray.__version__ == re.search(r"project\(laxray VERSION ([0-9.]+)", text).group(1)
    def documented(member, name):
        lines = (getattr(member, "__doc__", None) or "").strip().splitlines()
        # pybind11 puts the signature first: documentation is what follows it
        while lines and (lines[0].startswith(name + "(") or not lines[0].strip()):
            lines = lines[1:]
        return bool(lines)

    missing = []
    for name in laxray.__all__:
        obj = getattr(laxray, name)
        if isinstance(obj, (str, type(laxray))):
            continue
        if not documented(obj, name):
            missing.append(name)
        if isinstance(obj, type):
            for attr, member in vars(obj).items():
                if attr.startswith("_") or not callable(member) and not isinstance(member, property):
                    continue
                if not documented(member, attr):
                    missing.append(f"{name}.{attr}")
    assert missing == []


def package_env():
    # the package's folder for a child interpreter started elsewhere
    return dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(laxray.__file__)))


def test_without_numpy_the_import_says_so():
    code = "import sys; sys.modules['numpy'] = None\ntry:\n import laxray\nexcept ImportError as e:\n print(e)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=package_env())
    assert "laxray needs NumPy" in out.stdout, out.stderr


def test_bundled_model_from_any_folder(tmp_path):
    code = "import laxray; print(laxray.FcnPerception().name)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=tmp_path, check=True, env=package_env())
    assert out.stdout.strip() == "fcn"
    with pytest.raises(laxray.Error, match="nope"):
        laxray.FcnPerception(str(tmp_path / "nope.onnx"))


def test_snapshot_misuse():
    # a snapshot is a copy: it outlives its env, restores into another of the same configuration
    # (under ASan too), and a wrong object or configuration is refused by name, changing nothing
    env = laxray.Env()
    env.reset(3, 4)
    env.observe()
    saved = env.save_state_privileged()
    expected = env.observe()
    del env
    other = laxray.Env()
    other.restore_state_privileged(saved)
    assert other.observe() == expected
    with pytest.raises(TypeError, match="snapshot must be a laxray.EnvSnapshot"):
        other.restore_state_privileged(expected)
    with pytest.raises(laxray.Error, match="another configuration .max_actions differs"):
        laxray.Env(max_actions=3).restore_state_privileged(saved)
    batch = laxray.BatchEnv(2, threads=1)
    batch.env(1).restore_state_privileged(saved)
    assert batch.observe(np.array([0, 1], np.uint8))[1] == expected
    with pytest.raises(TypeError):
        pickle.dumps(saved)
