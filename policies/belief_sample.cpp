// Belief's samples (belief.hpp): whole shelves drawn from one observation.
#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/policies/belief.hpp"
#include "laxray/policies/lookahead.hpp"

namespace laxray {

int BeliefSample::object_of_label(uint8_t l) const {
  if (l == kNoObject) return -1;
  for (size_t i = 0; i < label.size(); ++i)
    if (label[i] == l) return static_cast<int>(i);
  return -1;
}

bool prism_hidden(const Observation& obs, PolygonView fp, double height, double tolerance) {
  const PinholeCamera cam(obs.camera);
  const Prism prism = make_prism(fp, height);
  const PixelRect r = prism_screen_rect(cam, fp, height);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  const int W = obs.width();
  // a coarse pass first: a prism in view fails on one of its pixels, usually found early
  for (int stride : {4, 1})
    for (int v = r.v0; v < r.v1; v += stride)
      for (int u = r.u0; u < r.u1; u += stride) {
        if (stride == 1 && u % 4 == r.u0 % 4 && (v - r.v0) % 4 == 0) continue;  // done
        double d[3];
        cam.ray_direction(u, v, d);
        const double t = ray_prism_entry(prism, o, d);
        if (!(t < kInf)) continue;
        const float seen = obs.depth[static_cast<size_t>(v) * W + u];
        if (seen > 0 && t < static_cast<double>(seen) - tolerance) return false;
      }
  return true;
}

namespace {

// squash a footprint towards its front (smallest z) by `factor` in (0, 1]: an affine map, so it
// stays convex and counter-clockwise
void squash_back(Vec2* v, size_t n, double factor) {
  double front = kInf;
  for (size_t k = 0; k < n; ++k) front = std::min(front, v[k].z);
  for (size_t k = 0; k < n; ++k) v[k].z = front + factor * (v[k].z - front);
}

// A seen object's footprint: the convex hull of its seen front outline (per column of its mask,
// the nearest back-projected point; at most `points` columns, evenly spread) and of that outline
// mirrored about the mid-depth z_front + width / 2: a flat front gives a box as deep as wide, a
// round front a circle. Then clipped back to est.z_back (clip_depths) by squashing.
struct SeenShape {
  std::vector<Vec2> footprint;
  double height = 0;
  uint8_t label = kNoObject;
  double z_back = 0;  // clip_depths' back (est.z_back)
  // occluded_sides: how far (m, at the object's front) it may continue hidden to the left and
  // to the right, behind a nearer object next to its mask (0: its side is seen or open)
  double hidden_left = 0, hidden_right = 0;
};

// the columns next to an object's mask (from column `from`, stepping `step`) whose pixels on
// the object's rows all lie nearer than its front (another object in front): how many
int occluded_run(const Observation& obs, int from, int step, int v0, int v1, double front_depth,
                 uint8_t label) {
  const int W = obs.width();
  int n = 0;
  for (int u = from; u >= 0 && u < W; u += step, ++n) {
    int nearer = 0, rows = 0;
    for (int v = v0; v <= v1; ++v) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (obs.labels[p] == label) return n;  // the object itself again
      ++rows;
      nearer += obs.depth[p] > 0 && obs.depth[p] < front_depth - 0.005 ? 1 : 0;
    }
    if (rows == 0 || nearer * 2 < rows) break;
  }
  return n;
}

std::vector<SeenShape> seen_shapes(const Observation& obs, const SceneEstimate& est,
                                   double largest_width) {
  const int W = obs.width(), H = obs.height();
  const PinholeCamera cam(obs.camera);
  std::vector<int> row_min(est.objects.size(), H), row_max(est.objects.size(), -1);
  // per object, per column: the nearest seen point (x, z)
  std::vector<int> index_of(256, -1);
  for (size_t k = 0; k < est.objects.size(); ++k)
    index_of[est.objects[k].label] = static_cast<int>(k);
  std::vector<Vec2> nearest(est.objects.size() * static_cast<size_t>(W), Vec2{0, kInf});
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      const int k = index_of[obs.labels[p]];
      if (k < 0 || !(obs.depth[p] > 0)) continue;
      row_min[k] = std::min(row_min[k], v);
      row_max[k] = std::max(row_max[k], v);
      double w[3];
      cam.back_project(u, v, obs.depth[p], w);
      Vec2& best = nearest[static_cast<size_t>(k) * W + u];
      if (w[2] < best.z) best = {w[0], w[2]};
    }
  std::vector<SeenShape> out;
  constexpr int kPoints = 9;
  for (size_t k = 0; k < est.objects.size(); ++k) {
    const ObjectEstimate& o = est.objects[k];
    std::vector<Vec2> front;
    const Vec2* col = &nearest[k * static_cast<size_t>(W)];
    std::vector<int> cols;
    for (int u = o.u_min; u <= o.u_max; ++u)
      if (col[u].z < kInf) cols.push_back(u);
    if (cols.empty()) continue;
    for (int j = 0; j < kPoints; ++j) {
      const size_t at = cols.size() == 1 ? 0 : (cols.size() - 1) * j / (kPoints - 1);
      front.push_back(col[cols[at]]);
    }
    double x0 = kInf, x1 = -kInf, z0 = kInf;
    for (const Vec2& p : front) {
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      z0 = std::min(z0, p.z);
    }
    const double width = std::max(x1 - x0, 0.005);
    const double mid = z0 + 0.5 * width;
    std::vector<Vec2> pts = front;
    for (const Vec2& p : front) pts.push_back({p.x, 2 * mid - p.z});
    // a thin sliver (one column, or a flat front seen edge-on) gets the estimate's box
    std::vector<Vec2> hull = convex_hull(pts);
    if (hull.size() < 3 || polygon_area({hull.data(), hull.size()}) < 1e-6)
      hull = {{x0, z0}, {x0 + width, z0}, {x0 + width, z0 + width}, {x0, z0 + width}};
    // clip_depths' back: squash so that the farthest point is there
    double zmax = -kInf;
    for (const Vec2& p : hull) zmax = std::max(zmax, p.z);
    const double back = std::min(zmax, std::max(o.z_back, z0 + 0.005));
    if (zmax > back) squash_back(hull.data(), hull.size(), (back - z0) / (zmax - z0));
    SeenShape s;
    s.footprint = std::move(hull);
    s.height = std::max(o.y_max, 0.01);
    s.label = o.label;
    s.z_back = o.z_back;
    if (largest_width > width && row_max[k] >= row_min[k]) {
      // the lateral size of a column at the object's front depth
      double a[3], b[3];
      const int vm = (row_min[k] + row_max[k]) / 2;
      cam.back_project(o.u_min, vm, o.z_front_depth, a);
      cam.back_project(o.u_max + 1, vm, o.z_front_depth, b);
      const double per_column = std::abs(b[0] - a[0]) / (o.u_max + 1 - o.u_min);
      const double room = largest_width - width;
      s.hidden_left =
          std::min(room, per_column * occluded_run(obs, o.u_min - 1, -1, row_min[k], row_max[k],
                                                   o.z_front_depth, o.label));
      s.hidden_right =
          std::min(room, per_column * occluded_run(obs, o.u_max + 1, 1, row_min[k], row_max[k],
                                                   o.z_front_depth, o.label));
    }
    out.push_back(std::move(s));
  }
  // seen objects whose estimates overlap: the one with the nearer front is squashed back
  for (int pass = 0; pass < 8; ++pass) {
    bool any = false;
    for (size_t a = 0; a < out.size(); ++a)
      for (size_t b = 0; b < out.size(); ++b) {
        if (a == b) continue;
        PolygonView pa{out[a].footprint.data(), out[a].footprint.size()};
        PolygonView pb{out[b].footprint.data(), out[b].footprint.size()};
        if (polygon_bounds(pa).min_z > polygon_bounds(pb).min_z || !polygons_overlap(pa, pb))
          continue;
        squash_back(out[a].footprint.data(), out[a].footprint.size(), 0.7);
        any = true;
      }
    if (!any) break;
  }
  return out;
}

