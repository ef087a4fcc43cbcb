// 1D occupancy distributions (paper §IV-B): the column collapse P(x), the history encoding
// P'_t = min(P_t, P'_{t-1}) and the entropy, against hand-computed values.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "laxray/perception/distribution.hpp"

using namespace laxray;

TEST_CASE("distribution: collapse sums each column over the rows") {
  // 3 rows x 4 columns
  const std::vector<double> p2d = {0.1, 0.0, 0.2, 0.0,  //
                                   0.0, 0.0, 0.1, 0.1,  //
                                   0.3, 0.0, 0.1, 0.1};
  const std::vector<double> p = collapse_columns(p2d, 4, 3);
  REQUIRE(p.size() == 4);
  CHECK(p[0] == Approx(0.4).epsilon(1e-12));
  CHECK(p[1] == 0.0);
  CHECK(p[2] == Approx(0.4).epsilon(1e-12));
  CHECK(p[3] == Approx(0.2).epsilon(1e-12));
  double total = 0;
  for (double v : p) total += v;
  CHECK(total == Approx(1).margin(1e-12));
  CHECK(collapse_columns({}, 0, 0).empty());
  CHECK(collapse_columns({}, 3, 0) == std::vector<double>(3, 0.0));
}

TEST_CASE("distribution: entropy of hand-computed cases") {
  // uniform over k columns -> log k, whatever the number of empty columns around them
  for (int k = 1; k <= 64; k *= 2) {
    std::vector<double> p(300, 0.0);
    for (int i = 0; i < k; ++i) p[static_cast<size_t>(50 + 3 * i)] = 1.0 / k;
    CHECK(entropy(p) == Approx(std::log(k)).margin(1e-12));
  }
  // a point mass has none; an empty or all-zero distribution has none
  CHECK(entropy({0, 0, 1, 0}) == 0);
  CHECK(entropy({}) == 0);
  CHECK(entropy({0, 0, 0}) == 0);
  // unnormalised input is normalised first
  CHECK(entropy({2, 2}) == Approx(std::log(2)).epsilon(1e-12));
  CHECK(entropy({0.1, 0.1, 0.1}) == Approx(std::log(3)).epsilon(1e-12));
  // (1/2, 1/4, 1/4) -> 1.5 log 2
  CHECK(entropy({0.5, 0.25, 0.25}) == Approx(1.5 * std::log(2)).epsilon(1e-12));
  // two columns p, 1 - p
  const double q = 0.2;
  CHECK(entropy({q, 1 - q}) == Approx(-q * std::log(q) - (1 - q) * std::log(1 - q)).epsilon(1e-12));
}

TEST_CASE("distribution: history encoding never increases mass at a column") {
  // first step: P'_t = P_t
  const std::vector<double> p1 = {0.0, 0.25, 0.5, 0.25};
  CHECK(history_update({}, p1) == p1);
  // elementwise minimum, left unnormalised
  const std::vector<double> p2 = {0.5, 0.5, 0.0, 0.0};
  const std::vector<double> h = history_update(p1, p2);
  CHECK(h == std::vector<double>{0.0, 0.25, 0.0, 0.0});
  // history and present disagree everywhere: restart from the present
  CHECK(history_update({1.0, 0.0}, {0.0, 1.0}) == std::vector<double>{0.0, 1.0});

  // random sequences: each step is at most both the previous encoding and the present, and
  // (while there is mass left) its total is at most 1
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int run = 0; run < 50; ++run) {
    std::vector<double> prev;
    for (int t = 0; t < 8; ++t) {
      std::vector<double> cur(32);
      double total = 0;
      for (double& v : cur) total += v = unit(rng) < 0.3 ? 0 : unit(rng);
      if (total == 0) continue;
      for (double& v : cur) v /= total;
      const std::vector<double> next = history_update(prev, cur);
      REQUIRE(next.size() == cur.size());
      double mass = 0, prev_mass = 0;
      bool restarted = false;
      for (double v : prev) prev_mass += v;
      for (size_t i = 0; i < cur.size(); ++i) {
        CHECK(next[i] >= 0);
        CHECK(next[i] <= cur[i]);
        mass += next[i];
      }
      if (!prev.empty()) {
        double overlap = 0;
        for (size_t i = 0; i < cur.size(); ++i) overlap += std::min(prev[i], cur[i]);
        restarted = overlap == 0;
        if (!restarted)
          for (size_t i = 0; i < cur.size(); ++i) CHECK(next[i] <= prev[i]);
        else
          CHECK(next == cur);
        if (!restarted) CHECK(mass <= prev_mass + 1e-12);
      }
      CHECK(mass <= 1 + 1e-12);
      prev = next;
    }
  }
}
