// Belief (our belief-space planner, belief.hpp) as a policy. Per decision: the possible target
// poses (the oracle's consistent poses intersected over the real observations; with the FCN,
// every grid pose weighted by P_t over its silhouette), the candidate pushes of the
// observation (belief_candidates below; futile pushes dropped, as Unveil does, whatever
// candidates.futile_memory says: a hidden object can block a push the samples did not foresee),
// `belief.samples` sampled shelves, and the push with the fewest expected pushes to reveal.
// Ties: the larger mean visible fraction after the push, then candidate order. When no shelf
// could be sampled (no pose leaves room for the seen objects), DAR's area reduction decides.
#include "laxray/policies/policy_belief.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <tuple>

#include "laxray/base/error.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/perception/pose_grid.hpp"
#include "laxray/policies/belief.hpp"
#include "laxray/policies/policy_common.hpp"
#include "laxray/policies/unveil.hpp"

namespace laxray {

const OptionTable<BeliefOptions>& belief_option_table() {
  using B = BeliefOptions;
  static const OptionTable<B> table = [] {
    OptionTable<B> t;
    t.integer("samples", &B::samples, closed(1, 256), "shelves sampled per decision")
        .integer("horizon", &B::horizon, closed(1, 4),
                 "pushes planned on each sample, the first included")
        .integer("hidden_max", &B::hidden_max, closed(0, 8),
                 "hidden occluders per sample, drawn from [0, hidden_max]")
        .integer("ray_stride", &B::ray_stride, closed(1, 8),
                 "the target's silhouette rays: every ray_stride-th pixel")
        .flag("half_steps", &B::half_steps, "follow-up pushes include half the way to contact")
        .flag("half_pushes", &B::half_pushes, "the first push may also be a candidate half as far")
        .flag("sampled_pushes", &B::sampled_pushes,
              "the first push may also be a blade push the samples agree on")
        .flag("vote", &B::vote, "choose by the share of samples a push is fastest on")
        .flag("occluded_sides", &B::occluded_sides,
              "samples continue a seen object behind a nearer one beside it (U(0, the hidden "
              "room), as much deeper)")
        .flag("particles", &B::particles,
              "carry the samples across pushes: moved by the push chosen, kept where they agree "
              "with the new observation, topped up with fresh ones")
        .choice("search", &B::search,
                {{"horizon", BeliefSearch::kHorizon}, {"exact", BeliefSearch::kExact}},
                "how a sample is planned on: `horizon` pushes deep with a heuristic beyond, or "
                "the shortest plan by an exact search (falls back to the horizon's when capped)")
        .choice("score", &B::score,
                {{"mean", BeliefScore::kMean}, {"reveal_chance", BeliefScore::kRevealChance}},
                "how a first push is scored over the samples: the mean pushes to reveal, or the "
                "share of samples it reveals on within the pushes left (exact_depth less those "
                "taken; ties: the mean)")
        .integer("exact_depth", &B::exact_depth, closed(1, 10),
                 "exact search: pushes searched per sample, the first included")
        .integer("max_states", &B::max_states, closed(1, 10000000),
                 "exact search: states kept per sample before it falls back to the horizon's")
        .seed("seed", &B::seed, "base seed of the sample draws")
        .real("depth_tolerance", &B::depth_tolerance, at_least(0), "m; the oracle's")
        .integer("placement_tries", &B::placement_tries, closed(1, 10000),
                 "positions tried per hidden occluder");
    return t;
  }();
  return table;
}

void validate_belief_options(const BeliefOptions& o, const std::string& source) {
  belief_option_table().validate(o, source);
  object_prior_table().validate(o.prior, source + ".prior");
}

namespace {

class BeliefPolicy : public MemoryPolicy {
 public:
  BeliefPolicy(Perception& perception, PolicyOptions options)
      : MemoryPolicy(perception, std::move(options)) {
    options_.candidates.futile_memory = true;
  }
  std::string name() const override { return "belief"; }