// occluded_sides: a seen footprint continued behind the nearer objects beside it, `left` and
// `right` m further, and as much deeper (the families' objects are as deep as wide): an
// affine stretch (convex stays convex), clipped at clip_depths' back, and undone when it would
// overlap an object already placed in the sample
void widen_hidden_sides(std::vector<Vec2>& f, const SeenShape& s, double left, double right,
                        const std::vector<std::vector<Vec2>>& placed) {
  const Box2 b = polygon_bounds({f.data(), f.size()});
  const double w = std::max(b.max_x - b.min_x, 1e-6), d = std::max(b.max_z - b.min_z, 1e-6);
  std::vector<Vec2> g = f;
  for (Vec2& p : g) {
    p.x = b.min_x - left + (p.x - b.min_x) * (w + left + right) / w;
    p.z = b.min_z + (p.z - b.min_z) * (d + left + right) / d;
  }
  const double zmax = b.min_z + d + left + right;
  const double back = std::min(zmax, std::max(s.z_back, b.min_z + 0.005));
  if (zmax > back) squash_back(g.data(), g.size(), (back - b.min_z) / (zmax - b.min_z));
  for (const std::vector<Vec2>& q : placed)
    if (polygons_overlap({g.data(), g.size()}, {q.data(), q.size()})) return;
  f = std::move(g);
}

