#pragma once
// Every TrackerOptions field by name (`hdtrack track --tune KEY=VALUE`, experiments):
// one table, so a setting cannot be settable from the command line and missing here.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "hdtrack/core/tracking/tracker.h"

namespace hdtrack {

struct TrackerOptionField {
  std::string_view name;  // the field's name in TrackerOptions
  std::variant<int TrackerOptions::*, double TrackerOptions::*, bool TrackerOptions::*,
               std::uint64_t TrackerOptions::*, TrackLevels TrackerOptions::*, FitnessScale TrackerOptions::*,
               PartSampling TrackerOptions::*>
      member;
};

// The table, in TrackerOptions' order.
std::span<const TrackerOptionField> TrackerOptionFields();

// Sets the field called `name` from `text`: a number (integers for int fields), 0/1 or
// false/true, or an enum's name (levels all|root, fitness_scale spread|target_ess|fixed,
// part_sampling cluster|around_estimate). Setting c_spread, c_target_ess or c_fixed also
// selects that fitness_scale; part_local=0|1 is part_sampling cluster|around_estimate.
// Error naming the field and what was expected; unknown names list the known ones.
void SetTrackerOption(TrackerOptions& options, std::string_view name, std::string_view text);

// The field's current value as SetTrackerOption reads it.
std::string TrackerOptionText(const TrackerOptions& options, const TrackerOptionField& field);

}  // namespace hdtrack
