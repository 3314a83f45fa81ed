// ELAS-style dense stereo matcher after Geiger, Roser and Urtasun, "Efficient Large-Scale
// Stereo Matching", ACCV 2010 (written from the paper's description; libelas is not used).
// Section numbers below are the paper's (3.1 support points, 3.2 generative model); the
// post-processing is the one its experiments describe. Formulas are quoted rather than
// numbered.
//
// Pipeline:
//   Sec. 3.1  Sobel descriptors: 16 bytes of horizontal/vertical Sobel responses per pixel,
//             compared with the L1 distance.
//   Sec. 3.1  Support points: candidates on a regular grid, matched over the whole range,
//             kept when unique, textured and left-right consistent; inconsistent and
//             redundant points removed.
//   Sec. 3.2  Prior: Delaunay triangulation of the support points gives a piecewise-planar
//             disparity mu(u, v); each pixel takes the MAP disparity of the generative model:
//             E(d) = beta |f_l - f_r(d)|_1 - log(gamma + exp(-(d - mu)^2 / (2 sigma^2))),
//             searched over [mu - sradius, mu + sradius] and the support disparities of the
//             pixel's grid cell.
//   Post-processing: left-right check, removal of small segments, gap
//             interpolation, check of the filled pixels against the images (robotics
//             preset), adaptive mean or median filter; sub-pixel disparity.
//
// Input: a rectified pair, CV_8UC1, same size. Output: CV_32FC1 left disparity in pixels,
// kInvalidDisparity where none. One thread unless ElasConfig::threads says more (same result);
// an ElasMatcher is NOT thread-safe (it reuses its buffers between calls): use one instance
// per calling thread.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

// The depth benchmark links this code twice, compiled for two instruction sets (the default
// portable build and a -march=native one), to time both in one run: each build defines its
// symbols in its own inline namespace, invisible to users (vision::ElasMatcher either way).
#ifndef SURFACE_TELEOP_ELAS_BUILD
#define SURFACE_TELEOP_ELAS_BUILD default_build
#endif

