#include "cdpr/motion/planner.hpp"

#include "cdpr/name_lookup.hpp"

namespace cdpr {

const char* law_kind_name(LawKind kind) {
  switch (kind) {
    case LawKind::kStandard:
      return "std";
    case LawKind::kShaped:
      return "is";
    case LawKind::kStandardLong:
      return "std-long";
  }
  return "?";
}

const char* law_kind_title(LawKind kind) {
  switch (kind) {
    case LawKind::kStandard:
      return "STD_T";
    case LawKind::kShaped:
      return "STD_T-IS";
    case LawKind::kStandardLong:
      return "STD_{T+dT}";
  }
  return "?";
}

bool parse_law_kind(const char* name, LawKind& kind) {
  return find_by_name(name, kLawKinds, law_kind_name, kind);
}

}  // namespace cdpr
