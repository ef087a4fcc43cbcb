// Belief's particles (belief.hpp, `belief.particles`): the last decision's samples moved by the
// push chosen on them, checked against the next observation, and kept in the policy's state.
#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/policies/belief.hpp"

namespace laxray {

void move_particles(std::vector<BeliefSample>& particles, const Observation& obs,
                    const PushAction& push) {
  const Box2 inside{-0.5 * obs.shelf.width, 0.0, 0.5 * obs.shelf.width, obs.shelf.depth};
  std::vector<BeliefSample> kept;
  for (BeliefSample& p : particles) {
    const int object = p.object_of_label(push.label);
    if (object < 0) continue;
    // the planner's first push on a sample (belief.cpp), on the particle itself
    std::vector<double> x(p.object_count(), 0.0), z(p.object_count(), 0.0);
    const ChainPolygons cp{&p.world, p.offset.data(), p.count.data(),
                           static_cast<int>(p.object_count())};
    const ChainPush moved =
        push_chain(cp, inside, p.target, false, object, {push.distance > 0 ? 1.0 : -1.0, 0.0},
                   std::abs(push.distance), x.data(), z.data());
    if (std::find(moved.carried.begin(), moved.carried.end(), p.target) != moved.carried.end())
      p.pose = -1;
    kept.push_back(std::move(p));
  }
  particles = std::move(kept);
}

namespace {

// the image columns in which the prism, rendered alone, lies in front of the observed depth less
// `tolerance` on a pixel whose label is not `label` (every label, for kNoObject); counting stops
// past `limit`
int columns_in_front(const Observation& obs, PolygonView fp, double height, double tolerance,
                     uint8_t label, int limit) {
  const PinholeCamera cam(obs.camera);
  const Prism prism = make_prism(fp, height);
  const PixelRect r = prism_screen_rect(cam, fp, height);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  const int W = obs.width();
  int columns = 0;
  for (int u = r.u0; u < r.u1; ++u)
    for (int v = r.v0; v < r.v1; ++v) {
      const size_t p = static_cast<size_t>(v) * W + u;
      const float seen = obs.depth[p];
      if (!(seen > 0) || (label != kNoObject && obs.labels[p] == label)) continue;
      double d[3];
      cam.ray_direction(u, v, d);
      const double t = ray_prism_entry(prism, o, d);
      if (!(t < static_cast<double>(seen) - tolerance)) continue;
      if (++columns > limit) return columns;
      break;  // the next column
    }
  return columns;
}

}  // namespace

bool particle_agrees(const Observation& obs, const BeliefSample& p,
                     const std::vector<double>& pose_weights, double tolerance) {
  // the target: at a pose the oracle still finds consistent
  if (p.pose < 0 || static_cast<size_t>(p.pose) >= pose_weights.size() ||
      !(pose_weights[static_cast<size_t>(p.pose)] > 0))
    return false;
  for (size_t i = 0; i < p.object_count(); ++i) {
    if (static_cast<int>(i) == p.target) continue;
    const PolygonView fp = p.polygon(i);
    if (p.label[i] == kNoObject) {
      if (!prism_hidden(obs, fp, p.height[i], tolerance)) return false;
    } else if (columns_in_front(obs, fp, p.height[i], tolerance, p.label[i], kParticleEdgeColumns) >
               kParticleEdgeColumns) {
      return false;
    }
  }
  return true;
}

// Layout of the numbers: the particle count, then per particle its object count, target, pose
// and hidden count, then per object its label, height and vertex count followed by the vertices'
// x and z. Doubles round-trip through the state file (io/policy_state.hpp), so a restored
// particle is the same bit for bit.
std::vector<double> particles_to_numbers(const std::vector<BeliefSample>& particles) {
  std::vector<double> out{static_cast<double>(particles.size())};
  for (const BeliefSample& p : particles) {
    out.insert(out.end(), {static_cast<double>(p.object_count()), static_cast<double>(p.target),
                           static_cast<double>(p.pose), static_cast<double>(p.hidden)});
    for (size_t i = 0; i < p.object_count(); ++i) {
      out.insert(out.end(),
                 {static_cast<double>(p.label[i]), p.height[i], static_cast<double>(p.count[i])});
      const PolygonView fp = p.polygon(i);
      for (size_t k = 0; k < fp.n; ++k) out.insert(out.end(), {fp.v[k].x, fp.v[k].z});
    }
  }
  return out;
}

std::vector<BeliefSample> particles_from_numbers(const std::vector<double>& v,
                                                 const std::string& source) {
  size_t at = 0;
  // the next number, an integer in [lo, hi] where asked
  auto next = [&](const char* what) {
    if (at >= v.size())
      throw Error(source + ": belief_particles ends early (expected " + what + " at [" +
                  std::to_string(at) + "])");
    const double x = v[at++];
    if (!std::isfinite(x))
      throw Error(source + ": belief_particles[" + std::to_string(at - 1) + "] (" + what +
                  ") must be finite");
    return x;
  };
  auto integer = [&](const char* what, double lo, double hi) {
    const double x = next(what);
    if (x != std::floor(x) || x < lo || x > hi)
      throw Error(source + ": belief_particles[" + std::to_string(at - 1) + "] (" + what +
                  ") must be an integer in [" + std::to_string(static_cast<long>(lo)) + ", " +
                  std::to_string(static_cast<long>(hi)) + "]");
    return static_cast<long>(x);
  };
  std::vector<BeliefSample> out(static_cast<size_t>(integer("particle count", 0, 256)));
  for (BeliefSample& p : out) {
    const long n = integer("object count", 1, 255);
    p.target = static_cast<int>(integer("target", 0, static_cast<double>(n - 1)));
    p.pose = static_cast<int>(integer("pose", -1, 1e9));
    p.hidden = static_cast<int>(integer("hidden count", 0, static_cast<double>(n)));
    for (long i = 0; i < n; ++i) {
      p.label.push_back(static_cast<uint8_t>(integer("label", 0, 255)));
      p.height.push_back(next("height"));
      const long count = integer("vertex count", 3, 1024);
      p.offset.push_back(static_cast<uint32_t>(p.world.size()));
      p.count.push_back(static_cast<uint32_t>(count));
      for (long k = 0; k < count; ++k) {
        const double x = next("x");
        p.world.push_back({x, next("z")});
      }
    }
  }
  if (at != v.size())
    throw Error(source + ": belief_particles has " + std::to_string(v.size() - at) +
                " numbers past its last particle");
  return out;
}

}  // namespace laxray
