// CPU time of the calling thread, in ms: the benchmarks' clock. The machines are shared, and
// what a budget bounds is the work on one core, not the waiting for it.
#pragma once

#include <ctime>

namespace surface_teleop
{
namespace bench
{
inline double threadCpuMs()
{
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

}  // namespace bench
}  // namespace surface_teleop
