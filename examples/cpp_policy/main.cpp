// An outside policy on Table I: "nearest first" pushes the occluder nearest the camera, as far
// as it can go, and is benchmarked beside DAR on the same scenes with the same statistics.
//   table1_nearest_first [scenes per occluder count] [result.json]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <laxray/bench/bench_api.hpp>
#include <laxray/policies/policy.hpp>
#include <laxray/policies/search_memory.hpp>
#include <memory>
#include <string>

namespace {

class NearestFirst : public laxray::Policy {
 public:
  explicit NearestFirst(laxray::Perception& perception) : perception_(perception) {}
  std::string name() const override { return "nearest_first"; }

  // a new search: the memory of the last one goes
  void reset() override { memory_ = {}; }

  laxray::Decision decide(const laxray::Observation& obs) override {
    // the distribution is recorded (entropy, history) though the rule does not use it
    laxray::Decision d = laxray::perceive(perception_, obs, memory_, true);
    const laxray::CandidateSet set = laxray::policy_candidates(obs, memory_, {});
    d.candidates = static_cast<int>(set.pushes.size());
    double best_z = 0;
    for (const laxray::PushAction& a : set.pushes) {
      double z = 1e9;
      for (const laxray::ObjectEstimate& o : set.estimate.objects)
        if (o.label == a.label) z = o.z_front;
      // nearest object first; of its pushes, the longest
      const bool better = !d.has_action || z < best_z - 1e-9 ||
                          (std::abs(z - best_z) <= 1e-9 &&
                           std::abs(a.distance) > std::abs(d.action.distance) + 1e-12);
      if (better) {
        d.action = a;
        d.has_action = true;
        d.score = -z;
        best_z = z;
      }
    }
    laxray::remember_push(memory_, d, set.estimate);
    return d;
  }

 private:
  laxray::Perception& perception_;
  laxray::SearchMemory memory_;  // P'_{t-1} and the futile pushes of this search
};

}  // namespace

int main(int argc, char** argv) {
  try {
    // the policy is known by name from here on: to make_policy, run_bench, laxray.bench
    laxray::register_policy("nearest_first",
                            [](laxray::Perception& p, const laxray::PolicyOptions&) {
                              return std::make_unique<NearestFirst>(p);
                            });
    laxray::BenchConfig config;  // its defaults are Table I's protocol (docs/options.md)
    config.policies = {"dar", "nearest_first"};
    if (argc > 1) config.scenes = std::atoi(argv[1]);
    const std::string md = laxray::run_bench_to_files(config, 2, argc > 2 ? argv[2] : "");
    std::fputs(md.c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "table1_nearest_first: error: %s\n", e.what());
    return 1;
  }
}
