#pragma once
// Wall-clock limits of planning tests scale with COPLAN_TIME_SCALE (default 1): sanitizer or
// valgrind builds run 30-60x slower (scripts/sanitize.sh sets it), and a loaded machine may
// need more than the nominal limit. The assertions on outcomes stay as they are.
#include <cstdlib>

namespace coplan::test {
inline double timeScale() {
  const char* s = std::getenv("COPLAN_TIME_SCALE");
  if (!s) return 1.0;
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  return end != s && v >= 1.0 && v <= 1000.0 ? v : 1.0;
}
}  // namespace coplan::test
