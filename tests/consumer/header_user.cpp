// The exported schedule, used by flight code that knows nothing of tandemtune.
#include <cstdio>

#include "pz_schedule.hpp"

int main() {
  std::printf("%.6f\n", tandemtune::generated::pz_schedule(5.0));
  return 0;
}