  Decision decide(const Observation& obs) override {
    Occupancy occ;
    Decision d = perceive(perception_, obs, memory_, true, &occ, options_.history);
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates, clip_depths);
    const std::shared_ptr<const SilhouetteCache> cache = poses_cache(obs);
    const std::vector<double> weights = pose_weights(obs, occ, *cache, memory_);
    const std::vector<BeliefSample> samples =
        options_.belief_samples ? options_.belief_samples->samples(obs)
        : options_.belief.particles
            ? carried_samples(obs, set.estimate, *cache, weights)
            : sample_shelves(obs, set.estimate, *cache, weights, options_.belief);
    const std::vector<PushAction> cands = belief_candidates(obs, set, memory_, samples);
    d.candidates = static_cast<int>(cands.size());
    if (cands.empty()) return d;
    int chosen = -1;
    double score = 0;
    if (!samples.empty()) {
      BeliefPlanner planner(obs, options_.belief, obs.blade_thickness,
                            options_.candidates.min_push_distance,
                            options_.candidates.blade_margin);
      // the pushes left: the observation does not say the run's budget, so exact_depth (the
      // paper's 10 by default) less the pushes this policy has taken since reset()
      const int budget = std::max(1, options_.belief.exact_depth - pushes_);
      const BeliefPlanner::Scores s = planner.score(samples, cands, budget);
      chosen = choose_first_push(s, options_.belief, budget);
      score = s.pushes[static_cast<size_t>(chosen)];
    } else {
      for (size_t k = 0; k < cands.size(); ++k) {
        const double r =
            area_reduction(*set.estimate.find(cands[k].label), cands[k], d.history_after);
        if (chosen < 0 || r > score + 1e-12) {
          chosen = static_cast<int>(k);
          score = r;
        }
      }
    }
    d.action = cands[static_cast<size_t>(chosen)];
    d.has_action = true;
    if (options_.belief.particles && !options_.belief_samples) {
      particles_ = samples;
      particle_push_ = d.action;
    }
    d.score = score;
    remember_push(memory_, d, set.estimate);
    ++pushes_;
    return d;
  }

 protected:
  // the pushes chosen since reset() (belief.score = reveal_chance's budget), saved only when
  // non-zero so that a state without the key is one before the first push
  // With `belief.particles`, also the last decision's samples and the push chosen on them
  // (`belief_particles`, `belief_particle_push`: label, side, distance), saved only when there
  // are particles, so that a state without them is one with none to carry.
  void reset_own() override {
    pushes_ = 0;
    particles_.clear();
  }
  std::vector<std::string> own_keys() const override {
    return {"belief_pushes", "belief_particles", "belief_particle_push"};
  }
  void save_own(PolicyState& s) const override {
    if (pushes_ > 0) s["belief_pushes"] = {static_cast<double>(pushes_)};
    if (!particles_.empty()) {
      s["belief_particles"] = particles_to_numbers(particles_);
      s["belief_particle_push"] = {static_cast<double>(particle_push_.label),
                                   static_cast<double>(particle_push_.side),
                                   particle_push_.distance};
    }
  }
  void restore_own(const PolicyState& s, const std::string& source) override {
    pushes_ = s.count("belief_pushes") ? state_integer(s, "belief_pushes", 0, 1000000, source) : 0;
    particles_.clear();
    particle_push_ = PushAction{};
    if (s.count("belief_particles") != s.count("belief_particle_push"))
      throw Error(source + ": belief_particles and belief_particle_push come together");
    if (!s.count("belief_particles")) return;
    if (!options_.belief.particles)
      throw Error(source +
                  ": belief_particles: the state carries particles, but belief.particles "
                  "is off");
    std::vector<BeliefSample> particles = particles_from_numbers(s.at("belief_particles"), source);
    const std::vector<double>& push = s.at("belief_particle_push");
    if (push.size() != 3 || !(push[0] >= 1 && push[0] <= 255 && push[0] == std::floor(push[0])) ||
        !(push[1] == -1 || push[1] == 1) || !std::isfinite(push[2]))
      throw Error(source +
                  ": belief_particle_push must be [label 1..255, side -1 or 1, finite distance]");
    particle_push_.label = static_cast<uint8_t>(push[0]);
    particle_push_.side = static_cast<int>(push[1]);
    particle_push_.distance = push[2];
    particles_ = std::move(particles);
  }

