// The planner's fast seen-free test and pick-and-place trials (SeenFreeField, base/suction.hpp;
// PickPlaceTrials, engine/pick_place.hpp) against the reference ones (seen_free, pick_and_place)
// on generated stacked scenes: every place the stacked optimum tries, on the clean observation
// and on one with dropped pixels.
#include <algorithm>
#include <catch2/catch.hpp>
#include <vector>

#include "hand_scenes.hpp"
#include "laxray/base/suction.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/privileged/optimal.hpp"

using namespace laxray;

namespace {

// a move the stacked optimum tries: object, translation, new support (-1: the floor)
struct Move {
  int object;
  Vec2 t;
  int onto;
};

// every pick-and-place the stacked optimum enumerates (optimal_pick_places' grid of 5 cm and
// every other object's top), for every object but the target, covered or not
std::vector<Move> optimum_moves(const SceneModel& m, const SceneState& s) {
  std::vector<Move> out;
  const Box2 in = shelf_interior(m.shelf);
  const double g = 0.05;
  for (size_t i = 0; i < m.object_count(); ++i) {
    if (static_cast<int>(i) == m.target) continue;
    for (double z = in.min_z + g / 2; z < in.max_z; z += g)
      for (double x = in.min_x + g / 2; x < in.max_x; x += g)
        out.push_back({static_cast<int>(i), {x - s.x[i], z - s.z[i]}, -1});
    const std::vector<Vec2> fp = world_footprint(m, s, i);
    const Box2 b = polygon_bounds({fp.data(), fp.size()});
    for (size_t j = 0; j < m.object_count(); ++j) {
      if (j == i || static_cast<int>(j) == m.target) continue;
      const std::vector<Vec2> top = world_footprint(m, s, j);
      const Box2 c = polygon_bounds({top.data(), top.size()});
      out.push_back({static_cast<int>(i),
                     {(c.min_x + c.max_x) / 2 - (b.min_x + b.max_x) / 2,
                      (c.min_z + c.max_z) / 2 - (b.min_z + b.max_z) / 2},
                     static_cast<int>(j)});
    }
  }
  return out;
}

std::vector<Scene> stacked_scenes() {
  std::vector<Scene> out;
  GeneratorConfig g;
  g.stacked = true;
  for (int occluders : {2, 3, 5, 8, 11, 15}) {
    g.occluders = occluders;
    out.push_back(generate_scene(g, 100 + static_cast<uint64_t>(occluders)));
  }
  return out;
}

}  // namespace

TEST_CASE("SeenFreeField answers as seen_free on every place the stacked optimum tries",
          "[suction]") {
  int agree = 0, free = 0, unseen = 0, free_pieces = 0, unseen_pieces = 0;
  for (const Scene& scene : stacked_scenes()) {
    const SceneModel& m = scene.model;
    const Observation clean = test::observe(scene);
    // the same with every 23rd pixel's depth missing: pieces over them are never seen free
    Observation dropped = clean;
    for (size_t p = 0; p < dropped.depth.size(); p += 23) dropped.depth[p] = 0;
    const PixelRays rays(m.camera);
    for (const Observation* obs : {&clean, static_cast<const Observation*>(&dropped)}) {
      const SeenFreeField field(rays, *obs);
      const std::vector<Move> moves = optimum_moves(m, scene.state);
      // the clean observation: every move; the dropped one: every 4th (the reference is slow)
      const size_t step = obs == &clean ? 1 : 4;
      for (size_t k = 0; k < moves.size(); k += step) {
        const Move& mv = moves[k];
        const size_t i = static_cast<size_t>(mv.object);
        const std::vector<SweptPiece> sweep =
            true_pick_place_sweep(m, scene.state, mv.object, mv.t, mv.onto);
        const SweptPiece body{world_footprint(m, scene.state, i), base_height(m, scene.state, i),
                              m.height[i]};
        const uint8_t label = seg_id_of_object(mv.object);
        const bool reference = seen_free(*obs, sweep, body, label);
        const bool fast = field.seen_free(sweep, body, label);
        CHECK(fast == reference);
        CHECK(field.seen_free(sweep) == seen_free(*obs, sweep));
        agree += fast == reference;
        (reference ? free : unseen) += 1;
        // and each piece alone (most sweeps fail on one piece; the others are tested here)
        for (const SweptPiece& piece : sweep) {
          const std::vector<SweptPiece> one{piece};
          const bool alone = seen_free(*obs, one, body, label);
          CHECK(field.seen_free(one, body, label) == alone);
          (alone ? free_pieces : unseen_pieces) += 1;
        }
      }
      // the memo answered the lift columns the places of one object share
      CHECK(field.memo().pieces_remembered() > 0);
    }
  }
  // both answers occur often, so the comparison can fail either way
  INFO("sweeps free " << free << ", unseen " << unseen << "; pieces free " << free_pieces
                      << ", unseen " << unseen_pieces);
  CHECK(free > 100);
  CHECK(unseen > 100);
  CHECK(free_pieces > 1000);
  CHECK(unseen_pieces > 1000);
  CHECK(agree == free + unseen);
}

TEST_CASE("PickPlaceTrials places exactly what pick_and_place places, with the same state",
          "[suction]") {
  int placed = 0, refused = 0;
  for (const Scene& scene : stacked_scenes()) {
    const SceneModel& m = scene.model;
    const Observation obs = test::observe(scene);
    const PixelRays rays(m.camera);
    const SeenFreeField field(rays, obs);
    const PickPlaceTrials trials(m, scene.state, field);
    for (const Move& mv : optimum_moves(m, scene.state)) {
      SceneState reference = scene.state;
      const bool expected = pick_and_place(m, reference, mv.object, mv.t, mv.onto, obs).outcome ==
                            PickPlaceResult::Outcome::kPlaced;
      SceneState fast;
      const bool got = trials.placed(mv.object, mv.t, mv.onto, fast);
      CHECK(got == expected);
      if (got && expected) {
        CHECK(fast.x == reference.x);
        CHECK(fast.z == reference.z);
        CHECK(fast.yaw == reference.yaw);
        CHECK(fast.support == reference.support);
      }
      (expected ? placed : refused) += 1;
    }
    // the optimum's own list is the placed ones, in its order
    const std::vector<OptimalPush> listed = optimal_pick_places(m, scene.state, obs, {});
    size_t k = 0;
    for (const Move& mv : optimum_moves(m, scene.state)) {
      // (the optimum picks only objects the observation shows)
      const uint8_t label = seg_id_of_object(mv.object);
      if (std::find(obs.labels.begin(), obs.labels.end(), label) == obs.labels.end()) continue;
      SceneState s = scene.state;
      if (pick_and_place(m, s, mv.object, mv.t, mv.onto, obs).outcome !=
          PickPlaceResult::Outcome::kPlaced)
        continue;
      REQUIRE(k < listed.size());
      CHECK(listed[k].object == mv.object);
      CHECK(listed[k].pick_place.dx == mv.t.x);
      CHECK(listed[k].pick_place.dz == mv.t.z);
      CHECK(listed[k].onto == mv.onto);
      ++k;
    }
    CHECK(k == listed.size());
  }
  CHECK(placed > 50);
  CHECK(refused > 50);
}

TEST_CASE("SeenFreeField refuses the rays of another camera", "[suction]") {
  GeneratorConfig g;
  g.stacked = true;
  g.occluders = 5;
  const Scene scene = generate_scene(g, 7);
  const Observation obs = test::observe(scene);
  Camera other = scene.model.camera;
  other.pitch_deg += 1;
  const PixelRays rays(other);
  CHECK_THROWS(SeenFreeField(rays, obs));
}
