#pragma once
// Belief's exact search on one sample (`belief.search = exact`, docs/belief.md), on the pieces of
// belief_search.hpp. Internal to the belief policy.
#include <cstdint>
#include <cstring>
#include <unordered_set>
#include <vector>

#include "laxray/base/hash.hpp"
#include "laxray/policies/belief_search.hpp"

namespace laxray::belief_detail {

// The exact search of one sample: breadth first over its states (each object's x offset from the
// sample's layout, memoised by those bits), from every first push at once. A state carries a bit
// per first push that reaches it, set only where that push's plans first reach it (breadth first,
// so at their fewest pushes): a push's value is then the depth of the first revealing state that
// carries its bit. Actions at a state beyond the first: the sample's edge pushes (to contact, and
// half), and every seen object pushed either way by each push-grid distance (the optimum's action
// set, privileged/optimal.hpp, less the candidates of observations a sample does not render). The
// optimum's admissible bound: a child is tested for visibility only if its push moved the target
// or an object in front of it; and a level is first expanded with the pushes that may do so, the
// rest only if none revealed (the last level needs no others).
class ExactSearch {
 public:
  ExactSearch(SampleSearch& look, const std::vector<double>& grid, int depth_limit, long max_states,
              bool resolve_all = false)
      : look_(look),
        s_(look.s),
        n_(look.s.object_count()),
        grid_(grid),
        limit_(depth_limit),
        cap_(max_states),
        all_(resolve_all),
        set_(256, Hash{this}, Equal{this}) {}

  // each first push's value (pushes to reveal, itself included) from the root children's offsets
  // (`first`, one offset vector each); false when the search gave up (the cap, or no plan within
  // the depth limit): the caller scores this sample otherwise. With `resolve_all` the search goes
  // on past the sample's best until every first push is resolved or the depth limit is passed;
  // the unresolved ones get the depth limit plus one (or, at the cap, the depth they reached),
  // both lower bounds; false only when no first push reveals within the limit, or at the cap
  // before any did.
  bool run(const std::vector<std::vector<double>>& first, std::vector<double>& values);

  long states() const { return static_cast<long>(size()); }
  // did the last run stop at the cap on states (rather than finding no plan within the limit)?
  bool capped() const { return capped_; }

 private:
  struct Hash {
    const ExactSearch* e;
    size_t operator()(uint32_t s) const {
      return static_cast<size_t>(position_hash(e->dx(s), e->n_));
    }
  };
  struct Equal {
    const ExactSearch* e;
    bool operator()(uint32_t a, uint32_t b) const {
      return std::memcmp(e->dx(a), e->dx(b), e->n_ * sizeof(double)) == 0;
    }
  };

  size_t size() const { return revealed_.size(); }
  const double* dx(uint32_t s) const { return dx_.data() + s * n_; }
  uint64_t* origins(uint32_t s) { return origins_.data() + s * words_; }
  bool any_open(const uint64_t* b, const std::vector<uint64_t>& open) const {
    for (size_t w = 0; w < words_; ++w)
      if (b[w] & open[w]) return true;
    return false;
  }
  bool any(const uint64_t* b) const {
    for (size_t w = 0; w < words_; ++w)
      if (b[w]) return true;
    return false;
  }

  // the state with these offsets (kept once)
  uint32_t add(const double* x);

  // the sample's footprints at a state
  void world_of(uint32_t id, std::vector<Vec2>& world) const;

  bool revealing(uint32_t id);

  // the bits of `bits` that are new to state `id` become its own and go to the next frontier
  void merge(uint32_t id, const uint64_t* bits, std::vector<uint32_t>& next,
             std::vector<uint64_t>& next_bits);

  // One frontier state's children at `depth`: pass 0 the pushes whose chain may reach the target
  // or an object in front of it (the pushed object itself, or one not wholly behind it), pass 1
  // the others. Revealing children resolve the first pushes in `bits`. False at the cap.
  bool expand(uint32_t id, const uint64_t* bits, int pass, int depth, std::vector<uint64_t>& open,
              std::vector<double>& values, std::vector<uint32_t>& next,
              std::vector<uint64_t>& next_bits);

  SampleSearch& look_;
  const BeliefSample& s_;
  size_t n_;
  const std::vector<double>& grid_;
  int limit_;
  long cap_;
  bool all_ = false;
  bool capped_ = false;
  size_t words_ = 1;
  bool values_set_ = false;
  std::vector<double> dx_;         // (states x objects)
  std::vector<uint64_t> origins_;  // (states x words) the first pushes that reached it
  std::vector<int8_t> revealed_;   // (states) 1: reveals, 0: not, -1: not traced yet
  std::vector<int32_t> stamp_;     // (states) its entry in the next frontier, -1: none
  std::vector<Vec2> scratch_;
  std::unordered_set<uint32_t, Hash, Equal> set_;
};

}  // namespace laxray::belief_detail
