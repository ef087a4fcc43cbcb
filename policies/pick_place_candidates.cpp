// The candidate pick-and-places of one observation (pick_place_candidates.hpp).
#include "laxray/policies/pick_place_candidates.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/suction.hpp"

namespace laxray {

const OptionTable<PickPlaceOptions>& pick_place_option_table() {
  using O = PickPlaceOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    t.integer("floor_x", &O::floor_x, closed(1, 32),
              "floor spots for a destack across the shelf's width")
        .integer("floor_z", &O::floor_z, closed(1, 32), "floor spots along the shelf's depth")
        .flag("restack", &O::restack, "also place on the tops of other seen objects")
        .real("place_margin", &O::margin, closed(0, 0.1),
              "m, kept inside a support's estimated top face and between estimated bodies")
        .real("rest_tolerance", &O::rest_tolerance, closed(0, 0.1),
              "m, a body seen with its base this far below another's top or higher rests on it")
        .real("revisit_radius", &O::revisit_radius, closed(0, 0.2),
              "m; > 0: no pick-and-place or level-aware push sets an object down within this of "
              "a place it left earlier in the search (0: off)");
    return t;
  }();
  return table;
}

std::vector<BodyEstimate> estimate_bodies(const Observation& obs, const SceneEstimate& est) {
  // the lowest back-projected point of each label's mask, and the farthest point of its top face
  // (points within kTopBand of its highest one): a camera above the stacks sees top faces
  constexpr double kTopBand = 0.002;
  std::vector<double> y_min(256, INFINITY), top_z(256, -INFINITY);
  std::vector<double> y_top(256, -INFINITY);
  for (const ObjectEstimate& o : est.objects) y_top[o.label] = o.y_max;
  const PinholeCamera cam(obs.camera);
  const int W = obs.width(), H = obs.height();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      const uint8_t l = obs.labels[p];
      if (l == kNoObject || obs.target_mask[p] || !(obs.depth[p] > 0)) continue;
      double q[3];
      cam.back_project(u, v, obs.depth[p], q);
      y_min[l] = std::min(y_min[l], q[1]);
      if (q[1] >= y_top[l] - kTopBand) top_z[l] = std::max(top_z[l], q[2]);
    }
  std::vector<BodyEstimate> out;
  out.reserve(est.objects.size());
  for (const ObjectEstimate& o : est.objects) {
    BodyEstimate b;
    b.label = o.label;
    b.x_min = o.x_min;
    b.x_max = o.x_max;
    b.z_front = o.z_front;
    // the seen top face's far edge where it is seen deeper than 1 cm; the paper's assumption
    // (as deep as wide) otherwise
    b.z_back = top_z[o.label] > o.z_front + 0.01 ? top_z[o.label] : o.z_back;
    b.top = o.y_max;
    b.base = std::max(0.0, std::min(y_min[o.label], o.y_max));
    out.push_back(b);
  }
  return out;
}

namespace {

// do two boxes overlap in the floor plane by more than `gap` less (gap > 0: closer than it)?
bool boxes_meet(const BodyEstimate& a, const BodyEstimate& b, double gap) {
  return a.x_min < b.x_max + gap && b.x_min < a.x_max + gap && a.z_front < b.z_back + gap &&
         b.z_front < a.z_back + gap;
}

// do two height ranges overlap with positive length?
bool ranges_meet(double base_a, double top_a, double base_b, double top_b) {
  return std::min(top_a, top_b) - std::max(base_a, base_b) > 1e-9;
}

BodyEstimate translated(const BodyEstimate& b, double dx, double dz, double base) {
  BodyEstimate t = b;
  t.x_min += dx;
  t.x_max += dx;
  t.z_front += dz;
  t.z_back += dz;
  t.base = base;
  t.top = base + b.height();
  return t;
}

}  // namespace

bool seen_resting_on(const BodyEstimate& upper, const BodyEstimate& lower, double tolerance) {
  return upper.label != lower.label && boxes_meet(upper, lower, 0) &&
         upper.base >= lower.top - tolerance;
}

std::vector<Vec2> box_footprint(const BodyEstimate& b) {
  return {{b.x_min, b.z_front}, {b.x_max, b.z_front}, {b.x_max, b.z_back}, {b.x_min, b.z_back}};
}

