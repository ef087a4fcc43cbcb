#pragma once
// The empty shelf's depth image of an observation's set-up (camera and shelf), computed once per
// set-up: whoever reads it repeatedly (Unveil's search, Gupta-2013's hidden depth, the spurious
// perception errors) keeps one.
#include <vector>

#include "laxray/base/observation.hpp"

namespace laxray {

class EmptyDepthCache {
 public:
  // empty_shelf_depth(obs.camera, obs.shelf), (height x width); recomputed when the set-up changes
  const std::vector<float>& of(const Observation& obs) {
    if (depth_.empty() || !(obs.camera == camera_) || !(obs.shelf == shelf_)) {
      depth_ = empty_shelf_depth(obs.camera, obs.shelf);
      camera_ = obs.camera;
      shelf_ = obs.shelf;
    }
    return depth_;
  }

 private:
  std::vector<float> depth_;
  Camera camera_;
  Shelf shelf_;
};

}  // namespace laxray
