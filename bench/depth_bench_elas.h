// The depth benchmark's view of one build of the ELAS matcher. The benchmark links the
// matcher twice (the default build and a -march=native one, see cmake/vision.cmake), each in
// its own inline namespace; depth_bench_elas.cpp, compiled once against each, hands out its
// build through this build-neutral interface.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace depth_bench
{
class ElasRunner
{
public:
  virtual ~ElasRunner() = default;
  virtual void match(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity) = 0;
};

struct ElasBuild
{
  const char* flags;      // the compiler's -march of the build
  const char* simd_path;  // ElasMatcher::simdPath() of the build
  // A matcher of the named preset ("robotics", "middlebury") searching [0, num_disparities - 1]
  // with `threads` threads; throws std::invalid_argument on a bad name.
  std::unique_ptr<ElasRunner> (*make)(const std::string& preset, int num_disparities, int threads);
};

ElasBuild defaultElasBuild();
ElasBuild nativeElasBuild();

}  // namespace depth_bench
