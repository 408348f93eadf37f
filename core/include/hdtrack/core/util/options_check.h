#pragma once
// Validation of options structs in one place, as Ceres' Solver::Options::IsValid does:
// each struct's IsValid(std::string* why) runs its rules through an OptionsCheck, which
// stops at the first broken rule and says which field broke which rule, e.g.
//   "TrackerOptions::particles must be >= 2 (got 1)".
#include <sstream>
#include <string>
#include <string_view>

#include "hdtrack/core/util/error.h"

namespace hdtrack {

class OptionsCheck {
 public:
  // why: where the reason goes (may be null).
  OptionsCheck(std::string_view struct_name, std::string* why) : struct_name_(struct_name), why_(why) {}

  // True when `ok`; otherwise records "<struct>::<field> <rule> (got <value>)" and returns false.
  template <typename Value>
  bool That(bool ok, std::string_view field, std::string_view rule, const Value& got) {
    if (ok) return true;
    if (why_) {
      std::ostringstream message;
      message << struct_name_ << "::" << field << " " << rule << " (got " << got << ")";
      *why_ = message.str();
    }
    return false;
  }
  bool That(bool ok, std::string_view field, std::string_view rule) {
    if (ok) return true;
    if (why_) *why_ = std::string(struct_name_) + "::" + std::string(field) + " " + std::string(rule);
    return false;
  }

 private:
  std::string_view struct_name_;
  std::string* why_;
};

// Throws Error with the reason when `options.IsValid` fails.
template <typename Options>
void CheckOptions(const Options& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(why);
}

}  // namespace hdtrack