const char* place_check_name(PlaceCheck c) {
  switch (c) {
    case PlaceCheck::kOk:
      return "ok";
    case PlaceCheck::kNotSeen:
      return "not_seen";
    case PlaceCheck::kCovered:
      return "covered";
    case PlaceCheck::kNoSupport:
      return "no_support";
    case PlaceCheck::kWalls:
      return "walls";
    case PlaceCheck::kShelfHeight:
      return "shelf_height";
    case PlaceCheck::kSupportFace:
      return "support_face";
    case PlaceCheck::kOverlap:
      return "overlap";
    case PlaceCheck::kUnseen:
      return "unseen";
  }
  return "?";
}

namespace {

// The candidates' checks of one move, on the estimates (pick_place_candidates' (1)-(3)); the
// first that fails is the answer
struct PlaceJudge {
  const Observation& obs;
  const PickPlaceOptions& options;
  std::vector<BodyEstimate> bodies, obstacles;
  mutable std::map<uint8_t, bool> lift_free_;  // each picked object's lift column seen free?

  PlaceJudge(const Observation& o, const SceneEstimate& est, const PickPlaceOptions& opt)
      : obs(o), options(opt), bodies(estimate_bodies(o, est)) {
    // the seen target as one more body the landing must keep clear of
    obstacles = bodies;
    if (est.target_seen) {
      BodyEstimate t;
      t.x_min = est.target.x_min;
      t.x_max = est.target.x_max;
      t.z_front = est.target.z_front;
      t.z_back = est.target.z_back;
      t.base = 0;
      t.top = obs.target.height;
      obstacles.push_back(t);
    }
  }

  const BodyEstimate* body(uint8_t label) const {
    for (const BodyEstimate& b : bodies)
      if (b.label == label) return &b;
    return nullptr;
  }

  // (1): can b be picked (nothing seen rests on it)?
  PlaceCheck pickable(const BodyEstimate& b) const {
    if (!(b.height() > 0)) return PlaceCheck::kNotSeen;
    for (const BodyEstimate& o : bodies)
      if (seen_resting_on(o, b, options.rest_tolerance)) return PlaceCheck::kCovered;
    return PlaceCheck::kOk;
  }

  // (2) the landing on the estimates: inside the walls, on the support's top face, clear of
  // others
  PlaceCheck lands(const BodyEstimate& placed, const BodyEstimate& picked,
                   const BodyEstimate* support) const {
    const Shelf& shelf = obs.shelf;
    const double c = obs.blade_thickness, m = options.margin;
    if (placed.x_min < -shelf.width / 2 + c || placed.x_max > shelf.width / 2 - c ||
        placed.z_front < 0 || placed.z_back > shelf.depth)
      return PlaceCheck::kWalls;
    if (placed.top > shelf.height) return PlaceCheck::kShelfHeight;
    if (support && (placed.x_min < support->x_min + m || placed.x_max > support->x_max - m ||
                    placed.z_front < support->z_front + m || placed.z_back > support->z_back - m))
      return PlaceCheck::kSupportFace;
    for (const BodyEstimate& o : obstacles) {
      if (o.label == picked.label && o.label != kNoObject) continue;
      if (support && o.label == support->label) continue;
      if (ranges_meet(placed.base, placed.top, o.base, o.top) && boxes_meet(placed, o, m))
        return PlaceCheck::kOverlap;
    }
    return PlaceCheck::kOk;
  }

  // (2) and (3) for b moved by (dx, dz) onto `support` (null: the floor); fills `placed`
  PlaceCheck place(const BodyEstimate& b, double dx, double dz, const BodyEstimate* support,
                   BodyEstimate& placed) const {
    const double base = support ? support->top : 0.0;
    placed = translated(b, dx, dz, base);
    const PlaceCheck l = lands(placed, b, support);
    if (l != PlaceCheck::kOk) return l;
    const std::vector<Vec2> fp = box_footprint(b);
    const std::vector<SweptPiece> sweep = pick_place_sweep(
        {fp.data(), fp.size()}, b.base, b.height(), {dx, dz}, base, obs.shelf, obs.blade_thickness);
    // First the landing slab alone: the lowering column's lowest h (its footprint and base, the
    // picked body's height), where a place behind others is unseen. It lies inside the column,
    // so where it is not seen free neither is the sweep (a ray meeting it meets the column and
    // leaves the column no nearer), and the slab's few rows spare the whole sweep's pixels.
    if (!sweep.empty() && sweep.back().base == base && sweep.back().height > b.height()) {
      std::vector<SweptPiece> slab = {sweep.back()};
      slab[0].height = b.height();
      if (!seen_free(obs, slab)) return PlaceCheck::kUnseen;
    }
    // The lift column (over the pick, the same for every place of the object; the sweep's first
    // piece when the band's top is above the object's top, pick_place_sweep's own test) is
    // tested once per object; seen_free of the sweep is that of each of its pieces.
    std::vector<SweptPiece> rest = sweep;
    const bool has_lift =
        obs.shelf.height - obs.blade_thickness > b.base + b.height() && !sweep.empty();
    if (has_lift) {
      auto it = lift_free_.find(b.label);
      if (it == lift_free_.end())
        it = lift_free_.emplace(b.label, seen_free(obs, {sweep.front()})).first;
      if (!it->second) return PlaceCheck::kUnseen;
      rest.erase(rest.begin());
    }
    return seen_free(obs, rest) ? PlaceCheck::kOk : PlaceCheck::kUnseen;
  }
};

}  // namespace

