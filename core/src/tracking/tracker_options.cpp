// TrackerOptions: its rules (IsValid) and every field by name (tracker_option_table.h).
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/options_check.h"
#include "hdtrack/core/tracking/tracker_option_table.h"

namespace hdtrack {

namespace {
constexpr int kMaxShapeFrames = 1000;  // the window's observations are kept (19 KB each at 160x120)
}  // namespace

bool TrackerOptions::IsValid(std::string* why) const {
  OptionsCheck check("TrackerOptions", why);
  auto non_negative = [&](double value, std::string_view field) {
    return check.That(std::isfinite(value) && value >= 0, field, "must be finite and >= 0", value);
  };
  auto positive = [&](double value, std::string_view field) {
    return check.That(std::isfinite(value) && value > 0, field, "must be finite and > 0", value);
  };
  auto share = [&](double value, std::string_view field) {
    return check.That(value >= 0 && value <= 1, field, "must be in [0, 1]", value);
  };
  return check.That(particles >= 2, "particles", "must be >= 2", particles) &&
         check.That(part_samples >= 1, "part_samples", "must be >= 1", part_samples) &&
         non_negative(part_local_scale, "part_local_scale") &&
         check.That(refine_passes >= 0, "refine_passes", "must be >= 0", refine_passes) &&
         positive(c_spread, "c_spread") &&
         check.That(c_target_ess > 0 && c_target_ess <= 1, "c_target_ess", "must be in (0, 1]", c_target_ess) &&
         positive(c_fixed, "c_fixed") && non_negative(diffusion, "diffusion") && non_negative(momentum, "momentum") &&
         share(recovery_prior_floor, "recovery_prior_floor") && positive(mode_kernel_sigmas, "mode_kernel_sigmas") &&
         check.That(start_iterations >= 0, "start_iterations", "must be >= 0", start_iterations) &&
         non_negative(start_offset_sigma_mm, "start_offset_sigma_mm") &&
         non_negative(offset_sigma_mm, "offset_sigma_mm") && non_negative(height_sigma_mm, "height_sigma_mm") &&
         non_negative(heading_sigma_rad, "heading_sigma_rad") &&
         non_negative(start_heading_sigma_rad, "start_heading_sigma_rad") &&
         check.That(std::isfinite(fixed_heading_rad), "fixed_heading_rad", "must be finite", fixed_heading_rad) &&
         non_negative(heading_motion_min_mm, "heading_motion_min_mm") &&
         check.That(heading_window >= 2, "heading_window", "must be >= 2 (a direction needs two positions)",
                    heading_window) &&
         non_negative(heading_reseed_rad, "heading_reseed_rad") && share(heading_motion_pull, "heading_motion_pull") &&
         check.That(facing_test_interval >= 0, "facing_test_interval", "must be >= 0 (0 = off)",
                    facing_test_interval) &&
         share(facing_evidence_decay, "facing_evidence_decay") &&
         check.That(std::isfinite(facing_flip_evidence) && facing_flip_evidence > 0, "facing_flip_evidence",
                    "must be finite and > 0", facing_flip_evidence) &&
         check.That(placement_samples >= 0, "placement_samples", "must be >= 0 (0 = off)", placement_samples) &&
         check.That(polish_iterations >= 0, "polish_iterations", "must be >= 0 (0 = off)", polish_iterations) &&
         positive(polish_step, "polish_step") &&
         check.That(stature_mm == 0 || (std::isfinite(stature_mm) && stature_mm > 0), "stature_mm",
                    "must be 0 (estimated) or finite and > 0", stature_mm) &&
         check.That(stature_frames >= 1, "stature_frames", "must be >= 1", stature_frames) &&
         positive(default_stature_mm, "default_stature_mm") && share(lost_confidence, "lost_confidence") &&
         check.That(shape_frames >= 0 && shape_frames <= kMaxShapeFrames, "shape_frames",
                    "must be in [0, 1000] (0 = no shape estimation)", shape_frames) &&
         check.That(shape_iterations >= 1, "shape_iterations", "must be >= 1", shape_iterations) &&
         check.That(shape_refine_iterations >= 0, "shape_refine_iterations", "must be >= 0 (0 = estimated once)",
                    shape_refine_iterations) &&
         check.That(lost_frames_to_restart >= 1, "lost_frames_to_restart", "must be >= 1", lost_frames_to_restart);
}

void TrackerOptions::Check() const { CheckOptions(*this); }

namespace {

using O = TrackerOptions;
const std::array kFields = std::to_array<TrackerOptionField>({
    {"particles", &O::particles},
    {"levels", &O::levels},
    {"seed", &O::seed},
    {"part_samples", &O::part_samples},
    {"part_sampling", &O::part_sampling},
    {"part_local_scale", &O::part_local_scale},
    {"refine_passes", &O::refine_passes},
    {"fitness_scale", &O::fitness_scale},
    {"c_spread", &O::c_spread},
    {"c_target_ess", &O::c_target_ess},
    {"c_fixed", &O::c_fixed},
    {"diffusion", &O::diffusion},
    {"hmm_drift", &O::hmm_drift},
    {"momentum", &O::momentum},
    {"mode_estimate", &O::mode_estimate},
    {"mode_kernel_sigmas", &O::mode_kernel_sigmas},
    {"recovery_prior_floor", &O::recovery_prior_floor},
    {"start_iterations", &O::start_iterations},
    {"start_offset_sigma_mm", &O::start_offset_sigma_mm},
    {"offset_sigma_mm", &O::offset_sigma_mm},
    {"height_sigma_mm", &O::height_sigma_mm},
    {"heading_sigma_rad", &O::heading_sigma_rad},
    {"start_heading_sigma_rad", &O::start_heading_sigma_rad},
    {"ground_contact", &O::ground_contact},
    {"estimate_heading", &O::estimate_heading},
    {"fixed_heading_rad", &O::fixed_heading_rad},
    {"heading_motion_min_mm", &O::heading_motion_min_mm},
    {"heading_window", &O::heading_window},
    {"heading_reseed_rad", &O::heading_reseed_rad},
    {"heading_motion_pull", &O::heading_motion_pull},
    {"facing_test_interval", &O::facing_test_interval},
    {"facing_evidence_decay", &O::facing_evidence_decay},
    {"facing_flip_evidence", &O::facing_flip_evidence},
    {"placement_samples", &O::placement_samples},
    {"polish_iterations", &O::polish_iterations},
    {"polish_step", &O::polish_step},
    {"stature_mm", &O::stature_mm},
    {"stature_frames", &O::stature_frames},
    {"default_stature_mm", &O::default_stature_mm},
    {"shape_frames", &O::shape_frames},
    {"shape_iterations", &O::shape_iterations},
    {"shape_refine_iterations", &O::shape_refine_iterations},
    {"lost_confidence", &O::lost_confidence},
    {"lost_frames_to_restart", &O::lost_frames_to_restart},
});

template <typename Enum>
struct EnumName {
  Enum value;
  std::string_view name;
};
constexpr std::array<EnumName<TrackLevels>, 2> kLevelNames{{{TrackLevels::All, "all"}, {TrackLevels::Root, "root"}}};
constexpr std::array<EnumName<FitnessScale>, 3> kScaleNames{
    {{FitnessScale::Spread, "spread"}, {FitnessScale::TargetEss, "target_ess"}, {FitnessScale::Fixed, "fixed"}}};
constexpr std::array<EnumName<PartSampling>, 2> kSamplingNames{
    {{PartSampling::Cluster, "cluster"}, {PartSampling::AroundEstimate, "around_estimate"}}};

constexpr const auto& NamesOf(TrackLevels) { return kLevelNames; }
constexpr const auto& NamesOf(FitnessScale) { return kScaleNames; }
constexpr const auto& NamesOf(PartSampling) { return kSamplingNames; }

[[noreturn]] void Expected(std::string_view name, std::string_view what, std::string_view text) {
  throw Error("TrackerOptions::" + std::string(name) + ": expected " + std::string(what) + ", got '" +
              std::string(text) + "'");
}

double ParseNumber(std::string_view name, std::string_view text) {
  double value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) Expected(name, "a number", text);
  return value;
}

template <typename Integer>
Integer ParseInteger(std::string_view name, std::string_view text) {
  const double value = ParseNumber(name, text);
  if (value != std::round(value) || std::abs(value) > 9.0e15) Expected(name, "an integer", text);
  if constexpr (std::is_unsigned_v<Integer>)
    if (value < 0) Expected(name, "a non-negative integer", text);
  return static_cast<Integer>(value);
}

bool ParseBool(std::string_view name, std::string_view text) {
  if (text == "1" || text == "true") return true;
  if (text == "0" || text == "false") return false;
  Expected(name, "0, 1, false or true", text);
}

template <typename Enum>
Enum ParseEnum(std::string_view name, std::string_view text) {
  std::string choices;
  for (const auto& [value, value_name] : NamesOf(Enum{})) {
    if (text == value_name) return value;
    choices += (choices.empty() ? "" : "|") + std::string(value_name);
  }
  Expected(name, choices, text);
}

template <typename Enum>
std::string_view EnumText(Enum value) {
  for (const auto& [candidate, name] : NamesOf(Enum{}))
    if (candidate == value) return name;
  return "?";
}

}  // namespace

