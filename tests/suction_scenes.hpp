#pragma once
// The hand-made stacked scene of the suction tool's tests (test_suction.cpp,
// test_suction_sweep.cpp, test_stacked_policies.cpp): the stacked protocol's camera and a base box
// carrying a cube beside a tall box that hides the target.
#include <cstdint>

#include "laxray/base/camera.hpp"
#include "laxray/engine/scene.hpp"
#include "tests/hand_scenes.hpp"

namespace laxray::test {

// the stacked protocol's camera: above the stacks, looking down into the shelf
inline Camera stacked_camera() {
  Camera c;
  c.position = {0.0, 0.34, -0.45};
  c.pitch_deg = 20;
  return c;
}

// objects 0: a 0.20 x 0.10 base box (top at 0.10), 1: a 0.08 cube on it, 2: a 0.20 tall box at
// the back right hiding 3: the target behind it
inline Builder stacked_scene() {
  Builder b;
  b.scene.model.camera = stacked_camera();
  b.box(-0.20, 0.00, 0.15, 0.10);
  b.on(0, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);
  b.add(ObjectKind::kCuboid, box_footprint(0.14, 0.06), 0.15, 0.36, 0.20);
  b.target(0.15, 0.45);
  validate_scene(b.scene);
  return b;
}

// the label the observation shows object `object` with
inline uint8_t label_of(int object) {
  return seg_id_of_object(object);
}

}  // namespace laxray::test
