#include "engine/rules/warning.hpp"

#include <cstdio>

namespace engine::rules {

std::string describe(const Warning& w) {
  char buf[256];
  const std::string joint(skeleton::name(w.joint));
  switch (w.code) {
    case WarningCode::joint_limit:
      std::snprintf(buf, sizeof buf, "%s clamped into its range (%.1f° beyond the limit)",
                    joint.c_str(), static_cast<double>(w.value));
      break;
    case WarningCode::unreachable:
      std::snprintf(buf, sizeof buf,
                    "%s cannot reach the notated point: %.0f mm beyond the limb's reach of %.0f mm; "
                    "placed at full reach",
                    joint.c_str(), w.value * 1000.0, w.limit * 1000.0);
      break;
    case WarningCode::width_mismatch:
      std::snprintf(buf, sizeof buf,
                    "%s is level, so it lies at full reach (width %.2f), not at the notated "
                    "width %.2f",
                    joint.c_str(), static_cast<double>(w.limit), static_cast<double>(w.value));
      break;
    case WarningCode::below_floor:
      std::snprintf(buf, sizeof buf, "%s went %.0f mm below the floor and was lifted onto it",
                    joint.c_str(), w.value * 1000.0);
      break;
    case WarningCode::legs_intersect:
      std::snprintf(buf, sizeof buf,
                    "the legs would pass through each other; the feet were moved %.0f mm apart "
                    "front to back (%.0f mm of overlap left)",
                    w.value * 1000.0, w.limit * 1000.0);
      break;
    case WarningCode::hands_too_close:
      std::snprintf(buf, sizeof buf,
                    "the hands were %.0f mm apart, closer than %.0f mm; they were opened",
                    w.value * 1000.0, w.limit * 1000.0);
      break;
    case WarningCode::no_support:
      std::snprintf(buf, sizeof buf,
                    "no foot bears weight and there is no elevation; %s was taken as the "
                    "supporting foot",
                    joint.c_str());
      break;
    case WarningCode::support_unreachable:
      std::snprintf(buf, sizeof buf,
                    "%s cannot stand where notated with the leg straight: %.0f mm short",
                    joint.c_str(), w.value * 1000.0);
      break;
    case WarningCode::arabesque_arms:
      std::snprintf(buf, sizeof buf,
                    "a %s arabesque has the %s arm forward; with this supporting leg that is the "
                    "%s arabesque's arms",
                    w.value == 1.0f ? "first" : "second",
                    w.value == 1.0f ? "other" : "supporting side's",
                    w.value == 1.0f ? "second" : "first");
      break;
  }
  return buf;
}

}  // namespace engine::rules
