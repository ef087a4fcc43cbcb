// The simulator alone (laxray::engine, no policy layer): reset a Table I-sized scene, then push
// the nearest shown occluder to the right until the target is revealed or the budget is spent.
//   env_loop [seed]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <laxray/engine/env.hpp>

int main(int argc, char** argv) {
  try {
    laxray::Env env;
    env.reset(argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 7, 4);
    while (!env.done()) {
      const laxray::Observation obs = env.observe();
      // the shown occluder nearest the camera: the smallest depth among labelled pixels
      int label = laxray::kNoObject;
      float nearest = 1e9f;
      for (size_t p = 0; p < obs.pixels(); ++p)
        if (obs.labels[p] != laxray::kNoObject && obs.depth[p] < nearest) {
          nearest = obs.depth[p];
          label = obs.labels[p];
        }
      if (label == laxray::kNoObject) break;
      laxray::PushAction push;
      push.label = static_cast<uint8_t>(label);
      push.distance = 0.05;
      const laxray::EnvStep step = env.step(push);
      std::printf("pushed object %d by %.3f m, visible %.3f\n", step.object, step.actual_distance,
                  step.visible_fraction);
    }
    std::printf("%s after %d pushes\n", env.revealed() ? "revealed" : "not revealed", env.steps());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "env_loop: error: %s\n", e.what());
    return 1;
  }
}