 private:
  // The pushes the planner chooses from: the candidates of the depth-clipped estimates, then
  // those of the plain estimates (clipping can block a push the plain estimate allows, as the
  // optimum's actions, privileged/optimal.hpp), then with `belief.half_pushes` each of them half as
  // far (a push that stops short leaves room on both sides for later pushes), without repeats of a
  // (label, side, distance) and without futile pushes.
  std::vector<PushAction> belief_candidates(const Observation& obs, const CandidateSet& set,
                                            const SearchMemory& memory,
                                            const std::vector<BeliefSample>& samples) const {
    std::vector<PushAction> out;
    auto add = [&](const PushAction& a) {
      for (const PushAttempt& f : memory.futile)
        if (f.label == a.label && f.side == a.side) return;
      for (const PushAction& b : out)
        if (b.label == a.label && b.side == a.side && b.distance == a.distance) return;
      out.push_back(a);
    };
    for (const PushAction& a : set.pushes) add(a);
    for (const PushAction& a : candidate_pushes(obs, estimate_objects(obs), options_.candidates))
      add(a);
    if (options_.belief.half_pushes) {
      const size_t full = out.size();
      PushAction half;
      for (size_t k = 0; k < full; ++k)
        if (half_push(out[k], options_.candidates, half)) add(half);
    }
    if (options_.belief.sampled_pushes)
      for (const PushAction& a : agreed_pushes(obs, samples)) add(a);
    // the exact search also starts with every seen object pushed either way by each push-grid
    // distance, as the optimum may (privileged/optimal.hpp)
    if (options_.belief.search == BeliefSearch::kExact)
      for (const ObjectEstimate& o : set.estimate.objects)
        for (int side : {-1, 1})
          for (double g :
               push_distance_grid(options_.candidates.min_push_distance, obs.shelf.width)) {
            PushAction a;
            a.label = o.label;
            a.side = side;
            a.distance = side < 0 ? g : -g;
            add(a);
          }
    return out;
  }

  // With `belief.sampled_pushes`: the blade pushes of seen objects (edge_pushes,
  // base/push_chain.hpp: to contact and half of it) that fit in at least half of the samples,
  // at the median of their distances there snapped down onto the push grid (snap_push_distance);
  // in label, side, full-then-half order.
  std::vector<PushAction> agreed_pushes(const Observation& obs,
                                        const std::vector<BeliefSample>& samples) const {
    struct Found {
      double distance, slot_x0, slot_x1, q_z, height;
    };
    std::map<std::tuple<uint8_t, int, bool>, std::vector<Found>> found;
    const Box2 inside{-0.5 * obs.shelf.width, 0.0, 0.5 * obs.shelf.width, obs.shelf.depth};
    for (const BeliefSample& s : samples) {
      std::vector<Vec2> world = s.world;
      const ChainPolygons polys{&world, s.offset.data(), s.count.data(),
                                static_cast<int>(s.object_count())};
      for (const EdgePush& e : edge_pushes(polys, inside, s.target, obs.blade_thickness,
                                           options_.candidates.blade_margin, true,
                                           options_.candidates.min_push_distance)) {
        const uint8_t label = s.label[static_cast<size_t>(e.object)];
        if (label == kNoObject) continue;
        found[{label, e.side, e.half}].push_back(
            {e.distance, e.slot_x0, e.slot_x1, e.q_z, s.height[static_cast<size_t>(e.object)]});
      }
    }
    std::vector<PushAction> out;
    for (auto& [key, list] : found) {
      if (2 * list.size() < samples.size()) continue;
      std::sort(list.begin(), list.end(), [](const Found& a, const Found& b) {
        return std::abs(a.distance) < std::abs(b.distance);
      });
      const Found& m = list[(list.size() - 1) / 2];
      // snapped down onto the push grid: a finite set the optimum can hold (optimal.hpp)
      const double distance = snap_push_distance(m.distance, options_.candidates.min_push_distance);
      if (distance == 0) continue;
      out.push_back(blade_push_action(obs.camera, std::get<0>(key), std::get<1>(key), m.slot_x0,
                                      m.slot_x1, m.q_z, distance, m.height, options_.candidates));
    }
    return out;
  }

