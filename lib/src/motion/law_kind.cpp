#include "cdpr/motion/planner.hpp"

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
  for (LawKind k : kLawKinds) {
    const char* a = law_kind_name(k);
    const char* b = name;
    while (*a && *a == *b) ++a, ++b;
    if (*a == 0 && *b == 0) {
      kind = k;
      return true;
    }
  }
  return false;
}

}  // namespace cdpr
