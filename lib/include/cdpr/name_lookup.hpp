// The one look-up of an enumeration by its name (shaper kinds, law kinds, ...): each of `kinds` is
// compared with `name` through `name_of`, its one spelling. No heap, no libc.
#pragma once

namespace cdpr {

template <class Kind, class Kinds, class NameOf>
bool find_by_name(const char* name, const Kinds& kinds, NameOf name_of, Kind& kind) {
  if (!name) return false;
  for (Kind k : kinds) {
    const char* a = name_of(k);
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
