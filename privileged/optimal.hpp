#pragma once
// The optimum: a privileged planner that sees the true scene (every object, seen or not) and
// finds the fewest lateral pushes that reveal the target (at least `reveal` of it visible), or
// proves that none does within the action budget. It lives in bench/ because it reads hidden
// state; no policy may use it.
//
// Physics: the engine's (push.hpp): objects slide along x, carry what they meet, stop at walls,
// and carry the target or stop at it (SceneModel::target_contact). Actions at a state, all executed
// by the engine:
//   - every push a built-in policy can take at that state, from its rendered, noise-free
//     observation: the candidate pushes (candidates.hpp) of the object estimates as the policies
//     compute them (plain, and with Unveil's depth clipping, unveil.hpp), each of them half as far
//     (belief's half pushes), and every seen object pushed either way by each push-grid distance
//     (base/push_chain.hpp: 1, 2, 4, ... cm up to the shelf's width; belief's sampled pushes
//     snap onto it). A policy picks one of these, so no built-in policy can beat the optimum on a
//     noise-free protocol (tests/test_optimal.cpp checks each action of every policy's rollouts);
//   - for every occluder and edge where the blade fits (a blade-thick slot beside the true
//     footprint, from the shelf opening to the object's mid-depth, clear of every other true
//     footprint and inside the walls): the push up to contact with the nearest object, the
//     target or a wall less one blade thickness (the whole way with blade_margin false), and
//     half of it (options.half_steps).
// What it can miss: other push distances (a continuum), blades entering elsewhere, non-lateral
// pushes, and the pushes a policy sees only through sensor noise (with noise the optimum is
// still the noise-free one).
//
// Search: breadth-first over states (exact object positions, memoised), so the first state
// that reveals is reached by a shortest plan. When max_states is reached first, a beam over the
// deeper levels may still find a plan (status kBound: a plan, with every shorter than `depth` + 1
// pushes excluded, but not proven shortest). Exact savings: a push that moves nothing is
// skipped; the visibility of a child is tested only if its push moved an object seen in front
// of the target or the target itself (otherwise nothing that covers the target moved, so it cannot
// be more visible: an admissible bound that also spares the last level's children entirely); the
// visibility test re-traces only the target's pixels, and an expansion's image only the rows
// objects can reach (Renderer::render_region: the same pixels as a full render, tested).
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/policy_optimal.hpp"

namespace laxray {

enum class OptimalStatus {
  kSolved,      // a shortest plan was found (zero pushes when the target is already revealed)
  kUnsolvable,  // no sequence of its actions within the budget reveals the target (proven)
  kLimit,       // max_states reached first: no plan known
  kBound        // max_states reached first, then the beam found a plan: not proven shortest
};
const char* optimal_status_name(OptimalStatus s);

// one action of the planner: a push, or (stacked scenes only) a pick-and-place
struct OptimalPush {
  int object = -1;     // simulator object pushed (or picked)
  PushAction action;   // label, blade side and point, signed distance (m)
  std::string source;  // "candidate", "half-candidate", "grid", "contact", "half"; "destack" or
                       // "restack" for a pick-and-place
  ActionKind kind = ActionKind::kPush;
  PickPlaceAction pick_place;  // when kind is kPickPlace: label, translation, onto's label
  int onto = -1;               // simulator object it is set on (-1: the floor)
};

struct OptimalResult {
  OptimalStatus status = OptimalStatus::kLimit;
  std::vector<OptimalPush> plan;  // a shortest plan when solved; the beam's plan when bound
  int depth =
      0;  // pushes searched exhaustively (every plan this short excluded); solved: the plan's
  long states = 0;            // distinct states kept
  long expansions = 0;        // states whose actions were generated (one render each)
  long visibility_tests = 0;  // children whose target visibility was traced
  double initial_visible_fraction = 0, final_visible_fraction = 0;
  double seconds = 0;
};

// the shortest plan from the scene's state within `max_actions` pushes
OptimalResult plan_optimal(const Scene& scene, int max_actions, double reveal,
                           const OptimalOptions& options = {});

// The optimum of a stacked scene (optimal_stacked.cpp; plan_optimal calls it when the start
// state is stacked and options.pick_place is on): breadth first over pushes and pick-and-places
// on the true state, at most options.stacked_max_states states, then a beam of
// options.stacked_beam_width states per level.
OptimalResult plan_optimal_stacked(const Scene& scene, int max_actions, double reveal,
                                   const OptimalOptions& options);

// The pick-and-places the stacked search tries at `state` (seen in `obs`, its noise-free
// observation): every object but the target with nothing on it and seen in `obs`, set down
// (a) on the floor with its origin at each point of a grid of step options.place_grid over the
// shelf's interior (origins at min + step/2 + k step), (b) on every other object's top face,
// the bounds' centres aligned. Only those the engine executes (pick_and_place: nothing on it,
// seen free in `obs`, the landing, the sweep) are returned.
std::vector<OptimalPush> optimal_pick_places(const SceneModel& model, const SceneState& state,
                                             const Observation& obs, const OptimalOptions& options);

// the planner's actions at `state` besides the observation's pushes (the true-state edge pushes
// above), with the object each one pushes
std::vector<OptimalPush> true_state_pushes(const SceneModel& model, const SceneState& state,
                                           const OptimalOptions& options);

// Every action of the planner at `state`, whose noise-free observation is `obs`: the pushes of
// `obs` that a built-in policy can take there (the candidates, their halves, the grid pushes of
// every seen object), then true_state_pushes; one per (object, distance), the first source kept
// ("candidate", "half-candidate", "grid", "contact", "half"). tests/test_optimal.cpp checks, along
// every built-in policy's rollouts, that each action taken is among them.
std::vector<OptimalPush> optimal_actions(const SceneModel& model, const SceneState& state,
                                         const Observation& obs, const OptimalOptions& options);

// The image regions its visibility test and its renders re-trace (4-pixel margins): the
// target's pixel rectangle (the target never moves), and the band of rows (full width) where any
// object can appear at any lateral position: outside it every pixel shows the shelf or nothing
// in every state reachable by lateral pushes.
PixelRect target_pixel_rect(const SceneModel& model, const SceneState& state);
PixelRect object_pixel_band(const SceneModel& model, const SceneState& state);

// the bench's and `rollout`'s name for the optimum (not a policy: make_policy does not know it;
// bench/optimal_rollout.hpp runs it as a rollout)
constexpr const char* kOptimalName = "optimal";

}  // namespace laxray
