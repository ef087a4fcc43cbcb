// The stacked policies' candidate pushes (stacked_pushes.hpp).
#include "laxray/policies/stacked_pushes.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/pick_place_candidates.hpp"

namespace laxray {

const OptionTable<StackedPushOptions>& stacked_push_option_table() {
  using S = StackedPushOptions;
  static const OptionTable<S> table = [] {
    OptionTable<S> t;
    t.flag("push_levels", &S::levels,
           "pushes read the estimated bodies level by level: the pushed object carries what is "
           "seen on it, only bodies at its group's heights limit it, an upper one stops at its "
           "support's edge (false: DAR's candidate pushes)")
        .flag("push_chain", &S::chain,
              "also push each floor object on past contact, carrying the seen floor bodies in "
              "its way until the row packs against the wall (with push_levels)");
    return t;
  }();
  return table;
}

namespace {

constexpr double kRest = 0.01;  // m: a body seen this far below another's top rests on it

bool overlaps(double a0, double a1, double b0, double b1) {
  return a0 < b1 && b0 < a1;
}
bool ranges_meet(const BodyEstimate& a, const BodyEstimate& b) {
  return std::min(a.top, b.top) - std::max(a.base, b.base) > 1e-9;
}

// the pixel shift of a body's centre at half its height when it moves by `distance` along x
int pixel_shift(const PinholeCamera& cam, const BodyEstimate& b, double distance) {
  const double y = b.base + 0.5 * b.height(), z = 0.5 * (b.z_front + b.z_back);
  const double before[3] = {0.5 * (b.x_min + b.x_max), y, z};
  const double after[3] = {before[0] + distance, y, z};
  double u0, v0, u1, v1;
  if (cam.project(before, u0, v0) && cam.project(after, u1, v1))
    return static_cast<int>(std::lround(u1 - u0));
  return 0;
}

// the estimated world of one observation: the bodies (floor objects' bases at 0: a body with no
// seen support stands on the floor, its hidden bottom behind what is in front), each body's
// support (-1: the floor) and the seen target as an obstacle
struct LevelWorld {
  std::vector<BodyEstimate> bodies;
  std::vector<int> support;
  bool has_target = false;
  BodyEstimate target;

  LevelWorld(const Observation& obs, const SceneEstimate& est) : bodies(estimate_bodies(obs, est)) {
    const size_t n = bodies.size();
    support.assign(n, -1);
    for (size_t i = 0; i < n; ++i) {
      if (bodies[i].base <= kRest) continue;
      // the direct support: the highest top it is seen resting on
      for (size_t j = 0; j < n; ++j)
        // a strictly lower base keeps the supports acyclic (slivers of little seen height can
        // each be seen resting on the other)
        if (j != i && seen_resting_on(bodies[i], bodies[j], kRest) &&
            bodies[j].base < bodies[i].base &&
            (support[i] < 0 || bodies[j].top > bodies[static_cast<size_t>(support[i])].top))
          support[i] = static_cast<int>(j);
    }
    for (size_t i = 0; i < n; ++i)
      if (support[i] < 0) {
        const double h = bodies[i].top;
        bodies[i].base = 0;
        bodies[i].top = h;
      }
    if (est.target_seen) {
      has_target = true;
      target.x_min = est.target.x_min;
      target.x_max = est.target.x_max;
      target.z_front = est.target.z_front;
      target.z_back = est.target.z_back;
      target.top = obs.target.height;
    }
  }