std::span<const TrackerOptionField> TrackerOptionFields() { return kFields; }

void SetTrackerOption(TrackerOptions& options, std::string_view name, std::string_view text) {
  if (name == "part_local") {  // the older switch, kept for existing experiment scripts
    options.part_sampling = ParseBool(name, text) ? PartSampling::AroundEstimate : PartSampling::Cluster;
    return;
  }
  const TrackerOptionField* field = nullptr;
  for (const TrackerOptionField& candidate : kFields)
    if (candidate.name == name) field = &candidate;
  if (!field) {
    std::string known;
    for (const TrackerOptionField& candidate : kFields) known += (known.empty() ? "" : ", ") + std::string(candidate.name);
    throw Error("TrackerOptions has no field '" + std::string(name) + "' (fields: " + known + ")");
  }
  std::visit(
      [&](auto member) {
        using Value = std::remove_reference_t<decltype(options.*member)>;
        if constexpr (std::is_same_v<Value, double>) options.*member = ParseNumber(name, text);
        else if constexpr (std::is_same_v<Value, bool>) options.*member = ParseBool(name, text);
        else if constexpr (std::is_integral_v<Value>) options.*member = ParseInteger<Value>(name, text);
        else options.*member = ParseEnum<Value>(name, text);
      },
      field->member);
  // A constant of one fitness scale is set to use that scale.
  if (name == "c_spread") options.fitness_scale = FitnessScale::Spread;
  if (name == "c_target_ess") options.fitness_scale = FitnessScale::TargetEss;
  if (name == "c_fixed") options.fitness_scale = FitnessScale::Fixed;
}

std::string TrackerOptionText(const TrackerOptions& options, const TrackerOptionField& field) {
  return std::visit(
      [&](auto member) -> std::string {
        using Value = std::remove_reference_t<decltype(options.*member)>;
        const Value value = options.*member;
        std::ostringstream text;
        if constexpr (std::is_same_v<Value, bool>) text << (value ? "true" : "false");
        else if constexpr (std::is_arithmetic_v<Value>) text << value;
        else text << EnumText(value);
        return text.str();
      },
      field.member);
}

}  // namespace hdtrack