std::vector<PickPlaceCandidate> pick_place_candidates(const Observation& obs,
                                                      const SceneEstimate& est,
                                                      const PickPlaceOptions& options,
                                                      std::vector<PlaceRejection>* rejected) {
  const PlaceJudge judge(obs, est, options);
  const Shelf& shelf = obs.shelf;
  const double c = obs.blade_thickness, m = options.margin;
  std::vector<PickPlaceCandidate> out;
  for (const BodyEstimate& b : judge.bodies) {
    const PlaceCheck can_pick = judge.pickable(b);
    if (can_pick != PlaceCheck::kOk) {
      if (rejected) rejected->push_back({b.label, kNoObject, 0, 0, can_pick});
      continue;
    }
    const double w = b.x_max - b.x_min, d = b.z_back - b.z_front;
    const double cx = 0.5 * (b.x_min + b.x_max), cz = 0.5 * (b.z_front + b.z_back);
    // one place: the box centred at (x, z) on `support` (null: the floor)
    auto consider = [&](double x, double z, const BodyEstimate* support) {
      PickPlaceCandidate k;
      const PlaceCheck r = judge.place(b, x - cx, z - cz, support, k.placed);
      const uint8_t onto = support ? support->label : kNoObject;
      if (r != PlaceCheck::kOk) {
        if (rejected) rejected->push_back({b.label, onto, x - cx, z - cz, r});
        return;
      }
      k.action.label = b.label;
      k.action.dx = x - cx;
      k.action.dz = z - cz;
      k.action.onto = onto;
      out.push_back(k);
    };
    // floor spots: a grid of box centres over the usable interior
    const double x_lo = -shelf.width / 2 + c + w / 2 + m, x_hi = shelf.width / 2 - c - w / 2 - m;
    const double z_lo = d / 2 + m, z_hi = shelf.depth - d / 2 - m;
    if (x_lo <= x_hi && z_lo <= z_hi) {
      for (int iz = 0; iz < options.floor_z; ++iz)
        for (int ix = 0; ix < options.floor_x; ++ix) {
          const double fx = options.floor_x > 1 ? ix / double(options.floor_x - 1) : 0.5;
          const double fz = options.floor_z > 1 ? iz / double(options.floor_z - 1) : 0.5;
          consider(x_lo + fx * (x_hi - x_lo), z_lo + fz * (z_hi - z_lo), nullptr);
        }
    } else if (rejected) {
      rejected->push_back({b.label, kNoObject, 0, 0, PlaceCheck::kWalls});
    }
    // restacks: centred on another seen object's top
    if (options.restack)
      for (const BodyEstimate& s : judge.bodies) {
        if (s.label == b.label || seen_resting_on(s, b, options.rest_tolerance)) continue;
        consider(0.5 * (s.x_min + s.x_max), 0.5 * (s.z_front + s.z_back), &s);
      }
  }
  return out;
}

PlaceCheck check_pick_place(const Observation& obs, const SceneEstimate& est,
                            const PickPlaceOptions& options, const PickPlaceAction& action) {
  const PlaceJudge judge(obs, est, options);
  const BodyEstimate* b = judge.body(action.label);
  if (!b) return PlaceCheck::kNotSeen;
  const PlaceCheck can_pick = judge.pickable(*b);
  if (can_pick != PlaceCheck::kOk) return can_pick;
  const BodyEstimate* support = nullptr;
  if (action.onto != kNoObject) {
    support = judge.body(action.onto);
    if (!support || support->label == b->label ||
        seen_resting_on(*support, *b, options.rest_tolerance))
      return PlaceCheck::kNoSupport;
  }
  BodyEstimate placed;
  return judge.place(*b, action.dx, action.dz, support, placed);
}

