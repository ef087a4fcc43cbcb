// The perceptions on one observation (laxray::io for the FCN's loader, no policy): P_t of a
// Table I-sized scene by the exact oracle, by the installed FCN and by the oracle under a
// controlled error (blur), each as its P(x) entropy and mass.
//   perceive [seed]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <laxray/engine/env.hpp>
#include <laxray/io/fcn_model_card.hpp>
#include <laxray/perception/fcn_perception.hpp>
#include <laxray/perception/perception.hpp>
#include <laxray/perception/perception_error.hpp>
#include <numeric>
#include <string>

namespace {

void report(const char* who, const laxray::Occupancy& occ) {
  const double mass = std::accumulate(occ.p1d.begin(), occ.p1d.end(), 0.0);
  std::printf("%s: entropy %.4f, mass %.4f, %d columns\n", who, occ.entropy, mass,
              static_cast<int>(occ.p1d.size()));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    laxray::Env env;
    env.reset(argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 7, 4);
    const laxray::Observation obs = env.observe();

    laxray::OraclePerception oracle;
    report("oracle", oracle.predict(obs));
    // the model and its card as installed (laxray_MODELS_DIR of find_package(laxray))
    laxray::FcnPerception fcn(laxray::load_fcn_model(std::string(LAXRAY_MODELS_DIR) + "/fcn.onnx"));
    report("fcn", fcn.predict(obs));
    laxray::PerceptionErrorOptions blur;
    blur.kind = laxray::PerceptionErrorOptions::Kind::kBlur;
    blur.strength = 4;
    laxray::PerceptionWithErrors blurred(oracle, blur, 1);
    report("oracle+blur", blurred.predict(obs));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "perceive: error: %s\n", e.what());
    return 1;
  }
}
