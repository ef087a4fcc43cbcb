#pragma once
// What the built-in policies share and outside code does not need (not installed): their base
// class, which owns the search memory behind Policy::reset() and saves it for `plan --state`,
// and their factories (registered in registry.cpp).
#include <memory>
#include <string>
#include <vector>

#include "laxray/policies/policy.hpp"
#include "laxray/policies/search_memory.hpp"

namespace laxray {

// A policy whose memory is a SearchMemory plus its own integers (Scan's side, Unveil's sweep):
// reset() clears both, the state holds both.
class MemoryPolicy : public Policy {
 public:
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
  SearchMemory memory_;
};

std::unique_ptr<Policy> make_area_reduction_policy(const std::string& which, Perception& perception,
                                                   PolicyOptions options);
std::unique_ptr<Policy> make_scan_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_der_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_unveil_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_belief_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_random_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
