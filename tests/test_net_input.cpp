// The learned perception's reduction of an observation to the network's input size, and back.
#include <catch2/catch.hpp>
#include <numeric>

#include "laxray/base/error.hpp"
#include "laxray/perception/net_input.hpp"

using namespace laxray;

namespace {

// a 4 x 4 observation: depth rows as given, the target seen at pixel (row 3, column 0)
Observation small_observation() {
  Observation obs;
  obs.camera.width = obs.camera.height = 4;
  obs.depth = {0.5f, 0.7f, 0.0f, 0.0f,  //
               0.6f, 0.4f, 0.0f, 0.0f,  //
               1.0f, 1.0f, 0.9f, 0.8f,  //
               1.0f, 1.0f, 0.0f, 0.95f};
  obs.target_mask.assign(16, 0);
  obs.target_mask[12] = 1;
  obs.labels.assign(16, kNoObject);
  return obs;
}

}  // namespace

TEST_CASE("net_input keeps each block's nearest valid depth and any seen target", "[net_input]") {
  const std::vector<float> in = net_input(small_observation(), 2, 2);
  REQUIRE(in.size() == 2u * 4);
  // depth plane: nearest non-missing per 2 x 2 block; an all-missing block stays 0
  CHECK(in[0] == 0.4f);
  CHECK(in[1] == 0.0f);
  CHECK(in[2] == 1.0f);
  CHECK(in[3] == 0.8f);
  // mask plane: only the bottom-left block holds a target pixel
  CHECK(std::vector<float>(in.begin() + 4, in.end()) == std::vector<float>{0, 0, 1, 0});
  // the identity size is the observation itself
  const std::vector<float> same = net_input(small_observation(), 4, 4);
  CHECK(std::vector<float>(same.begin(), same.begin() + 16) == small_observation().depth);
  CHECK_THROWS_AS(net_input(small_observation(), 8, 8), Error);
}

TEST_CASE("reduce_sum and expand_blocks preserve mass and invert each other", "[net_input]") {
  // uneven blocks too: 5 -> 2 columns gives blocks of 2 and 3
  std::vector<double> map(5 * 3);
  std::iota(map.begin(), map.end(), 1.0);
  const std::vector<double> r = reduce_sum(map, 5, 3, 2, 1);
  REQUIRE(r.size() == 2u);
  // columns 0-1 and 2-4 of all three rows
  CHECK(r[0] == Approx(1 + 2 + 6 + 7 + 11 + 12));
  CHECK(r[1] == Approx(3 + 4 + 5 + 8 + 9 + 10 + 13 + 14 + 15));
  CHECK(r[0] + r[1] == Approx(std::accumulate(map.begin(), map.end(), 0.0)));

  const std::vector<float> coarse = {6.0f, 9.0f};
  const std::vector<double> fine = expand_blocks(coarse, 2, 1, 5, 3);
  CHECK(fine[0] == Approx(1.0));   // 6 over a 2 x 3 block
  CHECK(fine[14] == Approx(1.0));  // 9 over a 3 x 3 block
  const std::vector<double> back = reduce_sum(fine, 5, 3, 2, 1);
  CHECK(back[0] == Approx(6.0));
  CHECK(back[1] == Approx(9.0));
}
