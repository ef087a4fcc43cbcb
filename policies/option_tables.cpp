// The policies' option tables (base/options.hpp): candidates (every policy), DER-n, Unveil and
// belief. A row is an option's key, member, allowed values and doc; the scenario parser, the
// result config, Python's keywords, --set and docs/options.md read these rows.
#include "laxray/policies/belief.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/history.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/unveil.hpp"

namespace laxray {

const OptionTable<CandidateOptions>& candidate_option_table() {
  using C = CandidateOptions;
  static const OptionTable<C> table = [] {
    OptionTable<C> t;
    t.real("blade_height", &C::blade_height, above(0),
           "m above the floor: low, so objects slide, not topple")
        .real("min_push_distance", &C::min_push_distance, at_least(0),
              "m; shorter pushes are within estimation error")
        .flag("blade_margin", &C::blade_margin,
              "stop a push one blade short of the next known object or wall (false: up to "
              "contact, the paper's)")
        .flag("futile_memory", &C::futile_memory,
              "drop pushes that moved nothing before (false: the paper's)")
        .flag("baseline_cover_rule", &C::baseline_cover_rule,
              "M-DAR and Gupta-2013 keep DAR's cover rule too (false: DAR only, as §IV-B states "
              "it)")
        .choice("distance", &C::distance,
                {{"boxes", C::Distance::kBoxes}, {"masks", C::Distance::kMasks}},
                "a push runs to the next estimated 3-D box (ours) or to the next seen mask in "
                "the image, at the pushed object's depth")
        .choice("slot_depth", &C::slot_depth,
                {{"front", C::SlotDepth::kFront},
                 {"mid", C::SlotDepth::kMid},
                 {"back", C::SlotDepth::kBack}},
                "the blade's slot must be free from the opening to the object's seen front, "
                "its estimated mid-depth (ours) or its estimated back")
        .real("slot_width", &C::slot_width, closed(1, 4),
              "the blade's slot width, in blade thicknesses");
    return t;
  }();
  return table;
}

const OptionTable<HistoryOptions>& history_option_table() {
  static const OptionTable<HistoryOptions> table = [] {
    OptionTable<HistoryOptions> t;
    t.flag("renormalise", &HistoryOptions::renormalise,
           "renormalise P'_t to sum 1 after each minimum (false: keep the minimum itself)")
        .choice("values", &HistoryOptions::values,
                {{"distribution", HistoryOptions::Values::kDistribution},
                 {"pose_counts", HistoryOptions::Values::kPoseCounts}},
                "the minimum over the normalised P_t, or over pose counts (P_t times the "
                "consistent poses; the exact oracle only; Gupta-2013 keeps its own)");
    return t;
  }();
  return table;
}

const OptionTable<DerOptions>& der_option_table() {
  using D = DerOptions;
  static const OptionTable<D> table = [] {
    OptionTable<D> t;
    t.choice("entropy", &D::entropy,
             {{"paper", D::Entropy::kPaper}, {"normalised", D::Entropy::kNormalised}},
             "the paper's c on the unnormalised P' (no restart on predictions), or normalised "
             "entropy with restarts")
        .choice("lookahead", &D::lookahead,
                {{"tree", D::Lookahead::kTree}, {"greedy", D::Lookahead::kGreedy}},
                "every n-push sequence, or one greedy continuation")
        .choice("tie_break", &D::tie_break,
                {{"area", D::TieBreak::kAreaReduction}, {"first", D::TieBreak::kFirst}},
                "first pushes whose c tie: DAR's area reduction, or candidate order")
        .choice("cover_rule", &D::cover_rule,
                {{"dar", D::CoverRule::kDar}, {"none", D::CoverRule::kNone}},
                "DAR's rule (never cover a partly seen target more) for DER-n too, or not");
    return t;
  }();
  return table;
}

const OptionTable<UnveilOptions>& unveil_option_table() {
  using U = UnveilOptions;
  static const OptionTable<U> table = [] {
    OptionTable<U> t;
    t.integer("horizon", &U::horizon, closed(1, 4), "pushes looked ahead")
        .real("visible", &U::visible, open_closed(0, 1),
              "seen share of a pose's silhouette that counts as revealed")
        .real("object_weight", &U::object_weight, open_range(0, 1),
              "value factor per object in the way")
        .real("discount", &U::discount, open_closed(0, 1), "per step of a predicted sequence")
        .real("depth_tolerance", &U::depth_tolerance, at_least(0), "m; the oracle's")
        .flag("clip_depths", &U::clip_depths,
              "clip an object's estimated back at a seen surface behind it")
        .flag("movable_only", &U::movable_only,
              "pixels of objects with no candidate push count as never uncovered")
        .flag("sweep", &U::sweep, "push objects towards one side while that helps")
        .flag("pose_gain", &U::pose_gain,
              "a push's gain from the pose values (false: DAR's area reduction)");
    return t;
  }();
  return table;
}

const OptionTable<BeliefOptions>& belief_option_table() {
  using B = BeliefOptions;
  static const OptionTable<B> table = [] {
    OptionTable<B> t;
    t.integer("samples", &B::samples, closed(1, 256), "shelves sampled per decision")
        .integer("horizon", &B::horizon, closed(1, 4),
                 "pushes planned on each sample, the first included")
        .integer("hidden_max", &B::hidden_max, closed(0, 8),
                 "hidden occluders per sample, drawn from [0, hidden_max]")
        .integer("ray_stride", &B::ray_stride, closed(1, 8),
                 "the target's silhouette rays: every ray_stride-th pixel")
        .flag("half_steps", &B::half_steps, "follow-up pushes include half the way to contact")
        .flag("half_pushes", &B::half_pushes, "the first push may also be a candidate half as far")
        .flag("sampled_pushes", &B::sampled_pushes,
              "the first push may also be a blade push the samples agree on")
        .flag("vote", &B::vote, "choose by the share of samples a push is fastest on")
        .flag("occluded_sides", &B::occluded_sides,
              "samples continue a seen object behind a nearer one beside it (U(0, the hidden "
              "room), as much deeper)")
        .seed("seed", &B::seed, "base seed of the sample draws")
        .real("depth_tolerance", &B::depth_tolerance, at_least(0), "m; the oracle's")
        .integer("placement_tries", &B::placement_tries, closed(1, 10000),
                 "positions tried per hidden occluder");
    return t;
  }();
  return table;
}

}  // namespace laxray