namespace surface_teleop
{
namespace vision
{
inline namespace SURFACE_TELEOP_ELAS_BUILD
{
// Disparity of a pixel that has none (occluded, untextured, rejected).
constexpr float kInvalidDisparity = -1.0f;

inline bool isValidDisparity(float d)
{
  return d >= 0.0f;
}

// Two parameter sets. Both match every pixel and fill the gaps (interpolation between
// supported ends, the background across depth edges, the border from its one end).
// MIDDLEBURY keeps every filled pixel (100 % density, as benchmarks count a missing pixel as
// wrong); ROBOTICS keeps a filled pixel only when the images agree with it (fill_check_cost):
// half-occlusions and holes filled with the wrong surface stay invalid, textureless surfaces
// between supported ends are kept, and the left band without a partner keeps only the
// extension of a surface matched next to it (band_extension_run_px).
enum class ElasPreset
{
  kRobotics,
  kMiddlebury
};

struct ElasConfig
{
  // Search range, pixels, inclusive. disp_max_px must be smaller than the image width.
  int disp_min_px = 0;
  int disp_max_px = 63;

  // --- Sec. 3.1: support points ---
  // Spacing of the grid of support-point candidates.
  int candidate_step_px = 10;
  // A candidate is unique when its best cost < support_ratio x its second-best cost (the
  // second best is taken more than 1 px away from the best, whose neighbours are always close).
  double support_ratio = 0.95;
  // Minimum texture of a candidate: mean absolute Sobel response over its descriptor (the
  // descriptor's bytes are Sobel / 2, so 10 is a 20-level Sobel response).
  int support_texture = 3;
  // Support points and dense pixels are kept only when the left and right matches agree
  // within this many pixels.
  double lr_threshold_px = 1.0;
  // Inconsistent support points: a point needs at least incon_min_support neighbours within
  // incon_window_cells grid cells whose disparity is within incon_threshold_px of its own.
  int incon_window_cells = 5;
  double incon_threshold_px = 5.0;
  int incon_min_support = 5;
  // Redundant support points: a point whose nearest neighbours on both sides along a grid row
  // (or column), within redun_max_dist_cells, have a disparity within redun_threshold_px adds
  // nothing to the piecewise-planar prior and is dropped.
  int redun_max_dist_cells = 8;
  double redun_threshold_px = 1.0;
  // Extend the support to the image border (each border point copies the disparity of the
  // nearest support point) so that the triangulation covers the whole image.
  bool add_border_support = true;

  // --- Sec. 3.2: dense matching ---
  // Cell size of the grid of candidate disparities.
  int grid_size_px = 20;
  // Each support disparity d adds [d - r, d + r] to the candidates of its cell and of the 8
  // neighbouring cells.
  int grid_disp_radius_px = 0;
  // Likelihood exp(-beta |f_l - f_r|_1): weight of the descriptor L1 distance (in descriptor units)
  // in the energy.
  double beta = 0.06;
  // Prior gamma + exp(-(d - mu)^2 / (2 sigma^2)): weight of its uniform part, which lets a pixel
  // leave the plane.
  double gamma = 5.0;
  // Prior: standard deviation of its Gaussian part around the plane's disparity, <= 4.
  double sigma_px = 1.0;
  // Search radius around the plane's disparity mu.
  int sradius_px = 3;
  // Pixels whose descriptor texture (same unit as support_texture) is below this are not
  // matched (left invalid); 0 matches every pixel.
  int match_texture = 0;
  // Sub-pixel disparity by an equiangular fit of the L1 energy at d - 1, d, d + 1.
  bool subpixel = true;

  // --- post-processing ---
  // Small segments: 4-connected regions whose neighbours differ by at most
  // speckle_sim_threshold_px, with fewer than speckle_size_px pixels, are removed.
  double speckle_sim_threshold_px = 1.0;
  int speckle_size_px = 200;
  // Gap interpolation along rows then columns: runs of invalid pixels up to this width are
  // filled (linearly when both ends agree within discon_threshold_px, otherwise with the
  // lower end, the background, as half-occlusions belong to it). Runs touching the image
  // border are filled with their single end. A width >= the image size fills everything.
  int ipol_gap_width_px = 1 << 20;
  double discon_threshold_px = 3.0;
  // Whether a gap whose ends disagree (a half-occlusion) takes the background end, and whether
  // a run touching the image border takes its one end; when false they stay invalid.
  bool ipol_fill_occlusions = true;
  bool ipol_fill_border = true;
  // 3x3 median filter of the final disparity.
  bool filter_median = false;
  // Adaptive mean: horizontal then vertical weighted mean over +-3 px, each neighbour
  // weighted by max(0, 1 - |I_p - I_q| / adaptive_mean_intensity_threshold) (so it does not
  // blend across intensity edges, where depth edges usually are) and ignored when its
  // disparity differs by more than discon_threshold_px.
  bool filter_adaptive_mean = true;
  double adaptive_mean_intensity_threshold = 12.0;

  // Check of the filled pixels (those the gap interpolation gave a disparity): a filled pixel
  // keeps it only when its partner in the right image at that disparity (+-1 px) is inside the
  // image and the two descriptors differ by at most fill_check_cost per byte (descriptor
  // units: Sobel / 2); 0 keeps every filled pixel. A textureless surface passes (any partner
  // looks alike), a half-occlusion or a hole filled with the wrong surface does not; a pixel
  // of the left band whose partner would lie outside the right image passes only as
  // band_extension_run_px says. Done before the final filter.
  int fill_check_cost = 4;
  // Left band of the check: a filled pixel whose partner would lie left of the right image
  // (d > u, nothing to compare it with) keeps its disparity only when it extends the surface
  // matched on its right: the first matched pixel right of it and the band_extension_run_px - 1
  // after it matched, all within speckle_sim_threshold_px of each other and of the filled value
  // (the row's interpolation copies that surface into the band). 0 leaves the band invalid.
  int band_extension_run_px = 8;

  // --- execution ---
  // Threads of one match() call (bands of rows; the left and right images in parallel). The
  // result does not depend on it.
  int threads = 1;

  static ElasConfig fromPreset(ElasPreset preset);
};

// Empty when valid, else the first bad field and why.
std::string validate(const ElasConfig& config);

// "robotics" / "middlebury" (also "filling", "benchmark"). False when unknown.
bool presetFromName(const std::string& name, ElasPreset* preset);

// A support point of the left image (Sec. 3.1): pixel (u, v) and its disparity.
struct SupportPoint
{
  float u = 0.0f;
  float v = 0.0f;
  float d = 0.0f;
};

class ElasMatcher
{
public:
  // Throws std::invalid_argument naming the bad field when validate(config) fails.
  explicit ElasMatcher(const ElasConfig& config = ElasConfig());
  ~ElasMatcher();
  ElasMatcher(const ElasMatcher&) = delete;
  ElasMatcher& operator=(const ElasMatcher&) = delete;

  // Left disparity (CV_32FC1, pixels, kInvalidDisparity where none). Throws
  // std::invalid_argument when the images are empty, not CV_8UC1, of different sizes,
  // smaller than minImageSize() or not wider than disp_max_px. A pair without any support
  // (blank images) gives an all-invalid map.
  cv::Mat match(const cv::Mat& left, const cv::Mat& right);
  // Same, into *disparity, whose buffer is reused when it already has the right size (what a
  // stream of frames wants: a fresh buffer costs page faults).
  void match(const cv::Mat& left, const cv::Mat& right, cv::Mat* disparity);

  // Support points of the last match() call, after the removal steps, with the border points
  // when add_border_support (for diagnostics).
  const std::vector<SupportPoint>& supportPoints() const;

  const ElasConfig& config() const
  {
    return config_;
  }

  // Smallest image side the descriptors and support windows fit in.
  static int minImageSize();
  // The vector path this build of the library compiled: "AVX-512BW", "AVX2", "SSE2" or
  // "scalar" (set by the compiler flags, see cmake/vision.cmake).
  static const char* simdPath();

private:
  struct Impl;
  ElasConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
