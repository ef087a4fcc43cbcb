#pragma once
// What the built-in policies share and outside code does not need (not installed): their base
// class, which owns the search memory behind Policy::reset() and saves it for `plan --state`,
// and DAR's choice. (Each policy declares its factory in its own policy_<name>.hpp, for its row
// of the built-in policies, registry.cpp.)
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "laxray/policies/policy.hpp"
#include "laxray/policies/search_memory.hpp"

namespace laxray {

// A policy whose memory is a SearchMemory plus its own integers (Scan's side, Unveil's sweep):
// reset() clears both, the state holds both.
// It also holds what every built-in policy is made from: its perception and its options.
class MemoryPolicy : public Policy {
 public:
  MemoryPolicy(Perception& perception, PolicyOptions options)
      : perception_(perception), options_(std::move(options)) {}
  void reset() override {
    memory_ = SearchMemory{};
    reset_own();
  }
  PolicyState save_state() const override;
  void restore_state(const PolicyState& state, const std::string& source) override;

 protected:
  // the policy's own memory: cleared, its keys, saved and restored (default: none)
  virtual void reset_own() {}
  virtual std::vector<std::string> own_keys() const { return {}; }
  virtual void save_own(PolicyState&) const {}
  virtual void restore_own(const PolicyState&, const std::string&) {}
  Perception& perception_;
  PolicyOptions options_;
  SearchMemory memory_;
};

// DAR's choice (policy_dar.cpp), Gupta-2013's too: among the candidate pushes of `obs`, the one
// that uncovers the most mass of d.history_after (with `cover_rule`, none that covers a partly
// seen target more); fills d's candidates, action and score and remembers the push
void choose_by_area_reduction(const Observation& obs, SearchMemory& memory,
                              const CandidateOptions& options, bool cover_rule, Decision& d);

}  // namespace laxray