// Squash f's back towards its front (6 times at most) until it is off p; false where it still
// overlaps p. The samples' seen objects give way to their target and hidden objects this way.
bool squash_off(std::vector<Vec2>& f, PolygonView p) {
  for (int squash = 0; squash < 6 && polygons_overlap({f.data(), f.size()}, p); ++squash)
    squash_back(f.data(), f.size(), 0.6);
  return !polygons_overlap({f.data(), f.size()}, p);
}

// Append the seen shapes (footprint, height, label) squashed off the target p, each first
// passed to `widen` (which may read the polygons appended so far); false where one stays on p.
template <class Widen>
bool add_seen_shapes(const std::vector<SeenShape>& seen, PolygonView p, Widen widen,
                     std::vector<std::vector<Vec2>>& polys, std::vector<double>& heights,
                     std::vector<uint8_t>& labels) {
  for (const SeenShape& s : seen) {
    std::vector<Vec2> f = s.footprint;
    widen(f, s);
    if (!squash_off(f, p)) return false;
    polys.push_back(std::move(f));
    heights.push_back(s.height);
    labels.push_back(s.label);
  }
  return true;
}

// a sample's objects from their polygons, heights and labels, in that order
void set_objects(BeliefSample& sample, const std::vector<std::vector<Vec2>>& polys,
                 std::vector<double> heights, std::vector<uint8_t> labels) {
  for (const std::vector<Vec2>& poly : polys) {
    sample.offset.push_back(static_cast<uint32_t>(sample.world.size()));
    sample.count.push_back(static_cast<uint32_t>(poly.size()));
    sample.world.insert(sample.world.end(), poly.begin(), poly.end());
  }
  sample.height = std::move(heights);
  sample.label = std::move(labels);
}

}  // namespace

std::vector<BeliefSample> sample_shelves(const Observation& obs, const SceneEstimate& est,
                                         const SilhouetteCache& cache,
                                         const std::vector<double>& pose_weights,
                                         const BeliefOptions& options, int first) {
  const double largest_width =
      options.occluded_sides
          ? std::max(options.prior.cuboid_side_max, 2 * options.prior.cylinder_radius_max)
          : 0.0;
  const std::vector<SeenShape> seen = seen_shapes(obs, est, largest_width);
  // the poses' cumulative weights
  std::vector<double> cumulative(pose_weights.size());
  double total = 0;
  for (size_t i = 0; i < pose_weights.size(); ++i) cumulative[i] = total += pose_weights[i];
  std::vector<BeliefSample> out;
  if (!(total > 0)) return out;
  const Box2 inside{-0.5 * obs.shelf.width, 0.0, 0.5 * obs.shelf.width, obs.shelf.depth};
  const std::vector<Vec2> target_local = box_footprint(obs.target.width, obs.target.depth);
  const ObservationKey images = observation_key(obs);
  const uint64_t key = images.a ^ mix64(images.b);
  for (int k = std::max(first, 0); k < options.samples; ++k) {
    Rng rng(stream_key(options.seed, {key, static_cast<uint64_t>(k)}));
    std::vector<std::vector<Vec2>> polys;
    std::vector<double> heights;
    std::vector<uint8_t> labels;
    int pose = -1;
    // a pose, and the seen objects squashed off the target there (a few poses tried)
    for (int attempt = 0; attempt < 8 && pose < 0; ++attempt) {
      const double r = rng.uniform() * total;
      const int candidate = static_cast<int>(std::min<size_t>(
          std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(),
          cumulative.size() - 1));
      const TargetPose tp = grid_pose(cache.grid(), obs.shelf, obs.target, candidate);
      std::vector<Vec2> target =
          place_footprint({target_local.data(), target_local.size()}, tp.x, tp.z, tp.yaw);
      const PolygonView pt{target.data(), target.size()};
      polys.clear();
      heights.clear();
      labels.clear();
      const auto widen = [&](std::vector<Vec2>& f, const SeenShape& s) {
        if (options.occluded_sides && (s.hidden_left > 0 || s.hidden_right > 0))
          widen_hidden_sides(f, s, rng.uniform(0, s.hidden_left), rng.uniform(0, s.hidden_right),
                             polys);
      };
      if (!add_seen_shapes(seen, pt, widen, polys, heights, labels)) continue;
      polys.push_back(std::move(target));
      heights.push_back(obs.target.height);
      labels.push_back(kNoObject);
      pose = candidate;
    }
    if (pose < 0) continue;
    BeliefSample sample;
    sample.pose = pose;
    sample.target = static_cast<int>(polys.size()) - 1;
    // hidden occluders: the generator's prior, where nothing of them would be seen
    const int hidden = static_cast<int>(rng.uniform_int(0, options.hidden_max));
    for (int h = 0; h < hidden; ++h) {
      const bool cylinder = rng.uniform() < options.prior.cylinder_probability;
      std::vector<Vec2> local;
      double height;
      if (cylinder) {
        const double r =
            rng.uniform(options.prior.cylinder_radius_min, options.prior.cylinder_radius_max);
        height = rng.uniform(options.prior.cylinder_height_min, options.prior.cylinder_height_max);
        local = regular_polygon_footprint(r, options.prior.cylinder_sides);
      } else {
        const double a = rng.uniform(options.prior.cuboid_side_min, options.prior.cuboid_side_max);
        height = options.prior.cuboid_height;
        local = box_footprint(a, a);
      }
      const Box2 lb = polygon_bounds({local.data(), local.size()});
      const double x_lo = inside.min_x + obs.blade_thickness - lb.min_x;
      const double x_hi = inside.max_x - obs.blade_thickness - lb.max_x;
      const double z_lo = inside.min_z - lb.min_z, z_hi = inside.max_z - lb.max_z;
      if (!(x_hi > x_lo) || !(z_hi > z_lo)) continue;
      for (int t = 0; t < options.placement_tries; ++t) {
        const double x = rng.uniform(x_lo, x_hi), z = rng.uniform(z_lo, z_hi);
        std::vector<Vec2> f = place_footprint({local.data(), local.size()}, x, z, 0.0);
        const PolygonView pf{f.data(), f.size()};
        bool free = true;
        for (const std::vector<Vec2>& q : polys)
          free = free && !polygons_overlap(pf, {q.data(), q.size()});
        if (!free || !prism_hidden(obs, pf, height, options.depth_tolerance)) continue;
        polys.push_back(std::move(f));
        heights.push_back(height);
        labels.push_back(kNoObject);
        ++sample.hidden;
        break;
      }
    }
    set_objects(sample, polys, std::move(heights), std::move(labels));
    out.push_back(std::move(sample));
  }
  return out;
}

