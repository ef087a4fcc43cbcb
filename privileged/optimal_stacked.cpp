// The optimum of a stacked scene (optimal.hpp, plan_optimal_stacked): breadth first over the true
// states reached by pushes and pick-and-places, every move executed by the engine.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/privileged/optimal.hpp"
#include "laxray/privileged/optimal_layers.hpp"

namespace laxray {

namespace {

// whether the observation shows `label` (a pick-and-place names labels the camera sees)
std::vector<char> labels_seen(const Observation& obs) {
  std::vector<char> seen(256, 0);
  for (uint8_t v : obs.labels) seen[v] = 1;
  return seen;
}

// a pick-and-place of `object` by `t` onto `onto`, when the engine executes it at the trials'
// state (PickPlaceTrials: pick_and_place's checks, those without pixels first), with the state
// it leads to when `children` is given
void try_pick_place(const PickPlaceTrials& trials, int object, Vec2 t, int onto,
                    std::vector<OptimalPush>& out, std::vector<SceneState>* children) {
  SceneState moved;
  if (!trials.placed(object, t, onto, moved)) return;
  OptimalPush p;
  p.object = object;
  p.kind = ActionKind::kPickPlace;
  p.pick_place.label = seg_id_of_object(object);
  p.pick_place.dx = t.x;
  p.pick_place.dz = t.z;
  p.pick_place.onto = onto < 0 ? kNoObject : seg_id_of_object(onto);
  p.onto = onto;
  p.source = onto < 0 ? "destack" : "restack";
  out.push_back(std::move(p));
  if (children) children->push_back(std::move(moved));
}

// optimal_pick_places on a prepared observation, only of the objects `pickable` marks (null:
// all), with the states they lead to when `children` is given
void pick_places(const SceneModel& m, const SceneState& state, const Observation& obs,
                 const SeenFreeField& field, const OptimalOptions& options,
                 const std::vector<char>* pickable, std::vector<OptimalPush>& out,
                 std::vector<SceneState>* children) {
  const std::vector<char> seen = labels_seen(obs);
  const PickPlaceTrials trials(m, state, field);
  const Box2 in = shelf_interior(m.shelf);
  const double g = options.place_grid;
  const size_t n = m.object_count();
  for (size_t i = 0; i < n; ++i) {
    const int object = static_cast<int>(i);
    if (object == m.target || !seen[seg_id_of_object(object)]) continue;
    if (pickable && !(*pickable)[i]) continue;
    if (!objects_above(state, i).empty()) continue;
    // (a) the floor: origins on the grid over the interior
    for (double z = in.min_z + g / 2; z < in.max_z; z += g)
      for (double x = in.min_x + g / 2; x < in.max_x; x += g)
        try_pick_place(trials, object, {x - state.x[i], z - state.z[i]}, -1, out, children);
    // (b) the top face of every other object, bounds' centres aligned
    const std::vector<Vec2> fp = world_footprint(m, state, i);
    const Box2 b = polygon_bounds({fp.data(), fp.size()});
    for (size_t j = 0; j < n; ++j) {
      if (j == i || static_cast<int>(j) == m.target) continue;
      const std::vector<Vec2> top = world_footprint(m, state, j);
      const Box2 c = polygon_bounds({top.data(), top.size()});
      const Vec2 t{(c.min_x + c.max_x) / 2 - (b.min_x + b.max_x) / 2,
                   (c.min_z + c.max_z) / 2 - (b.min_z + b.max_z) / 2};
      try_pick_place(trials, object, t, static_cast<int>(j), out, children);
    }
  }
}

}  // namespace

std::vector<OptimalPush> optimal_pick_places(const SceneModel& m, const SceneState& state,
                                             const Observation& obs,
                                             const OptimalOptions& options) {
  const PixelRays rays(obs.camera);
  const SeenFreeField field(rays, obs);
  std::vector<OptimalPush> out;
  pick_places(m, state, obs, field, options, nullptr, out, nullptr);
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

// the exact key of a state: every object's x, z and support
std::vector<double> state_key(const SceneState& s) {
  std::vector<double> k(s.x);
  k.insert(k.end(), s.z.begin(), s.z.end());
  for (size_t i = 0; i < s.x.size(); ++i) k.push_back(i < s.support.size() ? s.support[i] : -1);
  return k;
}

struct KeyHash {
  size_t operator()(const std::vector<double>& k) const {
    return static_cast<size_t>(position_hash(k.data(), k.size()));
  }
};

// One search: the kept states with the move that reached each, their visible fractions, and
// the renderer of the states it expands.
struct StackedSearch {
  const SceneModel& model;
  const OptimalOptions& options;
  int max_actions;
  double reveal;
  OptimalResult& result;
  Renderer renderer;
  PixelRays rays;     // the camera's, for every expansion's seen-free tests
  SeenFreeMemo memo;  // their answers, across the expanded states
  Frame frame;
  std::vector<SceneState> states;
  std::vector<int32_t> parent;
  std::vector<OptimalPush> move;  // (states) the move from the parent (unused at the root)
  std::vector<float> visible_of;
  std::vector<SceneState> placed;  // an expansion's pick-and-places' states
  // the target's rectangle and pixel count alone at (target_x, target_z); alone -1: none yet
  PixelRect rect;
  int alone = -1;
  double target_x = 0, target_z = 0;
  std::unordered_map<std::vector<double>, uint32_t, KeyHash> index;

  StackedSearch(const Scene& scene, const OptimalOptions& o, int budget, double r,
                OptimalResult& out)
      : model(scene.model),
        options(o),
        max_actions(budget),
        reveal(r),
        result(out),
        renderer(scene.model),
        rays(scene.model.camera) {}

  // a state unless one with its key is kept; true when added
  bool add(std::vector<double> key, const SceneState& s, int32_t from, const OptimalPush& m,
           double visible) {
    if (!index.emplace(std::move(key), static_cast<uint32_t>(states.size())).second) return false;
    states.push_back(s);
    parent.push_back(from);
    move.push_back(m);
    visible_of.push_back(static_cast<float>(visible));
    return true;
  }

  // the target's visible fraction, re-tracing its pixel rectangle only
  double visible_fraction(const SceneState& s) {
    follow_target(s);
    if (alone == 0) return 0.0;
    renderer.set_state(s);
    if (frame.seg.empty()) renderer.render(frame);
    renderer.render_region(frame, rect);
    const uint8_t id = seg_id_of_object(model.target);
    const int W = model.camera.width;
    int visible = 0;
    for (int v = rect.v0; v < rect.v1; ++v)
      for (int u = rect.u0; u < rect.u1; ++u)
        visible += frame.seg[static_cast<size_t>(v) * W + u] == id;
    return static_cast<double>(visible) / alone;
  }

  // the target's pixel rectangle and its pixel count alone at `s` (they follow the target, which
  // only a push carrying it moves)
  void follow_target(const SceneState& s) {
    const size_t t = static_cast<size_t>(model.target);
    if (alone >= 0 && s.x[t] == target_x && s.z[t] == target_z) return;
    alone = target_alone_pixels(model, s);
    rect = target_pixel_rect(model, s);
    target_x = s.x[t];
    target_z = s.z[t];
  }

  // The new children of `layer`, most visible first, into `next`; the first child that reveals
  // (-1: none). `limit` becomes true when `cap` states are kept.
  int32_t expand(const std::vector<uint32_t>& layer, int depth, long cap,
                 std::vector<uint32_t>& next, bool& limit) {
    next.clear();
    for (const uint32_t node : layer) {
      const SceneState s = states[node];
      renderer.set_state(s);
      renderer.render(frame);
      const auto seen = std::make_shared<const Observation>(make_observation(model, frame));
      const Observation& obs = *seen;
      ++result.expansions;
      // the objects seen over the target's rectangle: only moving one of them (or the target)
      // can reveal more of it (an object hidden there hides nothing there)
      std::vector<char> in_front(model.object_count(), 0);
      const PixelRect over = target_pixel_rect(model, s);
      const int W = model.camera.width;
      for (int v = over.v0; v < over.v1; ++v)
        for (int u = over.u0; u < over.u1; ++u) {
          const int i = object_of_label(frame.seg[static_cast<size_t>(v) * W + u]);
          if (i >= 0) in_front[static_cast<size_t>(i)] = 1;
        }
      in_front[static_cast<size_t>(model.target)] = 1;  // a push may carry it into view
      // the pushes first, then the pick-and-places with the states they lead to, enumerated
      // only when no push's child ended the search (a pick-and-place moves the picked object
      // only: at the last level only those of objects over the target's rectangle can reveal
      // it, the others' children would be skipped below)
      std::vector<OptimalPush> actions = optimal_actions(model, s, obs, options);
      const size_t pushes = actions.size();
      const SeenFreeField field(rays, seen, memo);
      placed.clear();
      for (size_t k = 0;; ++k) {
        if (k == pushes)
          pick_places(model, s, obs, field, options, depth == max_actions ? &in_front : nullptr,
                      actions, &placed);
        if (k == actions.size()) break;
        const OptimalPush& a = actions[k];
        SceneState child = s;
        if (a.kind == ActionKind::kPush)
          push_lateral(model, child, a.object, a.action.distance);
        else
          child = placed[k - pushes];
        bool may_reveal = false, moved = false;
        for (size_t i = 0; i < child.x.size(); ++i)
          if (child.x[i] != s.x[i] || child.z[i] != s.z[i]) {
            moved = true;
            may_reveal = may_reveal || in_front[i];
          }
        if (!moved) continue;  // nothing moved
        if (!may_reveal && depth == max_actions) continue;
        // a state kept before is not added again: its visibility is not needed
        std::vector<double> key = state_key(child);
        if (index.count(key)) continue;
        const double visible = may_reveal ? visible_fraction(child) : visible_of[node];
        if (may_reveal) ++result.visibility_tests;
        add(std::move(key), child, static_cast<int32_t>(node), a, visible);
        const uint32_t id = static_cast<uint32_t>(states.size() - 1);
        int32_t answer = -1;
        if (child_ends_layer(id, visible, reveal, states.size(), cap, next, limit, result, answer))
          return answer;
      }
    }
    most_visible_first(next, visible_of);
    return -1;
  }

  std::vector<OptimalPush> plan_to(int32_t state) const {
    std::vector<OptimalPush> plan;
    for (int32_t s = state; s > 0; s = parent[static_cast<size_t>(s)])
      plan.push_back(move[static_cast<size_t>(s)]);
    std::reverse(plan.begin(), plan.end());
    return plan;
  }
};

}  // namespace

OptimalResult plan_optimal_stacked(const Scene& scene, int max_actions, double reveal,
                                   const OptimalOptions& options) {
  const auto t0 = Clock::now();
  check_optimal_request(max_actions, reveal);
  if (options.stacked_max_states < 1) throw Error("optimal: stacked_max_states must be >= 1");
  if (options.stacked_beam_width < 0) throw Error("optimal: stacked_beam_width must be >= 0");
  if (!(options.place_grid > 0)) throw Error("optimal: place_grid must be > 0");
  OptimalResult result;
  StackedSearch search(scene, options, max_actions, reveal, result);
  result.initial_visible_fraction = search.visible_fraction(scene.state);
  result.final_visible_fraction = result.initial_visible_fraction;
  search.add(state_key(scene.state), scene.state, -1, {}, result.initial_visible_fraction);

  search_in_layers(search, max_actions, reveal, options.stacked_max_states,
                   options.stacked_beam_width, result);
  result.states = static_cast<long>(search.states.size());
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace laxray
