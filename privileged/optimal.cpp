// The optimum (optimal.hpp): breadth-first search over true scene states.
#include "laxray/privileged/optimal.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_set>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/unveil.hpp"
#include "laxray/privileged/optimal_layers.hpp"

namespace laxray {

const char* optimal_status_name(OptimalStatus s) {
  switch (s) {
    case OptimalStatus::kSolved:
      return "solved";
    case OptimalStatus::kUnsolvable:
      return "unsolvable";
    case OptimalStatus::kLimit:
      return "limit";
    case OptimalStatus::kBound:
      return "bound";
  }
  return "?";
}

std::vector<OptimalPush> true_state_pushes(const SceneModel& model, const SceneState& state,
                                           const OptimalOptions& options) {
  // the true state's pushes at every object's level (a stacked state's blades and stacks)
  std::vector<Vec2> world;
  std::vector<double> base;
  const ChainPolygons polygons = chain_polygons(model, state, world, base);
  std::vector<OptimalPush> out;
  for (const EdgePush& e : edge_pushes(polygons, shelf_interior(model.shelf), model.target,
                                       model.blade_thickness, options.candidates.blade_margin,
                                       options.half_steps, options.candidates.min_push_distance)) {
    OptimalPush p;
    p.object = e.object;
    const size_t i = static_cast<size_t>(e.object);
    p.action = blade_push_action(model.camera, seg_id_of_object(e.object), e.side, e.slot_x0,
                                 e.slot_x1, e.q_z, e.distance, model.height[i], options.candidates,
                                 polygons.stacked() ? base[i] : 0.0);
    p.source = e.half ? "half" : "contact";
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

// a push, unless one of the same (object, distance) is already there (their effect is the same)
void add_push(std::vector<OptimalPush>& out, OptimalPush p) {
  for (const OptimalPush& q : out)
    if (q.object == p.object && q.action.distance == p.action.distance) return;
  out.push_back(std::move(p));
}
void add_push(std::vector<OptimalPush>& out, const PushAction& a, const char* source) {
  add_push(out, {object_of_label(a.label), a, source});
}

}  // namespace

std::vector<OptimalPush> optimal_actions(const SceneModel& model, const SceneState& state,
                                         const Observation& obs, const OptimalOptions& options) {
  std::vector<OptimalPush> out;
  const CandidateOptions& candidates = options.candidates;
  // the candidates of the estimates as every built-in policy computes them: plain, and with
  // Unveil's depth clipping (unveil.hpp), which can free pushes the plain estimate blocks
  SceneEstimate est = estimate_objects(obs);
  for (const PushAction& a : candidate_pushes(obs, est, candidates)) add_push(out, a, "candidate");
  clip_depths(est);
  for (const PushAction& a : candidate_pushes(obs, est, candidates)) add_push(out, a, "candidate");
  // belief's first pushes beyond them (policy_belief.cpp): each candidate half as far, and any
  // seen object pushed either way by a push-grid distance (its sampled pushes snap onto the
  // grid, base/push_chain.hpp); the simulator runs any push of a seen object, blade slot or not
  const size_t full = out.size();
  PushAction half;
  for (size_t k = 0; k < full; ++k)
    if (half_push(out[k].action, candidates, half)) add_push(out, half, "half-candidate");
  const std::vector<double> grid =
      push_distance_grid(candidates.min_push_distance, model.shelf.width);
  for (const ObjectEstimate& o : est.objects)
    for (int side : {-1, 1})
      for (double g : grid) {
        PushAction a;
        a.label = o.label;
        a.side = side;
        a.distance = side < 0 ? g : -g;
        add_push(out, a, "grid");
      }
  // the planner's own: the true-state edge pushes
  for (OptimalPush& p : true_state_pushes(model, state, options)) add_push(out, std::move(p));
  return out;
}

namespace {

// a 4-pixel margin around a rectangle, inside the image
PixelRect widen(const PixelRect& r, const Camera& k) {
  return {std::max(0, r.u0 - 4), std::max(0, r.v0 - 4), std::min(k.width, r.u1 + 4),
          std::min(k.height, r.v1 + 4)};
}

}  // namespace

PixelRect target_pixel_rect(const SceneModel& model, const SceneState& state) {
  return object_pixel_rect(model, state, static_cast<size_t>(model.target));
}

PixelRect object_pixel_band(const SceneModel& model, const SceneState& state) {
  // each object at both ends of its lateral range: a point's image row is monotonic in its x
  // (a ratio of affine functions of x, the camera plane never crossed inside the shelf), so the
  // two ends bound every position in between
  const PinholeCamera cam(model.camera);
  const Box2 inside = shelf_interior(model.shelf);
  int v0 = model.camera.height, v1 = 0;
  for (size_t i = 0; i < model.object_count(); ++i) {
    const std::vector<Vec2> fp = world_footprint(model, state, i);
    const Box2 b = polygon_bounds({fp.data(), fp.size()});
    for (double shift : {inside.min_x - b.min_x, inside.max_x - b.max_x}) {
      std::vector<Vec2> moved = fp;
      for (Vec2& p : moved) p.x += shift;
      const PixelRect r = prism_screen_rect(cam, {moved.data(), moved.size()}, model.height[i],
                                            base_height(model, state, i));
      v0 = std::min(v0, r.v0);
      v1 = std::max(v1, r.v1);
    }
  }
  return widen({0, v0, model.camera.width, v1}, model.camera);
}

namespace {

using Clock = std::chrono::steady_clock;

// The search's state store: object x positions of every kept state, flat (states x objects),
// with the parent and the action (index in the parent's action list) that reached it. Lateral
// pushes never change z or yaw, so x is the whole state.
class StateStore {
 public:
  explicit StateStore(size_t objects) : n_(objects), set_(1024, Hash{this}, Equal{this}) {}

  size_t size() const { return parent_.size(); }
  const double* x(uint32_t s) const { return xs_.data() + s * n_; }
  int32_t parent(uint32_t s) const { return parent_[s]; }
  uint32_t action(uint32_t s) const { return action_[s]; }

  // add a state unless an identical one is kept; true when added
  bool add(const std::vector<double>& x, int32_t parent, uint32_t action) {
    xs_.insert(xs_.end(), x.begin(), x.end());
    parent_.push_back(parent);
    action_.push_back(action);
    if (set_.insert(static_cast<uint32_t>(size() - 1)).second) return true;
    xs_.resize(xs_.size() - n_);
    parent_.pop_back();
    action_.pop_back();
    return false;
  }

 private:
  struct Hash {
    const StateStore* store;
    size_t operator()(uint32_t s) const {
      return static_cast<size_t>(position_hash(store->x(s), store->n_));
    }
  };
  struct Equal {
    const StateStore* store;
    bool operator()(uint32_t a, uint32_t b) const {
      return std::memcmp(store->x(a), store->x(b), store->n_ * sizeof(double)) == 0;
    }
  };

  size_t n_;
  std::vector<double> xs_;        // (states x objects)
  std::vector<int32_t> parent_;   // (states) -1 for the root
  std::vector<uint32_t> action_;  // (states)
  std::unordered_set<uint32_t, Hash, Equal> set_;
};

// the scene as the planner renders it: one renderer, a full frame of the state last expanded,
// and the target's pixel rectangle (a 4-pixel margin around its projection)
class PlannerView {
 public:
  explicit PlannerView(const Scene& scene)
      : model_(scene.model), renderer_(scene.model), state_(scene.state) {
    rect_ = target_pixel_rect(model_, state_);
    rect_target_x_ = state_.x[static_cast<size_t>(model_.target)];
    band_ = object_pixel_band(model_, state_);
    alone_ = target_alone_pixels(model_, state_);
    target_id_ = seg_id_of_object(model_.target);
    // outside the band no object is ever hit: those pixels stay as this first render has them
    // (the shelf's depth there may differ from a full render's in its last bits, its boards
    // overlap at the edges; the candidates read object pixels only)
    renderer_.set_state(state_);
    renderer_.render(frame_);
  }

  // a state with these x positions (z and yaw are the scene's)
  const SceneState& state(const double* x) {
    std::copy(x, x + model_.object_count(), state_.x.begin());
    return state_;
  }
  // the state's whole image (its object band re-traced); its actions (optimal_actions) and the
  // objects seen in the target's rectangle
  void expand(const SceneState& s, const OptimalOptions& options, std::vector<OptimalPush>& out,
              std::vector<char>& in_front) {
    renderer_.set_state(s);
    renderer_.render_region(frame_, band_);
    const Observation obs = make_observation(model_, frame_);
    out = optimal_actions(model_, s, obs, options);
    follow_target(s);
    in_front.assign(model_.object_count(), 0);
    const int W = model_.camera.width;
    for (int v = rect_.v0; v < rect_.v1; ++v)
      for (int u = rect_.u0; u < rect_.u1; ++u) {
        const int i = object_of_label(frame_.seg[static_cast<size_t>(v) * W + u]);
        if (i >= 0 && i != model_.target) in_front[static_cast<size_t>(i)] = 1;
      }
  }
  // the target's visible fraction at a state, by re-tracing its rectangle only
  double visible_fraction(const SceneState& s) {
    follow_target(s);
    renderer_.set_state(s);
    renderer_.render_region(frame_, rect_);
    if (alone_ == 0) return 0.0;
    const int W = model_.camera.width;
    int visible = 0;
    for (int v = rect_.v0; v < rect_.v1; ++v)
      for (int u = rect_.u0; u < rect_.u1; ++u)
        visible += frame_.seg[static_cast<size_t>(v) * W + u] == target_id_;
    return static_cast<double>(visible) / alone_;
  }

 private:
  // a chain may carry the target (TargetContact::kCarried): its rectangle and its pixel count
  // alone follow it (rows do not change: pushes are lateral, so the band stays valid)
  void follow_target(const SceneState& s) {
    const size_t t = static_cast<size_t>(model_.target);
    if (s.x[t] == rect_target_x_) return;
    rect_ = target_pixel_rect(model_, s);
    alone_ = target_alone_pixels(model_, s);
    rect_target_x_ = s.x[t];
  }

  const SceneModel& model_;
  Renderer renderer_;
  SceneState state_;
  Frame frame_;
  PixelRect rect_, band_;
  int alone_ = 0;
  double rect_target_x_ = 0;  // the target's x the rectangle and alone_ were computed at
  uint8_t target_id_ = 0;
};

// One search's state: the view, the kept states with their visible fractions (tested, or the
// parent's where a push could not reveal more), and the result's counters.
struct Search {
  const SceneModel& model;
  const OptimalOptions& options;
  int max_actions;
  double reveal;
  OptimalResult& result;
  PlannerView view;
  StateStore store;
  std::vector<float> visible_of;  // (states)
  std::vector<OptimalPush> actions;
  std::vector<char> in_front;

  Search(const Scene& scene, const OptimalOptions& o, int budget, double r, OptimalResult& out)
      : model(scene.model),
        options(o),
        max_actions(budget),
        reveal(r),
        result(out),
        view(scene),
        store(scene.model.object_count()) {}

  // The children of `layer` (states reached with depth - 1 pushes) that are new, most visible
  // first, into `next`. Returns the first child that reveals the target (-1: none); `limit`
  // becomes true when `cap` states are kept.
  int32_t expand(const std::vector<uint32_t>& layer, int depth, long cap,
                 std::vector<uint32_t>& next, bool& limit) {
    next.clear();
    for (const uint32_t node : layer) {
      SceneState s = view.state(store.x(node));
      view.expand(s, options, actions, in_front);
      ++result.expansions;
      for (uint32_t a = 0; a < actions.size(); ++a) {
        SceneState child = s;
        const PushResult pushed =
            push_lateral(model, child, actions[a].object, actions[a].action.distance);
        if (child.x == s.x) continue;  // nothing moved
        // only a push that moves an object seen in front of the target can reveal more of it
        bool may_reveal = false;
        for (int i : pushed.carried)
          may_reveal = may_reveal || in_front[static_cast<size_t>(i)] || i == model.target;
        if (!may_reveal && depth == max_actions) continue;
        if (!store.add(child.x, static_cast<int32_t>(node), a)) continue;
        const uint32_t id = static_cast<uint32_t>(store.size() - 1);
        double visible = visible_of[node];
        if (may_reveal) {
          ++result.visibility_tests;
          visible = view.visible_fraction(child);
        }
        visible_of.push_back(static_cast<float>(visible));
        int32_t answer = -1;
        if (child_ends_layer(id, visible, reveal, store.size(), cap, next, limit, result, answer))
          return answer;
      }
    }
    most_visible_first(next, visible_of);
    return -1;
  }

  // the pushes from the root to `state`, each named by regenerating its parent's actions
  std::vector<OptimalPush> plan_to(int32_t state) {
    std::vector<uint32_t> path;
    for (int32_t s = state; s > 0; s = store.parent(static_cast<uint32_t>(s)))
      path.push_back(static_cast<uint32_t>(s));
    std::reverse(path.begin(), path.end());
    std::vector<OptimalPush> plan;
    for (uint32_t s : path) {
      const SceneState ps = view.state(store.x(static_cast<uint32_t>(store.parent(s))));
      view.expand(ps, options, actions, in_front);
      plan.push_back(actions[store.action(s)]);
    }
    return plan;
  }
};

}  // namespace

OptimalResult plan_optimal(const Scene& scene, int max_actions, double reveal,
                           const OptimalOptions& options) {
  const auto t0 = Clock::now();
  check_optimal_request(max_actions, reveal);
  if (options.max_states < 1) throw Error("optimal: max_states must be >= 1");
  if (options.beam_width < 0) throw Error("optimal: beam_width must be >= 0");
  // a stacked scene: the search over pushes and pick-and-places (optimal_stacked.cpp); a flat
  // one takes the lateral-push search below, unchanged
  if (options.pick_place && is_stacked(scene.state))
    return plan_optimal_stacked(scene, max_actions, reveal, options);
  OptimalResult result;
  Search search(scene, options, max_actions, reveal, result);
  result.initial_visible_fraction = search.view.visible_fraction(scene.state);
  result.final_visible_fraction = result.initial_visible_fraction;
  search.store.add(scene.state.x, -1, 0);
  search.visible_of.push_back(static_cast<float>(result.initial_visible_fraction));

  search_in_layers(search, max_actions, reveal, options.max_states, options.beam_width, result);
  result.states = static_cast<long>(search.store.size());
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace laxray