  // is i below j's stack (j rests on i, directly or higher up)?
  bool carries(size_t i, size_t j) const {
    for (int s = support[j]; s >= 0; s = support[static_cast<size_t>(s)])
      if (static_cast<size_t>(s) == i) return true;
    return false;
  }
  // i and everything resting on it
  std::vector<size_t> group(size_t i) const {
    std::vector<size_t> g = {i};
    for (size_t j = 0; j < bodies.size(); ++j)
      if (carries(i, j)) g.push_back(j);
    return g;
  }
};

// the free run of the moving members along dir (> 0: +x) before one meets a body that is not
// moving and not under it, the seen target or a wall; `hit` the body met first (-1: a wall or the
// target)
double free_run(const LevelWorld& w, const std::vector<size_t>& moving, double dir, double wall,
                int& hit) {
  double room = INFINITY;
  hit = -1;
  auto is_moving = [&](size_t j) {
    return std::find(moving.begin(), moving.end(), j) != moving.end();
  };
  for (size_t m : moving) {
    const BodyEstimate& a = w.bodies[m];
    const double wall_room = dir > 0 ? wall - a.x_max : a.x_min + wall;
    if (wall_room < room) {
      room = wall_room;
      hit = -1;
    }
    auto meet = [&](const BodyEstimate& b, int id) {
      if (!overlaps(a.z_front, a.z_back, b.z_front, b.z_back) || !ranges_meet(a, b)) return;
      double gap = INFINITY;
      if (b.x_min < a.x_max - 1e-9 && b.x_max > a.x_min + 1e-9)
        gap = 0;  // already overlapping (estimation error): blocked
      else if (dir > 0 && b.x_min >= a.x_max - 1e-9)
        gap = b.x_min - a.x_max;
      else if (dir < 0 && b.x_max <= a.x_min + 1e-9)
        gap = a.x_min - b.x_max;
      if (gap < room) {
        room = std::max(0.0, gap);
        hit = id;
      }
    };
    for (size_t j = 0; j < w.bodies.size(); ++j)
      if (!is_moving(j) && !w.carries(j, m)) meet(w.bodies[j], static_cast<int>(j));
    if (w.has_target) meet(w.target, -1);
  }
  return room;
}

}  // namespace

std::vector<StackedPush> stacked_pushes(const Observation& obs, const SceneEstimate& est,
                                        const CandidateOptions& candidates,
                                        const StackedPushOptions& options) {
  std::vector<StackedPush> out;
  if (!options.levels) {
    for (const PushAction& a : candidate_pushes(obs, est, candidates))
      out.push_back({a, {a.label}, {a.pixel_shift}});
    return out;
  }
  const PinholeCamera cam(obs.camera);
  const LevelWorld w(obs, est);
  const double wall = obs.shelf.width / 2, blade = obs.blade_thickness;
  const double margin = candidates.blade_margin ? blade : 0.0;
  for (size_t i = 0; i < w.bodies.size(); ++i) {
    const BodyEstimate& o = w.bodies[i];
    if (!(o.height() > 0)) continue;
    const std::vector<size_t> grp = w.group(i);
    for (int side : {-1, +1}) {
      const double dir = -side;
      // the blade's slot beside the object, from the opening to its mid-depth, clear of every
      // body at the object's heights (the blade spans them)
      const double width = candidates.slot_width * blade;
      const double slot_x0 = side < 0 ? o.x_min - width : o.x_max;
      const double slot_x1 = side < 0 ? o.x_min : o.x_max + width;
      const double q_z = 0.5 * (o.z_front + o.z_back);
      if (slot_x0 < -wall || slot_x1 > wall) continue;
      bool blocked = false;
      for (size_t j = 0; j < w.bodies.size() && !blocked; ++j) {
        const BodyEstimate& b = w.bodies[j];
        if (j == i || w.carries(j, i) || !ranges_meet(o, b)) continue;
        blocked =
            overlaps(slot_x0, slot_x1, b.x_min, b.x_max) && overlaps(0.0, q_z, b.z_front, b.z_back);
      }
      if (w.has_target && ranges_meet(o, w.target))
        blocked = blocked || (overlaps(slot_x0, slot_x1, w.target.x_min, w.target.x_max) &&
                              overlaps(0.0, q_z, w.target.z_front, w.target.z_back));
      if (blocked) continue;
      int hit = -1;
      double room = free_run(w, grp, dir, wall, hit);
      // an upper object slides on its support up to the support's edge
      if (w.support[i] >= 0) {
        const BodyEstimate& s = w.bodies[static_cast<size_t>(w.support[i])];
        room = std::min(room, std::max(0.0, dir > 0 ? s.x_max - o.x_max : o.x_min - s.x_min));
        hit = -1;
      }
      auto emit = [&](double run, const std::vector<size_t>& moving,
                      const std::vector<double>& joined) {
        if (run - margin < candidates.min_push_distance) return;
        StackedPush p;
        p.action = blade_push_action(obs.camera, o.label, side, slot_x0, slot_x1, q_z,
                                     dir * (run - margin), o.height(), candidates, o.base);
        for (size_t k = 0; k < moving.size(); ++k) {
          p.moved.push_back(w.bodies[moving[k]].label);
          p.shifts.push_back(
              pixel_shift(cam, w.bodies[moving[k]], dir * (run - margin - joined[k])));
        }
        p.action.pixel_shift = p.shifts[0];
        out.push_back(p);
      };
      emit(room, grp, std::vector<double>(grp.size(), 0.0));
      // the chain: on past each floor body met, carrying it and its stack, to the wall
      if (!options.chain || w.support[i] >= 0 || hit < 0) continue;
      std::vector<size_t> moving = grp;
      std::vector<double> joined(grp.size(), 0.0);
      double travelled = room;
      bool carried = false;
      while (hit >= 0 && w.support[static_cast<size_t>(hit)] < 0) {
        for (size_t j : w.group(static_cast<size_t>(hit))) {
          moving.push_back(j);
          joined.push_back(travelled);
        }
        carried = true;
        const double more = free_run(w, moving, dir, wall, hit);
        travelled += more;
      }
      // a row stopped by a body it would take off its support, or the target, ends there
      if (carried) emit(travelled, moving, joined);
    }
  }
  return out;
}

std::vector<PushAction> stacked_candidate_pushes(const Observation& obs, const SceneEstimate& est,
                                                 const CandidateOptions& candidates,
                                                 const StackedPushOptions& options) {
  std::vector<PushAction> out;
  for (const StackedPush& p : stacked_pushes(obs, est, candidates, options))
    out.push_back(p.action);
  return out;
}

double group_area_reduction(const SceneEstimate& est, const StackedPush& push,
                            const std::vector<double>& p) {
  const int W = static_cast<int>(p.size());
  std::vector<uint8_t> before(p.size(), 0), after(p.size(), 0);
  for (size_t k = 0; k < push.moved.size(); ++k) {
    const ObjectEstimate* o = est.find(push.moved[k]);
    if (!o) continue;
    for (int u = o->u_min; u <= o->u_max; ++u) {
      if (!o->columns[static_cast<size_t>(u)]) continue;
      before[static_cast<size_t>(u)] = 1;
      const int moved = u + push.shifts[k];
      if (moved >= 0 && moved < W) after[static_cast<size_t>(moved)] = 1;
    }
  }
  double gain = 0;
  for (int u = 0; u < W; ++u)
    gain += (double(before[static_cast<size_t>(u)]) - after[static_cast<size_t>(u)]) *
            p[static_cast<size_t>(u)];
  return gain;
}

Observation predict_stacked_push(NextObservationModel& model, const Observation& obs,
                                 const StackedPush& push, PixelRect& changed) {
  Observation next = model.next(obs, push.action, changed);
  for (size_t k = 1; k < push.moved.size() && k < push.shifts.size(); ++k) {
    PushAction carried = push.action;
    carried.label = push.moved[k];
    carried.pixel_shift = push.shifts[k];
    PixelRect r;
    next = model.next(next, carried, r);
    changed = united(changed, r);
  }
  return next;
}

}  // namespace laxray