PixelRect for_each_placed_pixel(const Camera& camera, int width, const PickPlaceCandidate& c,
                                const std::function<bool(size_t, int, double)>& visit) {
  const PinholeCamera cam(camera);
  const std::vector<Vec2> fp = box_footprint(c.placed);
  const PolygonView view{fp.data(), fp.size()};
  const Prism prism = make_prism(view, c.placed.height(), c.placed.base);
  const PixelRect r = prism_screen_rect(cam, view, c.placed.height(), c.placed.base);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  for (int u = r.u0; u < r.u1; ++u)
    for (int v = r.v0; v < r.v1; ++v) {
      double dir[3];
      cam.ray_direction(u, v, dir);
      const RaySpan span = ray_prism_span(prism, o, dir);
      if (span.hit() && visit(static_cast<size_t>(v) * width + u, u, span.t_in)) break;
    }
  return r;
}

std::vector<uint8_t> placed_columns(const Observation& obs, const PickPlaceCandidate& c) {
  std::vector<uint8_t> cols(static_cast<size_t>(obs.width()), 0);
  // a column counts at its first pixel where the box is in front of what is seen (or where the
  // picked object is seen now)
  for_each_placed_pixel(obs.camera, obs.width(), c, [&](size_t p, int u, double t_in) {
    const float seen = obs.depth[p];
    if (obs.labels[p] != c.action.label && seen > 0 && !(t_in < seen)) return false;
    cols[static_cast<size_t>(u)] = 1;
    return true;
  });
  return cols;
}

}  // namespace laxray