std::vector<BeliefSample> refit_particles(const Observation& obs, const SceneEstimate& est,
                                          const std::vector<BeliefSample>& survivors) {
  const std::vector<SeenShape> seen = seen_shapes(obs, est, 0.0);
  std::vector<char> shown(256, 0);
  for (const SeenShape& s : seen) shown[s.label] = 1;
  std::vector<BeliefSample> out;
  for (const BeliefSample& p : survivors) {
    const PolygonView pt = p.polygon(static_cast<size_t>(p.target));
    // the new observation's fits, squashed off the particle's target (as sample_shelves does)
    std::vector<std::vector<Vec2>> polys;
    std::vector<double> heights;
    std::vector<uint8_t> labels;
    const auto as_fitted = [](std::vector<Vec2>&, const SeenShape&) {};
    if (!add_seen_shapes(seen, pt, as_fitted, polys, heights, labels)) continue;
    const size_t fits = polys.size();
    polys.emplace_back(pt.v, pt.v + pt.n);
    heights.push_back(p.height[static_cast<size_t>(p.target)]);
    labels.push_back(kNoObject);
    BeliefSample q;
    q.pose = p.pose;
    q.target = static_cast<int>(fits);
    // what the particle holds unseen: its hidden objects, and the labelled ones no longer shown;
    // a fit whose estimated back reaches one is squashed back off it (its front is what is seen)
    for (size_t i = 0; i < p.object_count(); ++i) {
      if (static_cast<int>(i) == p.target || (p.label[i] != kNoObject && shown[p.label[i]]))
        continue;
      const PolygonView ph = p.polygon(i);
      bool clear = true;
      for (size_t j = 0; j < fits && clear; ++j) {
        clear = squash_off(polys[j], ph);
      }
      // still overlapping a fit's front: the observation now shows this object as that one
      if (!clear) continue;
      polys.emplace_back(ph.v, ph.v + ph.n);
      heights.push_back(p.height[i]);
      labels.push_back(kNoObject);
      ++q.hidden;
    }
    set_objects(q, polys, std::move(heights), std::move(labels));
    out.push_back(std::move(q));
  }
  return out;
}

}  // namespace laxray
