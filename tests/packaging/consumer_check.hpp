#pragma once
// What the consumer programs share: a failure line on stderr for each check that does not hold.
#include <cstdio>

namespace legqp_consumer {

inline bool report(bool ok, const char* what) {
  if (!ok) std::fprintf(stderr, "legqp consumer: FAILED: %s\n", what);
  return ok;
}

}  // namespace legqp_consumer