  // With `belief.particles`: the last decision's samples moved by its push, those that agree with
  // this observation re-fitted to it, then this observation's draws S .. K - 1 where S survived
  // (today's draws with the particles in place of the first S). The first decision's, and any
  // after every particle was dropped, are today's draws.
  std::vector<BeliefSample> carried_samples(const Observation& obs, const SceneEstimate& est,
                                            const SilhouetteCache& cache,
                                            const std::vector<double>& weights) {
    std::vector<BeliefSample> moved = std::move(particles_);
    particles_.clear();
    move_particles(moved, obs, particle_push_);
    std::vector<BeliefSample> agree;
    for (BeliefSample& p : moved)
      if (particle_agrees(obs, p, weights, options_.belief.depth_tolerance))
        agree.push_back(std::move(p));
    std::vector<BeliefSample> out = refit_particles(obs, est, agree);
    for (BeliefSample& s :
         sample_shelves(obs, est, cache, weights, options_.belief, static_cast<int>(out.size())))
      out.push_back(std::move(s));
    return out;
  }

  // the perception's pose silhouettes, or (the FCN has none) our own for the set-up
  std::shared_ptr<const SilhouetteCache> poses_cache(const Observation& obs) {
    if (std::shared_ptr<const SilhouetteCache> c = perception_.silhouettes())
      if (c->matches(obs)) return c;
    if (!own_cache_ || !own_cache_->matches(obs))
      own_cache_ = std::make_shared<SilhouetteCache>(obs.camera, obs.shelf, obs.target, PoseGrid{});
    return own_cache_;
  }

  // each grid pose's weight: 1 for the possible poses of the oracle, else the mean of P_t over
  // the pose's silhouette
  static std::vector<double> pose_weights(const Observation& obs, const Occupancy& occ,
                                          const SilhouetteCache& cache, SearchMemory& memory) {
    const size_t n = static_cast<size_t>(cache.grid().size());
    std::vector<double> w(n, 0.0);
    if (occ.consistent.size() == n && occ.consistent_poses > 0) {
      for (int i : possible_poses(occ.consistent, memory)) w[static_cast<size_t>(i)] = 1.0;
      return w;
    }
    if (occ.p2d.size() != obs.pixels()) return w;
    const int W = obs.width();
    for (size_t i = 0; i < n; ++i) {
      const SilhouetteCache::PoseSilhouette& s = cache.pose(static_cast<int>(i));
      const SilhouetteCache::Span* spans = cache.spans(static_cast<int>(i));
      double mass = 0;
      for (int v = s.rect.v0; v < s.rect.v1; ++v)
        for (int u = spans[v - s.rect.v0].u0; u < spans[v - s.rect.v0].u1; ++u)
          mass += occ.p2d[static_cast<size_t>(v) * W + u];
      w[i] = s.pixel_count > 0 ? mass / s.pixel_count : 0.0;
    }
    return w;
  }

  std::shared_ptr<const SilhouetteCache> own_cache_;
  int pushes_ = 0;
  std::vector<BeliefSample> particles_;  // belief.particles: the last decision's samples
  PushAction particle_push_;             // and the push chosen on them
};

}  // namespace

std::unique_ptr<Policy> make_belief_policy(Perception& perception, PolicyOptions options) {
  validate_belief_options(options.belief, "belief");
  return std::make_unique<BeliefPolicy>(perception, options);
}

}  // namespace laxray
