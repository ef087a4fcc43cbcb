// Privileged save / restore (engine/env_snapshot.hpp): a restored env, the same one or another of
// the same configuration, gives the same observations and steps bit for bit, noise and camera
// jitter included; another configuration is refused by field and changes nothing.
#include <catch2/catch.hpp>
#include <cstring>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/env_snapshot.hpp"

using namespace laxray;

namespace {

// sensor noise with camera jitter: the noise streams and the jittered model must come back too
EnvConfig noisy_config() {
  EnvConfig c;
  c.noise.depth_sigma_base = 0.002;
  c.noise.dropout_probability = 0.01;
  c.noise.merge_probability = 0.1;
  c.noise.erode_pixels = 1;
  c.noise.camera_position_sigma = 0.01;
  return c;
}

// what one step loop saw and did: every image byte and every step field
struct Trace {
  std::vector<float> depth;
  std::vector<uint8_t> labels, mask;
  std::vector<double> numbers;
  std::vector<int> integers;
  bool operator==(const Trace& o) const {
    return depth.size() == o.depth.size() &&
           std::memcmp(depth.data(), o.depth.data(), depth.size() * sizeof(float)) == 0 &&
           labels == o.labels && mask == o.mask && numbers == o.numbers && integers == o.integers;
  }
};

// push the first labelled pixel's object, right and left in turn (from step `first`), until done
Trace run(Env& env, int steps, int first = 0) {
  Trace t;
  for (int k = first; k < first + steps && !env.done(); ++k) {
    const Observation obs = env.observe();
    t.depth.insert(t.depth.end(), obs.depth.begin(), obs.depth.end());
    t.labels.insert(t.labels.end(), obs.labels.begin(), obs.labels.end());
    t.mask.insert(t.mask.end(), obs.target_mask.begin(), obs.target_mask.end());
    t.integers.push_back(static_cast<int>(obs.episode & 0x7fffffff));
    PushAction push;
    for (uint8_t l : obs.labels)
      if (l != kNoObject) {
        push.label = l;
        break;
      }
    if (push.label == kNoObject) break;
    push.distance = k % 2 ? -0.06 : 0.06;
    const EnvStep s = env.step(push);
    t.numbers.insert(t.numbers.end(), {s.actual_distance, s.visible_fraction});
    t.integers.insert(t.integers.end(), {s.object, s.carried, static_cast<int>(s.stop)});
    t.integers.insert(t.integers.end(), s.chain.begin(), s.chain.end());
  }
  return t;
}

}  // namespace

TEST_CASE("a restored env replays bit for bit, here and in another env", "[env][snapshot]") {
  for (const EnvConfig& config : {EnvConfig{}, noisy_config()}) {
    Env env(config);
    env.reset(12345, 6);
    run(env, 2);
    const EnvSnapshot saved = save_env_snapshot(env);
    const Trace first = run(env, 8);
    REQUIRE(!first.numbers.empty());
    // twice from the one snapshot: a restore leaves it as it was
    for (int i = 0; i < 2; ++i) {
      restore_env_snapshot(env, saved);
      CHECK(env.steps() == 2);
      CHECK(run(env, 8) == first);
    }
    // into a fresh env of the same configuration, and after a reset to another scene
    Env other(config);
    restore_env_snapshot(other, saved);
    CHECK(run(other, 8) == first);
    other.reset(99, 4);
    restore_env_snapshot(other, saved);
    CHECK(run(other, 8) == first);
  }
}

TEST_CASE("saving changes nothing", "[env][snapshot]") {
  Env plain(noisy_config()), saving(noisy_config());
  plain.reset(7, 8);
  saving.reset(7, 8);
  Trace a = run(plain, 10), b;
  for (int k = 0; k < 10; ++k) {
    save_env_snapshot(saving);
    const Trace part = run(saving, 1, k);
    b.depth.insert(b.depth.end(), part.depth.begin(), part.depth.end());
    b.labels.insert(b.labels.end(), part.labels.begin(), part.labels.end());
    b.mask.insert(b.mask.end(), part.mask.begin(), part.mask.end());
    b.numbers.insert(b.numbers.end(), part.numbers.begin(), part.numbers.end());
    b.integers.insert(b.integers.end(), part.integers.begin(), part.integers.end());
  }
  CHECK(a == b);
}

TEST_CASE("a snapshot of another configuration is refused by field", "[env][snapshot]") {
  Env env;
  env.reset(5, 4);
  const EnvSnapshot saved = save_env_snapshot(env);
  EnvConfig reveal, noise = noisy_config(), budget;
  reveal.reveal = 0.5;
  budget.max_actions = 3;
  for (const auto& [config, field] :
       {std::pair{reveal, "reveal"}, std::pair{noise, "noise.depth_sigma_base"},
        std::pair{budget, "max_actions"}}) {
    Env other(config);
    CHECK(env_config_difference(config, EnvConfig{}) == field);
    CHECK_THROWS_WITH(restore_env_snapshot(other, saved), Catch::Contains(field));
    CHECK(!other.ready());  // nothing changed
  }
  CHECK(env_config_difference(EnvConfig{}, EnvConfig{}).empty());
}
