"""The Python module against the C++ engine: the CLI's JSON and trace hashes, zero-copy
observations, BatchEnv against Env, Python policies in the bench, the example."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import laxray

CLI = os.environ["LAXRAY_CLI"]
SOURCE = os.environ["LAXRAY_SOURCE_DIR"]


def before_timing(path):
    # the result file's bytes before "timing" (keys are sorted: timing is the last one)
    text = open(path).read()
    return text[: text.index('\n  "timing":')]


def test_bench_equals_the_cli(tmp_path):
    cli_out, py_out = tmp_path / "cli.json", tmp_path / "py.json"
    subprocess.run([CLI, "bench", "--policies", "scan,dar,der1", "--occluders", "2,4",
                    "--scenes", "3", "--threads", "2", "-q", "-o", str(cli_out)], check=True)
    result = laxray.bench(policies=["scan", "dar", "der1"], occluders=[2, 4], scenes=3,
                          threads=2, out=str(py_out))
    assert before_timing(cli_out) == before_timing(py_out)
    cli = json.loads(cli_out.read_text())
    assert [r["trace_hash"] for r in result["rollouts"]] == \
        [r["trace_hash"] for r in cli["rollouts"]]
    assert result["cells"] == cli["cells"]


def test_bench_reads_scenario_files():
    config = os.path.join(SOURCE, "scenarios", "ci_regression.json")
    baseline = json.load(open(os.path.join(SOURCE, "tests", "baselines", "ci_regression.json")))
    result = laxray.bench(policies=["dar"], config=config, scenes=2, threads=2)
    want = {(r["occluders"], r["scene"]): r["trace_hash"] for r in baseline["rollouts"]
            if r["policy"] == "dar"}
    for r in result["rollouts"]:
        assert r["trace_hash"] == want[(r["occluders"], r["scene"])]


def test_observation_arrays_are_views():
    env = laxray.Env()
    env.reset(laxray.scene_seed(0, 4, 0), 4)
    obs = env.observe()
    depth = obs.depth
    assert depth.shape == (obs.height, obs.width) and depth.dtype == np.float32
    assert not depth.flags.owndata and not depth.flags.writeable
    assert depth.base is obs
    # two reads share the C++ buffer
    assert np.shares_memory(obs.depth, depth)
    assert obs.labels.dtype == np.uint8 and obs.target_mask.shape == depth.shape
    assert depth.max() > 0


def env_loop(seed, occluders):
    env = laxray.Env()
    env.reset(seed, occluders)
    policy = laxray.Policy("dar")
    trace = []
    while not env.done:
        d = policy.decide(env.observe())
        if not d["has_action"]:
            break
        s = env.step(d["action"])
        trace.append((s["object"], s["visible_fraction"]))
    return trace


@pytest.mark.parametrize("threads", [1, 2])
def test_batch_env_equals_env(threads):
    occ = [4, 4, 6]
    seeds = [laxray.scene_seed(0, 4, 0), laxray.scene_seed(0, 4, 1), laxray.scene_seed(0, 6, 0)]
    batch = laxray.BatchEnv(3, threads=threads)
    batch.reset(np.array(seeds, dtype=np.uint64), np.array(occ, dtype=np.int32))
    policies = [laxray.Policy("dar") for _ in seeds]
    traces = [[] for _ in seeds]
    done = np.zeros(3, dtype=np.uint8)
    objects = np.zeros(3, dtype=np.int32)
    visible = np.zeros(3, dtype=np.float64)
    active = np.ones(3, dtype=np.uint8)
    while active.any():
        pushes, has = laxray.decide_batch(policies, batch.observe(active), active, threads)
        active &= has
        batch.step(pushes, active, objects, visible, done)
        for i in range(3):
            if active[i]:
                traces[i].append((int(objects[i]), float(visible[i])))
        active &= 1 - done
    for i in range(3):
        assert traces[i] == env_loop(seeds[i], occ[i])
    depth, labels, mask = batch.observe_arrays()
    assert depth.shape == (3, 256, 256) and labels.dtype == np.uint8


class Farthest:
    name = "farthest_py"

    def decide(self, observation, memory):
        pushes = laxray.candidate_pushes(observation)
        memory["calls"] = memory.get("calls", 0) + 1
        return max(pushes, key=lambda p: abs(p.distance)) if pushes else None


class Broken:
    name = "broken_py"

    def decide(self, observation, memory):
        raise RuntimeError("no idea")


def test_python_policy_beside_dar():
    result = laxray.bench(policies=["dar", Farthest()], occluders=[2, 4], scenes=2, threads=2)
    by = {}
    for r in result["rollouts"]:
        by.setdefault(r["policy"], []).append(r["scene_seed"])
    assert by["dar"] == by["farthest_py"]
    assert [a["policy"] for a in result["average"]] == ["dar", "farthest_py"]
    # the registration lasted for the run only
    assert "farthest_py" not in laxray.policies()
    with pytest.raises(laxray.Error, match="broken_py.*no idea"):
        laxray.bench(policies=[Broken()], occluders=[2], scenes=1)
    with pytest.raises(laxray.Error, match="unknown argument"):
        laxray.bench(policies=["dar"], scene=3)


def test_example_runs(tmp_path):
    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "my_policy.py"), "2",
                        str(out)], capture_output=True, text=True, check=True)
    assert "longest_push" in p.stdout and "dar" in p.stdout
    assert len(json.loads(out.read_text())["rollouts"]) == 16


def test_perceptions():
    env = laxray.Env()
    env.reset(laxray.scene_seed(0, 4, 0), 4)
    obs = env.observe()
    oracle = laxray.OraclePerception(env).predict(obs)
    fcn = laxray.FcnPerception(os.path.join(SOURCE, "models", "fcn.onnx")).predict(obs)
    for occ in (oracle, fcn):
        assert len(occ.p1d) == obs.width and abs(sum(occ.p1d) - 1) < 1e-6
    assert oracle.consistent_poses > 0
    d = laxray.Policy("der1", laxray.FcnPerception(
        os.path.join(SOURCE, "models", "fcn.onnx"))).decide(obs)
    assert d["has_action"] and isinstance(d["action"], laxray.PushAction)
    with pytest.raises(laxray.Error, match="unknown policy"):
        laxray.Policy("nope")


def test_envs_leave_the_callers_float_mode():
    # the renderer flushes subnormals while it traces, and only then: Python's arithmetic after
    # any env call keeps IEEE subnormals (math.ulp(0.0) is the smallest one, 5e-324)
    import math
    smallest = 5e-324
    assert math.ulp(0.0) == smallest
    env = laxray.Env()
    env.reset(laxray.scene_seed(0, 6, 0), 6)
    env.observe()
    assert math.ulp(0.0) == smallest and 1e-310 * 1.0 != 0.0
    batch = laxray.BatchEnv(2, threads=2)
    batch.reset(np.array([laxray.scene_seed(0, 4, 0), laxray.scene_seed(0, 4, 1)], dtype=np.uint64),
                np.array([4, 4], dtype=np.int32))
    batch.observe(np.ones(2, dtype=np.uint8))
    assert math.ulp(0.0) == smallest and np.finfo(np.float64).smallest_subnormal * 1.0 > 0.0


def test_compare_gate(tmp_path):
    # the same scenes twice (a dict and a file), then a planted regression
    protocol = dict(policies=["dar", "mdar"], occluders=[2, 6], scenes=40, threads=2)
    base_path = tmp_path / "base.json"
    base = laxray.bench(**protocol, out=str(base_path))
    again = laxray.bench(**protocol)
    report = laxray.compare(base_path, again)
    assert report["format"] == "laxray.compare/1" and report["regressed"] is False
    assert [p["policy"] for p in report["policies"]] == ["dar", "mdar"]
    assert all(p["b"] == 0 and p["c"] == 0 for p in report["policies"])
    # the report equals the command's JSON for the same files
    (tmp_path / "again.json").write_text(json.dumps(again))
    cli_json = tmp_path / "cli.json"
    subprocess.run([CLI, "compare", str(base_path), str(tmp_path / "again.json"), "-q",
                    "--json", str(cli_json)], check=True, capture_output=True)
    cli = json.loads(cli_json.read_text())
    via_paths = laxray.compare(str(base_path), str(tmp_path / "again.json"))
    assert via_paths == cli
    planted = laxray.bench(**protocol, perception_error={"kind": "spurious", "strength": 1.0})
    bad = laxray.compare(base, planted)
    assert bad["regressed"] is True and "dar" in bad["regressed_policies"]
    assert bad["baseline"]["source"] == "baseline" and bad["candidate"]["source"] == "candidate"
    assert laxray.compare_markdown(bad).startswith("## laxray compare: **regressed**")
    # a margin fails what is not significant on its own
    assert laxray.compare(base, again, margin=0.5)["regressed"] is True
    # bad input: one laxray.Error naming the file or key, a TypeError for a wrong type
    with pytest.raises(laxray.Error, match="same file"):
        laxray.compare(base_path, base_path)
    other = laxray.bench(**dict(protocol, scenes=41))
    with pytest.raises(laxray.Error, match="scenes 40 vs 41"):
        laxray.compare(base, other)
    with pytest.raises(laxray.Error, match="has no rollouts"):
        laxray.compare(base, dict(again, rollouts=[]))
    with pytest.raises(laxray.Error, match="alpha"):
        laxray.compare(base, again, alpha=2.0)
    with pytest.raises(laxray.Error, match="margin"):
        laxray.compare(base, again, margin=-1)
    with pytest.raises(TypeError, match="baseline"):
        laxray.compare(42, again)
    with pytest.raises(TypeError, match="alpha"):
        laxray.compare(base, again, alpha="0.05")
    # a report cut short is one laxray.Error, not the JSON library's exception
    with pytest.raises(laxray.Error, match="not a whole laxray.compare report"):
        laxray.compare_markdown({"format": "laxray.compare/1"})


def test_bench_generator_and_noise_sections():
    # the generator and the noise model are option sections like the others (a dict each;
    # noise may also name a file, as --noise)
    r = laxray.bench(["dar"], occluders=[2], scenes=1, threads=1,
                     generator={"max_attempts": 500}, noise={"depth_sigma_base": 0.001})
    assert r["config"]["generator"]["max_attempts"] == 500
    assert r["config"]["noise"]["depth_sigma_base"] == 0.001
    with pytest.raises(laxray.Error, match=r"bench: generator\.max_attempts must be an integer"):
        laxray.bench(["dar"], occluders=[2], scenes=1, generator={"max_attempts": 0})
    with pytest.raises(laxray.Error, match=r"bench: reveal must be a number in \(0, 1\]"):
        laxray.bench(["dar"], occluders=[2], scenes=1, reveal=2.0)