namespace laxray {

namespace {

bool same_mask(const PickPlaceMemory::Attempt& a, const SceneEstimate& est) {
  const ObjectEstimate* o = est.find(a.action.label);
  return o && o->u_min == a.u_min && o->u_max == a.u_max && o->pixels == a.pixels;
}

// a restack's support still as it was when the attempt was made
bool same_support(const PickPlaceMemory::Attempt& a, const SceneEstimate& est) {
  if (a.action.onto == kNoObject) return false;
  const ObjectEstimate* o = est.find(a.action.onto);
  return o && o->u_min == a.onto_u_min && o->u_max == a.onto_u_max && o->pixels == a.onto_pixels;
}

bool same_action(const PickPlaceAction& a, const PickPlaceAction& b) {
  return a.label == b.label && a.onto == b.onto && a.dx == b.dx && a.dz == b.dz;
}

void put(std::vector<double>& v, const PickPlaceMemory::Attempt& a) {
  v.insert(v.end(), {double(a.action.label), a.action.dx, a.action.dz, double(a.action.onto),
                     double(a.u_min), double(a.u_max), double(a.pixels), double(a.onto_u_min),
                     double(a.onto_u_max), double(a.onto_pixels)});
}

PickPlaceMemory::Attempt take(const std::vector<double>& v, size_t i, const std::string& where) {
  for (size_t k : {0, 3, 4, 5, 6, 7, 8, 9})
    if (!(v[i + k] >= 0 && v[i + k] <= 1e6) || v[i + k] != std::floor(v[i + k]))
      throw Error(where + ": entries 0 and 3 to 9 must be non-negative integers");
  if (v[i] > 255 || v[i + 3] > 255) throw Error(where + ": labels must be in [0, 255]");
  if (!std::isfinite(v[i + 1]) || !std::isfinite(v[i + 2]))
    throw Error(where + ": the translation must be finite");
  PickPlaceMemory::Attempt a;
  a.action.label = static_cast<uint8_t>(v[i]);
  a.action.dx = v[i + 1];
  a.action.dz = v[i + 2];
  a.action.onto = static_cast<uint8_t>(v[i + 3]);
  a.u_min = static_cast<int>(v[i + 4]);
  a.u_max = static_cast<int>(v[i + 5]);
  a.pixels = static_cast<int>(v[i + 6]);
  a.onto_u_min = static_cast<int>(v[i + 7]);
  a.onto_u_max = static_cast<int>(v[i + 8]);
  a.onto_pixels = static_cast<int>(v[i + 9]);
  return a;
}

}  // namespace

void PickPlaceMemory::update(const SceneEstimate& est) {
  if (has_last && same_mask(last, est)) futile.push_back(last);
  has_last = false;
  std::vector<Attempt> kept;
  for (const Attempt& a : futile)
    if (same_mask(a, est) || same_support(a, est)) kept.push_back(a);
  futile = std::move(kept);
}

bool PickPlaceMemory::is_futile(const PickPlaceAction& a, const SceneEstimate& est) const {
  for (const Attempt& f : futile) {
    if (same_action(f.action, a) && same_mask(f, est)) return true;
    if (a.onto != kNoObject && f.action.label == a.label && f.action.onto == a.onto &&
        same_support(f, est))
      return true;
  }
  return false;
}

void PickPlaceMemory::remember(const PickPlaceAction* chosen, const SceneEstimate& est) {
  has_last = false;
  if (!chosen) return;
  const ObjectEstimate* o = est.find(chosen->label);
  if (!o) return;
  has_last = true;
  last = {*chosen, o->u_min, o->u_max, o->pixels, 0, 0, 0};
  if (const ObjectEstimate* s = est.find(chosen->onto)) {
    last.onto_u_min = s->u_min;
    last.onto_u_max = s->u_max;
    last.onto_pixels = s->pixels;
  }
}

void PickPlaceMemory::visit(uint8_t label, const SceneEstimate& est) {
  if (const ObjectEstimate* o = est.find(label))
    visited.push_back({label, 0.5 * (o->x_min + o->x_max), o->z_front});
}

bool PickPlaceMemory::revisits(uint8_t label, double dx, double dz, double radius,
                               const SceneEstimate& est) const {
  if (!(radius > 0)) return false;
  const ObjectEstimate* o = est.find(label);
  if (!o) return false;
  const double x = 0.5 * (o->x_min + o->x_max) + dx, z = o->z_front + dz;
  for (const Visit& v : visited)
    if (v.label == label && std::hypot(v.x - x, v.z - z) < radius) return true;
  return false;
}

void PickPlaceMemory::save(std::map<std::string, std::vector<double>>& state) const {
  std::vector<double> l, f, v;
  if (has_last) put(l, last);
  for (const Attempt& a : futile) put(f, a);
  for (const Visit& x : visited) v.insert(v.end(), {double(x.label), x.x, x.z});
  state["pick_place_last"] = l;
  state["pick_place_futile"] = f;
  state["pick_place_visited"] = v;
}

void PickPlaceMemory::restore(const std::map<std::string, std::vector<double>>& state,
                              const std::string& source) {
  PickPlaceMemory m;
  for (const std::string& k : keys())
    if (!state.count(k)) throw Error(source + ": missing key \"" + k + "\"");
  const std::vector<double>& l = state.at("pick_place_last");
  const std::vector<double>& f = state.at("pick_place_futile");
  if (l.size() != 0 && l.size() != 10)
    throw Error(source + ".pick_place_last: 0 or 10 numbers expected");
  if (f.size() % 10 != 0)
    throw Error(source + ".pick_place_futile: 10 numbers per attempt expected");
  if (l.size() == 10) {
    m.has_last = true;
    m.last = take(l, 0, source + ".pick_place_last");
  }
  for (size_t i = 0; i < f.size(); i += 10)
    m.futile.push_back(take(f, i, source + ".pick_place_futile"));
  const std::vector<double>& v = state.at("pick_place_visited");
  if (v.size() % 3 != 0) throw Error(source + ".pick_place_visited: 3 numbers per place expected");
  for (size_t i = 0; i < v.size(); i += 3) {
    if (!(v[i] >= 0 && v[i] <= 255) || v[i] != std::floor(v[i]))
      throw Error(source + ".pick_place_visited: labels must be integers in [0, 255]");
    if (!std::isfinite(v[i + 1]) || !std::isfinite(v[i + 2]))
      throw Error(source + ".pick_place_visited: places must be finite");
    m.visited.push_back({static_cast<uint8_t>(v[i]), v[i + 1], v[i + 2]});
  }
  *this = std::move(m);
}

const std::vector<std::string>& PickPlaceMemory::keys() {
  static const std::vector<std::string> k = {"pick_place_last", "pick_place_futile",
                                             "pick_place_visited"};
  return k;
}

}  // namespace laxray

namespace laxray {

double pick_place_area_reduction(const ObjectEstimate& picked, const std::vector<uint8_t>& placed,
                                 const std::vector<double>& p) {
  double before = 0, after = 0;
  for (int u = picked.u_min; u <= picked.u_max; ++u)
    if (picked.columns[static_cast<size_t>(u)]) before += p[static_cast<size_t>(u)];
  for (size_t u = 0; u < placed.size() && u < p.size(); ++u)
    if (placed[u]) after += p[u];
  return before - after;
}

}  // namespace laxray
