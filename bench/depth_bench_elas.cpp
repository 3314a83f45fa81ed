// One build of the ELAS matcher behind the benchmark's build-neutral interface; compiled once
// per build with DEPTH_BENCH_ELAS_BUILD naming the function (see cmake/vision.cmake).
#include "depth_bench_elas.h"

#include "surface_teleop/vision/elas_matcher.h"

#include <stdexcept>

namespace depth_bench
{
namespace
{
namespace vision = surface_teleop::vision;

class Runner : public ElasRunner
{
public:
  explicit Runner(const vision::ElasConfig& config) : matcher_(config) {}
  void match(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity) override
  {
    matcher_.match(left, right, disparity);
  }

private:
  vision::ElasMatcher matcher_;
};

std::unique_ptr<ElasRunner> make(const std::string& preset_name, int num_disparities, int threads)
{
  vision::ElasPreset preset;
  if (!vision::presetFromName(preset_name, &preset))
  {
    throw std::invalid_argument("unknown preset " + preset_name);
  }
  vision::ElasConfig config = vision::ElasConfig::fromPreset(preset);
  config.disp_max_px = num_disparities - 1;
  config.threads = threads;
  return std::make_unique<Runner>(config);
}

}  // namespace

ElasBuild DEPTH_BENCH_ELAS_BUILD()
{
  return {DEPTH_BENCH_ELAS_FLAGS, vision::ElasMatcher::simdPath(), &make};
}

}  // namespace depth_bench
