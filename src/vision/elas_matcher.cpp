// The ELAS pipeline (Geiger et al., ACCV 2010), stage by stage; see elas_matcher.h.
#include "surface_teleop/vision/elas_matcher.h"

#include "elas_internal.h"

#include <algorithm>
#include <atomic>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace surface_teleop
{
namespace vision
{
inline namespace SURFACE_TELEOP_ELAS_BUILD
{
ElasConfig ElasConfig::fromPreset(ElasPreset preset)
{
  ElasConfig config;  // the defaults are the robotics preset
  if (preset == ElasPreset::kMiddlebury)
  {
    // Every filled pixel is kept, and a median replaces the adaptive mean (on Motorcycle the
    // median does better once everything is filled); denser support.
    config.fill_check_cost = 0;
    config.candidate_step_px = 8;
    config.filter_adaptive_mean = false;
    config.filter_median = true;
  }
  return config;
}

bool presetFromName(const std::string& name, ElasPreset* preset)
{
  if (name == "robotics")
  {
    *preset = ElasPreset::kRobotics;
    return true;
  }
  if (name == "middlebury" || name == "filling" || name == "benchmark")
  {
    *preset = ElasPreset::kMiddlebury;
    return true;
  }
  return false;
}

std::string validate(const ElasConfig& c)
{
  std::ostringstream why;
  if (c.disp_min_px < 0 || c.disp_max_px <= c.disp_min_px + 1 || c.disp_max_px > 32767)
  {
    why << "disparity range [disp_min_px, disp_max_px] = [" << c.disp_min_px << ", "
        << c.disp_max_px << "] must satisfy 0 <= disp_min_px < disp_max_px - 1 <= 32766";
  }
  else if (c.candidate_step_px < 1)
  {
    why << "candidate_step_px (" << c.candidate_step_px << ") must be >= 1";
  }
  else if (!(c.support_ratio > 0.0 && c.support_ratio <= 1.0))
  {
    why << "support_ratio (" << c.support_ratio << ") must be in (0, 1]";
  }
  else if (c.support_texture < 0 || c.match_texture < 0)
  {
    why << "support_texture and match_texture must be >= 0";
  }
  else if (!(c.lr_threshold_px >= 0.0))
  {
    why << "lr_threshold_px (" << c.lr_threshold_px << ") must be >= 0";
  }
  else if (c.incon_window_cells < 0 || !(c.incon_threshold_px >= 0.0) || c.incon_min_support < 0)
  {
    why << "incon_window_cells, incon_threshold_px and incon_min_support must be >= 0";
  }
  else if (c.redun_max_dist_cells < 0 || !(c.redun_threshold_px >= 0.0))
  {
    why << "redun_max_dist_cells and redun_threshold_px must be >= 0";
  }
  else if (c.grid_size_px < 1 || c.grid_disp_radius_px < 0)
  {
    why << "grid_size_px must be >= 1 and grid_disp_radius_px >= 0";
  }
  else if (!(c.beta > 0.0))
  {
    why << "beta (" << c.beta << ") must be > 0";
  }
  else if (!(c.gamma > 0.0))
  {
    why << "gamma (" << c.gamma << ") must be > 0";
  }
  else if (!(c.sigma_px > 0.0 && c.sigma_px <= 4.0))
  {
    // Beyond 4 px the Gaussian would reach past the 15 px the energy tabulates it over.
    why << "sigma_px (" << c.sigma_px << ") must be in (0, 4]";
  }
  else if (c.sradius_px < 0 || c.sradius_px > 31)
  {
    why << "sradius_px (" << c.sradius_px << ") must be in [0, 31]";
  }
  else if (!(c.speckle_sim_threshold_px >= 0.0) || c.speckle_size_px < 0)
  {
    why << "speckle_sim_threshold_px and speckle_size_px must be >= 0";
  }
  else if (c.ipol_gap_width_px < 0 || !(c.discon_threshold_px >= 0.0))
  {
    why << "ipol_gap_width_px and discon_threshold_px must be >= 0";
  }
  else if (!(c.adaptive_mean_intensity_threshold > 0.0))
  {
    why << "adaptive_mean_intensity_threshold (" << c.adaptive_mean_intensity_threshold
        << ") must be > 0";
  }
  else if (c.fill_check_cost < 0 || c.fill_check_cost > 255)
  {
    why << "fill_check_cost (" << c.fill_check_cost << ") must be in [0, 255]";
  }
  else if (c.band_extension_run_px < 0)
  {
    why << "band_extension_run_px (" << c.band_extension_run_px << ") must be >= 0";
  }
  else if (c.threads < 1 || c.threads > 64)
  {
    why << "threads (" << c.threads << ") must be in [1, 64]";
  }
  return why.str();
}

namespace elas
{
void parallelTasks(int threads, int tasks, const std::function<void(int)>& task)
{
  const int workers = std::min(threads, tasks) - 1;
  if (workers <= 0)
  {
    for (int i = 0; i < tasks; ++i)
    {
      task(i);
    }
    return;
  }
  // Threads started per call: a few tens of microseconds, against milliseconds of work.
  std::atomic<int> next{0};
  auto worker = [&]()
  {
    for (int i = next++; i < tasks; i = next++)
    {
      task(i);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers);
  for (int k = 0; k < workers; ++k)
  {
    pool.emplace_back(worker);
  }
  worker();
  for (std::thread& t : pool)
  {
    t.join();
  }
}

}  // namespace elas

struct ElasMatcher::Impl
{
  elas::Workspace workspace;
  elas::Workspace workspace_right;
  elas::DescriptorImage left_descriptors;
  elas::DescriptorImage right_descriptors;
  std::vector<SupportPoint> support;
  cv::Mat prior;
  cv::Mat prior_right;
  cv::Mat matched;
  elas::CandidateGrid grid;
  elas::CandidateGrid grid_right;
  cv::Mat disparity_right;
};

ElasMatcher::ElasMatcher(const ElasConfig& config) : config_(config), impl_(new Impl)
{
  const std::string why = validate(config_);
  if (!why.empty())
  {
    throw std::invalid_argument("ElasMatcher: " + why);
  }
}

ElasMatcher::~ElasMatcher() = default;

int ElasMatcher::minImageSize()
{
  // The support window (descriptor taps +-2 around samples at +-2) plus one candidate.
  return 2 * (elas::kSupportRadius + elas::kDescriptorRadius) + 1;
}

const char* ElasMatcher::simdPath()
{
#if defined(__AVX512BW__)
  return "AVX-512BW";
#elif defined(__AVX2__)
  return "AVX2";
#elif defined(__SSE2__)
  return "SSE2";
#else
  return "scalar";
#endif
}

const std::vector<SupportPoint>& ElasMatcher::supportPoints() const
{
  return impl_->support;
}

cv::Mat ElasMatcher::match(const cv::Mat& left, const cv::Mat& right)
{
  cv::Mat disparity;
  match(left, right, &disparity);
  return disparity;
}

void ElasMatcher::match(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity_out)
{
  std::ostringstream why;
  if (left.empty() || right.empty())
  {
    why << "empty image";
  }
  else if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
  {
    why << "images must be CV_8UC1 (mono8), got types " << left.type() << " and " << right.type();
  }
  else if (left.size() != right.size())
  {
    why << "image sizes differ: " << left.cols << "x" << left.rows << " and " << right.cols << "x"
        << right.rows;
  }
  else if (std::min(left.cols, left.rows) < minImageSize())
  {
    why << "image " << left.cols << "x" << left.rows << " is smaller than the minimum "
        << minImageSize() << "x" << minImageSize();
  }
  else if (config_.disp_max_px >= left.cols)
  {
    why << "disp_max_px (" << config_.disp_max_px << ") must be smaller than the image width ("
        << left.cols << ")";
  }
  if (!why.str().empty())
  {
    throw std::invalid_argument("ElasMatcher::match: " + why.str());
  }

  Impl& m = *impl_;
  const cv::Size size = left.size();
  const int pad = (config_.disp_max_px + 16) / 16 * 16;
  const int threads = config_.threads;
  elas::parallelTasks(threads, 2,
                      [&](int i)
                      {
                        if (i == 0)
                        {
                          elas::computeDescriptors(left, pad, &m.workspace, &m.left_descriptors);
                        }
                        else
                        {
                          elas::computeDescriptors(right, pad, &m.workspace_right,
                                                   &m.right_descriptors);
                        }
                      });

  // Sec. 3.1
  m.support = elas::computeSupportPoints(m.left_descriptors, m.right_descriptors, config_, threads);
  disparity_out->create(size, CV_32F);
  cv::Mat& disparity = *disparity_out;
  if (m.support.size() < 3)
  {
    disparity.setTo(kInvalidDisparity);
    return;
  }
  std::vector<SupportPoint> right_support = elas::toRightImage(m.support);
  if (config_.add_border_support)
  {
    elas::addBorderSupport(size, config_.candidate_step_px, &m.support);
    elas::addBorderSupport(size, config_.candidate_step_px, &right_support);
  }

  // Sec. 3.2, for the left image and the right one (needed by the left-right check).
  elas::parallelTasks(
      threads, 2,
      [&](int i)
      {
        const std::vector<SupportPoint>& points = i == 0 ? m.support : right_support;
        elas::rasterizePrior(points, elas::triangulate(points, size), size,
                             i == 0 ? &m.prior : &m.prior_right);
        elas::buildCandidateGrid(points, size, config_, i == 0 ? &m.grid : &m.grid_right);
      });
  elas::matchDense(m.left_descriptors, m.right_descriptors, true, m.prior, m.grid, config_, threads,
                   &disparity);
  elas::matchDense(m.right_descriptors, m.left_descriptors, false, m.prior_right, m.grid_right,
                   config_, threads, &m.disparity_right);

  // Post-processing
  elas::leftRightCheck(m.disparity_right, config_.lr_threshold_px, &disparity);
  elas::removeSmallSegments(config_.speckle_sim_threshold_px, config_.speckle_size_px, &m.workspace,
                            &disparity);
  if (config_.fill_check_cost > 0)
  {
    // The pixels the matching itself gave, before anything is filled in.
    cv::compare(disparity, 0.0f, m.matched, cv::CMP_GE);
  }
  elas::GapFill fill;
  fill.max_width_px = config_.ipol_gap_width_px;
  fill.discon_threshold_px = config_.discon_threshold_px;
  fill.across_discontinuities = config_.ipol_fill_occlusions;
  fill.from_border = config_.ipol_fill_border;
  elas::interpolateGaps(fill, &disparity);
  if (config_.fill_check_cost > 0)
  {
    elas::FillCheck check;
    check.max_cost = config_.fill_check_cost * elas::kDescriptorBytes;
    check.band_run_px = config_.band_extension_run_px;
    check.similarity_px = config_.speckle_sim_threshold_px;
    elas::checkFilledPixels(m.left_descriptors, m.right_descriptors, m.matched, check, &disparity);
  }
  if (config_.filter_median)
  {
    elas::medianFilter(&m.workspace, &disparity);
  }
  if (config_.filter_adaptive_mean)
  {
    elas::adaptiveMean(left, config_.adaptive_mean_intensity_threshold, config_.discon_threshold_px,
                       &m.workspace, &disparity);
  }
}

}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
