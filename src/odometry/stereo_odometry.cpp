#include "surface_teleop/odometry/stereo_odometry.h"

#include "surface_teleop/odometry/pose_refinement.h"
#include "surface_teleop/odometry/window_adjustment.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace surface_teleop
{
namespace odometry
{
namespace
{
double rotationAngle(const Eigen::Matrix3d& R)
{
  return Eigen::AngleAxisd(R).angle();
}

std::string formatted(const char* format, double a, double b = 0.0)
{
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

// Standard deviation of the image's noise (Immerkaer's operator, the difference of two
// Laplacians, cancels smooth content: for white noise n its response has deviation 6 n), from
// the median of |response| on every fourth row so that edges and texture barely bias it.
double estimateNoise(const cv::Mat& image)
{
  std::vector<int> responses;
  responses.reserve(static_cast<size_t>(image.rows / 4 + 1) * (image.cols / 2 + 1));
  for (int y = 1; y + 1 < image.rows; y += 4)
  {
    const std::uint8_t* up = image.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* mid = image.ptr<std::uint8_t>(y);
    const std::uint8_t* down = image.ptr<std::uint8_t>(y + 1);
    for (int x = 1; x + 1 < image.cols; x += 2)
    {
      const int r = up[x - 1] - 2 * up[x] + up[x + 1] - 2 * (mid[x - 1] - 2 * mid[x] + mid[x + 1]) +
                    down[x - 1] - 2 * down[x] + down[x + 1];
      responses.push_back(std::abs(r));
    }
  }
  if (responses.empty())
    return 0.0;
  auto middle = responses.begin() + responses.size() / 2;
  std::nth_element(responses.begin(), middle, responses.end());
  // Median of |N(0, s)| is 0.6745 s; the 8-bit quantisation adds 1/12 gray^2.
  const double sigma = *middle / (6.0 * 0.6745);
  return std::sqrt(sigma * sigma + 1.0 / 12.0);
}

// Standard deviation of the side x side patch centred on (u, v) (inside the image).
double patchDeviation(const cv::Mat& image, int u, int v, int side)
{
  const int h = side / 2;
  double sum = 0.0, sum_sq = 0.0;
  for (int r = v - h; r <= v + h; ++r)
  {
    const std::uint8_t* row = image.ptr<std::uint8_t>(r);
    for (int c = u - h; c <= u + h; ++c)
    {
      sum += row[c];
      sum_sq += static_cast<double>(row[c]) * row[c];
    }
  }
  const double n = static_cast<double>(side) * side;
  return std::sqrt(std::max(0.0, sum_sq / n - (sum / n) * (sum / n)));
}

template <typename T>
void check(std::ostringstream& why, bool ok, const char* field, const char* rule, T value)
{
  if (why.tellp() == 0 && !ok)
    why << field << " must be " << rule << " (got " << value << ")";
}
}  // namespace

const char* toString(StereoOdometry::State state)
{
  switch (state)
  {
    case StereoOdometry::State::kOk:
      return "OK";
    case StereoOdometry::State::kLost:
      return "LOST";
    case StereoOdometry::State::kReinitializing:
      return "REINITIALIZING";
  }
  return "UNKNOWN";
}

std::string validate(const StereoOdometryConfig& c)
{
  std::ostringstream why;
  check(why, c.grid_cols >= 1 && c.grid_cols <= 64, "grid_cols", "in [1, 64]", c.grid_cols);
  check(why, c.grid_rows >= 1 && c.grid_rows <= 64, "grid_rows", "in [1, 64]", c.grid_rows);
  check(why, c.max_features_per_cell >= 1, "max_features_per_cell", ">= 1",
        c.max_features_per_cell);
  check(why, c.fast_threshold_gray >= 1 && c.fast_threshold_gray <= 255, "fast_threshold_gray",
        "in [1, 255]", c.fast_threshold_gray);
  check(why, c.min_fast_threshold_gray >= 1 && c.min_fast_threshold_gray <= c.fast_threshold_gray,
        "min_fast_threshold_gray", "in [1, fast_threshold_gray]", c.min_fast_threshold_gray);
  check(why, c.fast_noise_factor >= 0.0, "fast_noise_factor", ">= 0", c.fast_noise_factor);
  check(why, c.min_patch_contrast_noise_ratio >= 0.0, "min_patch_contrast_noise_ratio", ">= 0",
        c.min_patch_contrast_noise_ratio);
  check(why, c.min_feature_distance_px >= 1.0, "min_feature_distance_px", ">= 1",
        c.min_feature_distance_px);
  check(why, c.border_px >= 0, "border_px", ">= 0", c.border_px);
  check(why, c.klt_window_px >= 5 && c.klt_window_px % 2 == 1, "klt_window_px", "odd and >= 5",
        c.klt_window_px);
  check(why, c.klt_pyramid_levels >= 0 && c.klt_pyramid_levels <= 6, "klt_pyramid_levels",
        "in [0, 6]", c.klt_pyramid_levels);
  check(why, c.klt_iterations >= 1, "klt_iterations", ">= 1", c.klt_iterations);
  check(why, c.max_forward_backward_error_px > 0.0, "max_forward_backward_error_px", "> 0",
        c.max_forward_backward_error_px);
  check(why, c.reference_klt_levels >= 0 && c.reference_klt_levels <= c.klt_pyramid_levels,
        "reference_klt_levels", "in [0, klt_pyramid_levels]", c.reference_klt_levels);
  check(why, c.warp_min_rotation_rad >= 0.0 && c.warp_min_rotation_rad < M_PI / 2,
        "warp_min_rotation_rad", "in [0, pi/2)", c.warp_min_rotation_rad);
  check(why, c.max_stereo_row_error_px > 0.0, "max_stereo_row_error_px", "> 0",
        c.max_stereo_row_error_px);
  check(why, c.min_disparity_px > 0.0, "min_disparity_px", "> 0", c.min_disparity_px);
  check(why, c.max_disparity_px > c.min_disparity_px, "max_disparity_px", "> min_disparity_px",
        c.max_disparity_px);
  check(why,
        !std::isnan(c.min_landmark_z_m) &&
            c.min_landmark_z_m < std::numeric_limits<double>::infinity(),
        "min_landmark_z_m", "a height or -inf", c.min_landmark_z_m);
  check(why, c.stereo_patch_px >= 3 && c.stereo_patch_px <= 31 && c.stereo_patch_px % 2 == 1,
        "stereo_patch_px", "odd and in [3, 31]", c.stereo_patch_px);
  check(why, c.min_stereo_score > 0.0 && c.min_stereo_score < 1.0, "min_stereo_score", "in (0, 1)",
        c.min_stereo_score);
  check(why, c.stereo_uniqueness_ratio > 0.0 && c.stereo_uniqueness_ratio <= 1.0,
        "stereo_uniqueness_ratio", "in (0, 1]", c.stereo_uniqueness_ratio);
  check(why, c.ransac_threshold_px > 0.0, "ransac_threshold_px", "> 0", c.ransac_threshold_px);
  check(why, c.ransac_iterations >= 1, "ransac_iterations", ">= 1", c.ransac_iterations);
  check(why, c.ransac_confidence > 0.0 && c.ransac_confidence < 1.0, "ransac_confidence",
        "in (0, 1)", c.ransac_confidence);
  check(why, c.min_inliers >= 6, "min_inliers", ">= 6", c.min_inliers);
  check(why, c.huber_threshold_px > 0.0, "huber_threshold_px", "> 0", c.huber_threshold_px);
  check(why, c.refinement_iterations >= 1, "refinement_iterations", ">= 1",
        c.refinement_iterations);
  check(why, c.max_inlier_error_px > 0.0, "max_inlier_error_px", "> 0", c.max_inlier_error_px);
  check(why, c.keyframe_inlier_ratio > 0.0 && c.keyframe_inlier_ratio < 1.0,
        "keyframe_inlier_ratio", "in (0, 1)", c.keyframe_inlier_ratio);
  check(why, c.min_keyframe_inliers >= c.min_inliers, "min_keyframe_inliers", ">= min_inliers",
        c.min_keyframe_inliers);
  check(why, c.keyframe_refill_ratio > 0.0 && c.keyframe_refill_ratio <= 1.0,
        "keyframe_refill_ratio", "in (0, 1]", c.keyframe_refill_ratio);
  check(why, c.keyframe_max_translation_m > 0.0, "keyframe_max_translation_m", "> 0",
        c.keyframe_max_translation_m);
  check(why, c.keyframe_max_rotation_rad > 0.0, "keyframe_max_rotation_rad", "> 0",
        c.keyframe_max_rotation_rad);
  check(why, c.window_keyframes >= 1 && c.window_keyframes <= 20, "window_keyframes", "in [1, 20]",
        c.window_keyframes);
  check(why, c.window_iterations >= 1, "window_iterations", ">= 1", c.window_iterations);
  check(why, c.window_max_error_px > 0.0, "window_max_error_px", "> 0", c.window_max_error_px);
  check(why, c.tilt_prior_std_rad >= 0.0, "tilt_prior_std_rad", ">= 0", c.tilt_prior_std_rad);
  check(why, c.tilt_prior_pixel_sigma_px > 0.0, "tilt_prior_pixel_sigma_px", "> 0",
        c.tilt_prior_pixel_sigma_px);
  check(why, c.min_features >= c.min_inliers, "min_features", ">= min_inliers", c.min_features);
  check(why, c.min_mean_gray >= 0.0 && c.min_mean_gray < c.max_mean_gray, "min_mean_gray",
        "in [0, max_mean_gray)", c.min_mean_gray);
  check(why, c.max_mean_gray <= 255.0, "max_mean_gray", "<= 255", c.max_mean_gray);
  check(why, c.max_speed_mps > 0.0, "max_speed_mps", "> 0", c.max_speed_mps);
  check(why, c.max_angular_speed_rad_s > 0.0, "max_angular_speed_rad_s", "> 0",
        c.max_angular_speed_rad_s);
  check(why, c.max_frame_gap_s > 0.0, "max_frame_gap_s", "> 0", c.max_frame_gap_s);
  check(why, c.min_pixel_sigma_px > 0.0, "min_pixel_sigma_px", "> 0", c.min_pixel_sigma_px);
  check(why, c.keyframe_translation_noise_ratio >= 0.0, "keyframe_translation_noise_ratio", ">= 0",
        c.keyframe_translation_noise_ratio);
  check(why, c.keyframe_rotation_noise_ratio >= 0.0, "keyframe_rotation_noise_ratio", ">= 0",
        c.keyframe_rotation_noise_ratio);
  return why.str();
}

StereoOdometry::StereoOdometry(const vision::StereoCameraConfig& camera,
                               const Eigen::Isometry3d& T_B_C, const Config& config)
  : camera_(camera), T_B_C_(T_B_C), config_(config)
{
  std::string why = vision::validate(camera);
  if (why.empty())
    why = validate(config);
  if (!why.empty())
    throw std::invalid_argument("StereoOdometry: " + why);
}

void StereoOdometry::reset(const Eigen::Isometry3d& T_M_B, const Matrix6d& covariance)
{
  T_M_B_anchor_ = T_M_B;
  anchor_covariance_ = covariance;
  initialize_next_ = true;
  anchored_ = true;
  clearLocalMap();
  last_tracks_.clear();
  has_last_stamp_ = false;
  T_Cprev_C_last_ = Eigen::Isometry3d::Identity();
  last_dt_s_ = 0.0;
}

void StereoOdometry::clearLocalMap()
{
  landmarks_.clear();
  adjustment_pending_ = false;
  window_points_.clear();
  window_.clear();
  reference_views_.clear();
}

StereoOdometry::Result StereoOdometry::fail(Result result, const std::string& reason)
{
  result.state = State::kLost;
  result.reason = reason;
  result.T_M_B = Eigen::Isometry3d::Identity();
  anchored_ = false;
  initialize_next_ = false;
  clearLocalMap();
  has_last_stamp_ = false;
  return result;
}

std::string StereoOdometry::checkInput(const cv::Mat& left, const cv::Mat& right, double* mean_left,
                                       double* mean_right) const
{
  std::ostringstream why;
  if (left.empty() || right.empty())
    why << "empty image";
  else if (left.type() != CV_8UC1 || right.type() != CV_8UC1)
    why << "images must be mono8";
  else if (left.cols != camera_.width_px || left.rows != camera_.height_px ||
           right.size() != left.size())
    why << "image size mismatch: left " << left.cols << "x" << left.rows << ", right " << right.cols
        << "x" << right.rows << ", camera " << camera_.width_px << "x" << camera_.height_px;
  if (!why.str().empty())
    return why.str();
  for (const cv::Mat* image : {&left, &right})
  {
    const double mean = cv::mean(*image)[0];
    *(image == &left ? mean_left : mean_right) = mean;
    const char* side = image == &left ? "left" : "right";
    if (mean < config_.min_mean_gray)
      return formatted("black image (", 0.0) + side + formatted(" mean gray %.1f)", mean);
    if (mean > config_.max_mean_gray)
      return formatted("saturated image (", 0.0) + side + formatted(" mean gray %.1f)", mean);
  }
  return std::string();
}

void StereoOdometry::buildPyramid(const cv::Mat& image, std::vector<cv::Mat>* pyramid) const
{
  cv::buildOpticalFlowPyramid(image, *pyramid,
                              cv::Size(config_.klt_window_px, config_.klt_window_px),
                              config_.klt_pyramid_levels, true);
}

std::vector<cv::Point2f> StereoOdometry::detectCorners(const cv::Mat& left, double noise_gray) const
{
  // eVO spreads its corners over a grid so that the pose is conditioned by the whole field
  // of view: per cell, the strongest FAST corners away from the tracked landmarks. The cells
  // of bland paint have none at the usual threshold: FAST runs at a floor tied to the image's
  // noise and each cell takes its best, strongest first, so a textured cell keeps exactly the
  // corners it had while a bland one takes the weak corners that still stand out of the noise.
  const int cols = config_.grid_cols, rows = config_.grid_rows;
  const double cell_w = static_cast<double>(left.cols) / cols;
  const double cell_h = static_cast<double>(left.rows) / rows;
  std::vector<int> occupancy(cols * rows, 0);
  cv::Mat taken(left.size(), CV_8UC1, cv::Scalar(0));
  const int radius = static_cast<int>(std::ceil(config_.min_feature_distance_px));
  for (const Landmark& l : landmarks_)
  {
    const int c = std::clamp(static_cast<int>(l.pixel.x / cell_w), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(l.pixel.y / cell_h), 0, rows - 1);
    ++occupancy[r * cols + c];
    cv::circle(taken, l.pixel, radius, cv::Scalar(255), -1);
  }

  const int threshold =
      std::clamp(static_cast<int>(std::ceil(config_.fast_noise_factor * noise_gray)),
                 config_.min_fast_threshold_gray, config_.fast_threshold_gray);
  const double min_deviation = config_.min_patch_contrast_noise_ratio * noise_gray;
  const int patch_h = config_.stereo_patch_px / 2;
  std::vector<cv::KeyPoint> keypoints;
  cv::FAST(left, keypoints, threshold, true);
  std::sort(keypoints.begin(), keypoints.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  std::vector<cv::Point2f> corners;
  const int b = config_.border_px;
  for (const cv::KeyPoint& k : keypoints)
  {
    const int x = static_cast<int>(k.pt.x), y = static_cast<int>(k.pt.y);
    if (x < b || y < b || x >= left.cols - b || y >= left.rows - b)
      continue;
    const int cell = std::clamp(static_cast<int>(y / cell_h), 0, rows - 1) * cols +
                     std::clamp(static_cast<int>(x / cell_w), 0, cols - 1);
    if (occupancy[cell] >= config_.max_features_per_cell || taken.at<std::uint8_t>(y, x))
      continue;
    if (k.response < config_.fast_threshold_gray &&
        (x < patch_h || y < patch_h || x + patch_h >= left.cols || y + patch_h >= left.rows ||
         patchDeviation(left, x, y, config_.stereo_patch_px) < min_deviation))
      continue;
    ++occupancy[cell];
    cv::circle(taken, k.pt, radius, cv::Scalar(255), -1);
    corners.push_back(k.pt);
  }
  return corners;
}

int StereoOdometry::addLandmarks(const cv::Mat& left, const cv::Mat& right,
                                 const Eigen::Isometry3d& T_M_C)
{
  const std::vector<cv::Point2f> corners = detectCorners(left, estimateNoise(left));
  if (corners.empty())
    return 0;

  // Stereo matching (eVO's mapping step): a ZNCC search along the rectified row over the
  // whole disparity range, accepted only when unambiguous (the cladding's ribs and the
  // brick courses repeat along the row), then a sub-pixel LK refinement of that match.
  std::vector<cv::Point2f> left_points;
  std::vector<float> searched;
  for (const cv::Point2f& corner : corners)
  {
    float disparity;
    if (!rowSearch(left, right, corner, &disparity))
      continue;
    left_points.push_back(corner);
    searched.push_back(disparity);
  }
  const std::vector<double> right_u = refineInRight(last_pyramid_, right, left_points, searched);

  int added = 0;
  for (size_t i = 0; i < left_points.size(); ++i)
  {
    if (right_u[i] < 0.0)
      continue;
    const double disparity = left_points[i].x - right_u[i];
    // Triangulation in the rectified pair: Z = fx b / d.
    const double z = camera_.fx_px * camera_.baseline_m / disparity;
    const Eigen::Vector3d p_C((left_points[i].x - camera_.cx_px) * z / camera_.fx_px,
                              (left_points[i].y - camera_.cy_px) * z / camera_.fy_px, z);
    const Eigen::Vector3d p_M = T_M_C * p_C;
    if (p_M.z() < config_.min_landmark_z_m)
      continue;
    landmarks_.push_back(
        Landmark{p_M, left_points[i], true, next_landmark_id_++, keyframe_id_, left_points[i]});
    if (windowEnabled())
      observe(landmarks_.back(), right_u[i]);
    ++added;
  }
  return added;
}

std::vector<double> StereoOdometry::matchTrackedInRight(const cv::Mat& right,
                                                        const Eigen::Isometry3d& T_M_C) const
{
  // The disparity the landmark's position predicts seeds a one-level LK from the left pixel;
  // the match must keep to the row and to that disparity within a pixel, as a new landmark's.
  std::vector<double> right_u(landmarks_.size(), -1.0);
  std::vector<cv::Point2f> left_points;
  std::vector<size_t> index;
  std::vector<float> predicted;
  const Eigen::Isometry3d T_C_M = T_M_C.inverse();
  for (size_t i = 0; i < landmarks_.size(); ++i)
  {
    const Eigen::Vector3d p_C = T_C_M * landmarks_[i].p_M;
    if (p_C.z() <= 0.1)
      continue;
    const double disparity = camera_.fx_px * camera_.baseline_m / p_C.z();
    const cv::Point2f& pixel = landmarks_[i].pixel;
    if (disparity < config_.min_disparity_px || disparity > config_.max_disparity_px ||
        pixel.x - disparity < config_.border_px * 0.5)
      continue;
    left_points.push_back(pixel);
    predicted.push_back(static_cast<float>(disparity));
    index.push_back(i);
  }
  const std::vector<double> matched = refineInRight(last_pyramid_, right, left_points, predicted);
  for (size_t k = 0; k < matched.size(); ++k)
    right_u[index[k]] = matched[k];
  return right_u;
}

void StereoOdometry::observe(const Landmark& landmark, double right_u)
{
  auto it = window_points_.find(landmark.id);
  if (it == window_points_.end())
    it = window_points_.emplace(landmark.id, WindowPoint{landmark.p_M, {}}).first;
  it->second.observations.push_back(KeyframeObservation{
      keyframe_id_, Eigen::Vector2d(landmark.pixel.x, landmark.pixel.y), right_u});
}

cv::Mat StereoOdometry::scaledRight(const cv::Mat& right) const
{
  // A new buffer: convertTo into a header of the caller's image would scale it in place.
  cv::Mat right_scaled;
  if (std::abs(right_gain_ - 1.0) > 1e-3)
    right.convertTo(right_scaled, CV_8U, right_gain_);
  else
    right_scaled = right;
  return right_scaled;
}

Eigen::Isometry3d StereoOdometry::addKeyframe(const cv::Mat& left, const cv::Mat& right_scaled,
                                              const Eigen::Isometry3d& T_M_C, int* added)
{
  if (windowEnabled())
  {
    const std::vector<double> right_u = matchTrackedInRight(right_scaled, T_M_C);
    for (size_t i = 0; i < landmarks_.size(); ++i)
      observe(landmarks_[i], right_u[i]);
  }
  if (config_.rereference_at_keyframes)
    for (Landmark& l : landmarks_)
    {
      l.reference_keyframe = keyframe_id_;
      l.reference_pixel = l.pixel;
    }
  *added = addLandmarks(left, right_scaled, T_M_C);
  if (config_.track_from_reference && !landmarks_.empty())
    reference_views_[keyframe_id_] = ReferenceView{last_pyramid_, T_M_C.linear()};
  if (!windowEnabled())
    return T_M_C;

  window_.push_back(WindowKeyframeState{keyframe_id_, T_M_C, frame_has_up_, frame_up_C_});
  while (static_cast<int>(window_.size()) > config_.window_keyframes)
  {
    const std::uint32_t oldest = window_.front().id;
    window_.pop_front();
    for (auto it = window_points_.begin(); it != window_points_.end();)
    {
      std::vector<KeyframeObservation>& o = it->second.observations;
      o.erase(std::remove_if(o.begin(), o.end(),
                             [oldest](const KeyframeObservation& x)
                             { return x.keyframe_id == oldest; }),
              o.end());
      it = o.empty() ? window_points_.erase(it) : std::next(it);
    }
  }
  // The adjustment runs at the start of the next frame (eVO's mapping thread, on one core): a
  // keyframe's frame already pays for the new corners' stereo matching.
  adjustment_pending_ = window_.size() >= 2;
  return window_.back().T_M_C;
}

void StereoOdometry::adjustWindowedKeyframes()
{
  // The window in adjustWindow's terms: keyframes by position (the oldest held), landmarks in
  // the order of window_points_.
  std::vector<WindowKeyframe> keyframes;
  for (const WindowKeyframeState& k : window_)
    keyframes.push_back(WindowKeyframe{k.T_M_C, keyframes.empty(), k.has_up, k.up_C});
  const std::uint32_t first_id = window_.front().id;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::uint64_t> ids;
  std::vector<WindowObservation> observations;
  points.reserve(window_points_.size());
  ids.reserve(window_points_.size());
  for (const auto& [id, point] : window_points_)
  {
    // A landmark seen at one keyframe only is fitted exactly by its own position: it tells the
    // poses nothing and is left out.
    if (point.observations.size() < 2)
      continue;
    for (const KeyframeObservation& o : point.observations)
      observations.push_back(WindowObservation{static_cast<int>(o.keyframe_id - first_id),
                                               static_cast<int>(points.size()), o.pixel,
                                               o.right_u});
    ids.push_back(id);
    points.push_back(point.p_M);
  }
  WindowAdjustmentConfig adjustment;
  adjustment.iterations = config_.window_iterations;
  adjustment.huber_threshold_px = config_.huber_threshold_px;
  adjustment.tilt_std_rad = config_.tilt_prior_std_rad;
  adjustment.pixel_sigma_px = config_.tilt_prior_pixel_sigma_px;
  if (!adjustWindow(camera_, observations, &keyframes, &points, adjustment).valid)
    return;

  // With the gravity prior the whole window may turn: a landmark seen at one keyframe only,
  // left out, turns with its keyframe rather than stay behind in the old tilt. (Without the
  // prior, moving them with their keyframe's small corrections was measured not to help:
  // bench_vo cylinder 3.6 -> 4.8 cm, plane 5.3 -> 4.9 cm.)
  std::vector<Eigen::Isometry3d> moved(window_.size());
  for (size_t k = 0; k < window_.size(); ++k)
  {
    moved[k] = keyframes[k].T_M_C * window_[k].T_M_C.inverse();
    window_[k].T_M_C = keyframes[k].T_M_C;
  }
  if (adjustment.tilt_std_rad > 0.0)
    for (auto& [id, point] : window_points_)
      if (point.observations.size() == 1)
        point.p_M = moved[point.observations.front().keyframe_id - first_id] * point.p_M;
  // Back into the window, without the observations the adjusted window does not explain.
  for (size_t j = 0; j < ids.size(); ++j)
  {
    WindowPoint& point = window_points_[ids[j]];
    point.p_M = points[j];
    std::vector<KeyframeObservation>& o = point.observations;
    o.erase(std::remove_if(o.begin(), o.end(),
                           [&](const KeyframeObservation& x)
                           {
                             const WindowObservation w{0, 0, x.pixel, x.right_u};
                             return observationError(camera_, w,
                                                     keyframes[x.keyframe_id - first_id].T_M_C,
                                                     points[j]) > config_.window_max_error_px;
                           }),
            o.end());
    if (o.empty())
      window_points_.erase(ids[j]);
  }
  // The tracked landmarks follow; one no longer explained at this keyframe stops.
  size_t kept = 0;
  for (size_t i = 0; i < landmarks_.size(); ++i)
  {
    const auto it = window_points_.find(landmarks_[i].id);
    if (it == window_points_.end() || it->second.observations.back().keyframe_id != keyframe_id_)
      continue;
    landmarks_[kept] = landmarks_[i];
    landmarks_[kept].p_M = it->second.p_M;
    ++kept;
  }
  landmarks_.resize(kept);
}

bool StereoOdometry::rowSearch(const cv::Mat& left, const cv::Mat& right, const cv::Point2f& corner,
                               float* disparity) const
{
  const int h = config_.stereo_patch_px / 2;
  const int u = static_cast<int>(std::lround(corner.x));
  const int v = static_cast<int>(std::lround(corner.y));
  if (v - h < 0 || v + h >= left.rows || u - h < 0 || u + h >= left.cols)
    return false;
  const int d_min = std::max(0, static_cast<int>(std::floor(config_.min_disparity_px)) - 1);
  const int d_max = std::min(static_cast<int>(std::ceil(config_.max_disparity_px)) + 1, u - h);
  if (d_max - d_min < 2)
    return false;
  const int side = 2 * h + 1;
  const int n = side * side;

  float patch[32 * 32];
  float sum = 0.0f, sum_sq = 0.0f;
  for (int r = 0; r < side; ++r)
  {
    const std::uint8_t* row = left.ptr<std::uint8_t>(v - h + r) + u - h;
    for (int c = 0; c < side; ++c)
    {
      patch[r * side + c] = row[c];
      sum += row[c];
      sum_sq += static_cast<float>(row[c]) * row[c];
    }
  }
  const float mean = sum / n;
  const float var = sum_sq - sum * mean;
  if (var < 1e-3f * n)
    return false;
  for (int i = 0; i < n; ++i)
    patch[i] -= mean;

  // ZNCC(d) = sum(P' R) / sqrt(var_P var_R), P' the zero-mean left patch (so that the right
  // patch's mean drops out of the cross term). The loops run over the disparities innermost:
  // the right patches of neighbouring disparities are the same row strip shifted by a pixel,
  // so each left pixel multiplies a contiguous run of the strip (vectorised), while every
  // disparity's cross term still sums its products in the patch's row-major order. The right
  // patch's sums are integers, from column sums of the strip.
  const int span = d_max - d_min + 1;    // disparities searched
  const int strip = span + side - 1;     // columns of the right strip
  const int strip_left = u - d_max - h;  // column of the strip's first pixel
  scratch_.assign(static_cast<size_t>(span) + 2 * strip, 0.0f);
  float* cross = scratch_.data();  // cross[j]: disparity d_max - j
  float* column_sum = cross + span;
  float* column_sq = column_sum + strip;
  for (int r = 0; r < side; ++r)
  {
    const std::uint8_t* row = right.ptr<std::uint8_t>(v - h + r) + strip_left;
    for (int k = 0; k < strip; ++k)
    {
      const float x = row[k];
      column_sum[k] += x;
      column_sq[k] += x * x;
    }
    for (int c = 0; c < side; ++c)
    {
      const float p = patch[r * side + c];
      const std::uint8_t* x = row + c;
      for (int j = 0; j < span; ++j)
        cross[j] += p * static_cast<float>(x[j]);
    }
  }
  scores_.assign(d_max + 1, -1.0f);
  for (int j = 0; j < span; ++j)
  {
    float r_sum = 0.0f, r_sq = 0.0f;
    for (int c = 0; c < side; ++c)
    {
      r_sum += column_sum[j + c];
      r_sq += column_sq[j + c];
    }
    const float r_var = r_sq - r_sum * r_sum / n;
    scores_[d_max - j] = r_var > 1e-3f * n ? cross[j] / std::sqrt(var * r_var) : -1.0f;
  }
  // Each local maximum is compared at its sub-pixel peak (the parabola through it and its
  // neighbours): sampled at integer disparities only, the true match of a fine periodic texture
  // (the mezzanine's hazard stripes, 9 px a period) can score below a wrong period that happens
  // to fall on an integer, and pass the uniqueness test with it.
  const auto peak = [this](int d, float* offset)
  {
    const float a = scores_[d - 1], b = scores_[d], c = scores_[d + 1];
    const float denominator = a - 2.0f * b + c;
    *offset = denominator < 0.0f ? std::clamp(0.5f * (a - c) / denominator, -0.5f, 0.5f) : 0.0f;
    return b - 0.25f * (a - c) * *offset;
  };
  const auto isLocalMaximum = [this](int d)
  { return scores_[d] >= scores_[d - 1] && scores_[d] >= scores_[d + 1]; };
  int best = -1;
  float best_peak = -1.0f, best_offset = 0.0f;
  for (int d = d_min + 1; d < d_max; ++d)
  {
    float offset;
    if (!isLocalMaximum(d))
      continue;
    const float value = peak(d, &offset);
    if (value > best_peak)
    {
      best = d;
      best_peak = value;
      best_offset = offset;
    }
  }
  // A search-range end scoring as high: the match may lie outside the range.
  if (best < 0 || best_peak < config_.min_stereo_score || scores_[d_min] >= best_peak ||
      scores_[d_max] >= best_peak)
    return false;
  // Uniqueness: the best other local maximum (two or more pixels away) must be clearly worse,
  // measured as the patch distance 1 - ZNCC at the peaks.
  float second = -1.0f;
  for (int d = d_min + 1; d < d_max; ++d)
  {
    float offset;
    if (std::abs(d - best) >= 2 && isLocalMaximum(d))
      second = std::max(second, peak(d, &offset));
  }
  if (1.0f - best_peak > config_.stereo_uniqueness_ratio * (1.0f - second))
    return false;
  *disparity = static_cast<float>(best) + best_offset + (corner.x - u);
  return true;
}

void StereoOdometry::track(const Eigen::Isometry3d& T_M_C_predicted,
                           const std::vector<cv::Mat>& pyramid)
{
  // KLT seeded where the motion model puts each landmark (fast yaw moves the whole image by
  // tens of pixels per frame), from its reference keyframe or from the previous left image,
  // with a forward-backward check.
  const Eigen::Isometry3d T_C_M = T_M_C_predicted.inverse();
  std::vector<cv::Point2f> previous(landmarks_.size()), next(landmarks_.size());
  for (size_t i = 0; i < landmarks_.size(); ++i)
  {
    previous[i] = landmarks_[i].pixel;
    const Eigen::Vector3d p_C = T_C_M * landmarks_[i].p_M;
    next[i] = previous[i];
    if (p_C.z() > 0.1)
    {
      const cv::Point2f predicted(
          static_cast<float>(camera_.fx_px * p_C.x() / p_C.z() + camera_.cx_px),
          static_cast<float>(camera_.fy_px * p_C.y() / p_C.z() + camera_.cy_px));
      if (predicted.x >= 0 && predicted.y >= 0 && predicted.x < camera_.width_px &&
          predicted.y < camera_.height_px)
        next[i] = predicted;
    }
  }
  if (landmarks_.empty())
    return;
  if (config_.track_from_reference)
  {
    trackFromReferences(next, pyramid);
    return;
  }
  const std::vector<bool> ok =
      trackChecked(last_pyramid_, pyramid, previous, &next, config_.klt_pyramid_levels);
  size_t kept = 0;
  for (size_t i = 0; i < landmarks_.size(); ++i)
  {
    if (!ok[i])
      continue;
    landmarks_[kept] = landmarks_[i];
    landmarks_[kept].pixel = next[i];
    ++kept;
  }
  landmarks_.resize(kept);
}

std::vector<bool> StereoOdometry::trackChecked(const std::vector<cv::Mat>& from_pyramid,
                                               const std::vector<cv::Mat>& to_pyramid,
                                               const std::vector<cv::Point2f>& from,
                                               std::vector<cv::Point2f>* to, int back_levels) const
{
  std::vector<std::uint8_t> status, back_status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(from_pyramid, to_pyramid, from, *to, status, error, kltWindow(),
                           config_.klt_pyramid_levels, kltCriteria(), cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> back = from;
  cv::calcOpticalFlowPyrLK(to_pyramid, from_pyramid, *to, back, back_status, error, kltWindow(),
                           back_levels, kltCriteria(), cv::OPTFLOW_USE_INITIAL_FLOW);
  const float b = static_cast<float>(config_.border_px) * 0.5f;
  std::vector<bool> ok(from.size());
  for (size_t i = 0; i < from.size(); ++i)
  {
    const cv::Point2f& p = (*to)[i];
    ok[i] = status[i] && back_status[i] && p.x >= b && p.y >= b && p.x < camera_.width_px - b &&
            p.y < camera_.height_px - b &&
            cv::norm(back[i] - from[i]) <= config_.max_forward_backward_error_px;
  }
  return ok;
}

cv::Size StereoOdometry::kltWindow() const
{
  return cv::Size(config_.klt_window_px, config_.klt_window_px);
}

cv::TermCriteria StereoOdometry::kltCriteria() const
{
  return cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, config_.klt_iterations,
                          0.01);
}

std::vector<double> StereoOdometry::refineInRight(const std::vector<cv::Mat>& left_pyramid,
                                                  const cv::Mat& right,
                                                  const std::vector<cv::Point2f>& left_points,
                                                  const std::vector<float>& disparities) const
{
  // Sub-pixel LK of each match from its expected disparity; refused (-1) when it leaves the
  // row, moves more than a pixel from that disparity or leaves the disparity range.
  std::vector<cv::Point2f> in_right;
  for (size_t i = 0; i < left_points.size(); ++i)
    in_right.emplace_back(left_points[i].x - disparities[i], left_points[i].y);
  std::vector<double> right_u(left_points.size(), -1.0);
  if (left_points.empty())
    return right_u;
  std::vector<std::uint8_t> status;
  std::vector<float> error;
  // From the pyramid: a plain image would have its Scharr derivatives computed again, over
  // the whole image, on every call.
  cv::calcOpticalFlowPyrLK(left_pyramid, right, left_points, in_right, status, error, kltWindow(),
                           0, kltCriteria(), cv::OPTFLOW_USE_INITIAL_FLOW);
  for (size_t i = 0; i < left_points.size(); ++i)
  {
    const double disparity = left_points[i].x - in_right[i].x;
    if (status[i] &&
        std::abs(in_right[i].y - left_points[i].y) <= config_.max_stereo_row_error_px &&
        std::abs(disparity - disparities[i]) <= 1.0 && disparity >= config_.min_disparity_px &&
        disparity <= config_.max_disparity_px)
      right_u[i] = in_right[i].x;
  }
  return right_u;
}

void StereoOdometry::trackFromReferences(const std::vector<cv::Point2f>& predicted,
                                         const std::vector<cv::Mat>& pyramid)
{
  // One forward and one backward LK per reference keyframe still in use (one when every
  // keyframe re-references its landmarks). The backward pass starts on the reference pixel,
  // where a good track lands: reference_klt_levels is enough for it.
  const auto by_reference = landmarksByReference(false);
  std::vector<bool> keep(landmarks_.size(), false);
  for (const auto& [keyframe, members] : by_reference)
  {
    const auto reference = reference_views_.find(keyframe);
    if (reference == reference_views_.end())
      continue;
    std::vector<cv::Point2f> from, to;
    for (size_t i : members)
    {
      from.push_back(landmarks_[i].reference_pixel);
      to.push_back(predicted[i]);
    }
    const std::vector<bool> ok =
        trackChecked(reference->second.pyramid, pyramid, from, &to, config_.reference_klt_levels);
    for (size_t k = 0; k < members.size(); ++k)
      if (ok[k])
      {
        keep[members[k]] = true;
        landmarks_[members[k]].pixel = to[k];
      }
  }
  size_t kept = 0;
  for (size_t i = 0; i < landmarks_.size(); ++i)
    if (keep[i])
      landmarks_[kept++] = landmarks_[i];
  landmarks_.resize(kept);
  for (auto it = reference_views_.begin(); it != reference_views_.end();)
    it = by_reference.count(it->first) ? std::next(it) : reference_views_.erase(it);
}

std::unordered_map<std::uint32_t, std::vector<size_t>> StereoOdometry::landmarksByReference(
    bool inliers_only) const
{
  std::unordered_map<std::uint32_t, std::vector<size_t>> by_reference;
  for (size_t i = 0; i < landmarks_.size(); ++i)
    if (!inliers_only || landmarks_[i].inlier)
      by_reference[landmarks_[i].reference_keyframe].push_back(i);
  return by_reference;
}

bool StereoOdometry::retrackUnderRotation(const Eigen::Matrix3d& R_M_C,
                                          const std::vector<cv::Mat>& pyramid)
{
  // A rotation moves every pixel by the homography H = K R K^-1 whatever its depth. The
  // reference image warped by it looks as this frame does but for the translation's parallax,
  // so KLT's window no longer has to follow the rotation's uneven stretch. Only a keyframe's
  // tracks need it: they become the references and fix the keyframe's pose, from which the
  // new landmarks are triangulated; between keyframes the shortfall does not accumulate.
  // The plain track has already found each landmark within a pixel or so: one LK level from
  // it is enough, and the warped reference is only needed in the windows around the warped
  // reference pixels (the reference's window stays put; only the current one moves).
  Eigen::Matrix3d K;
  K << camera_.fx_px, 0.0, camera_.cx_px, 0.0, camera_.fy_px, camera_.cy_px, 0.0, 0.0, 1.0;
  const auto by_reference = landmarksByReference(true);
  bool retracked = false;
  cv::Mat warped(camera_.height_px, camera_.width_px, CV_8UC1), filled;
  const int half = config_.klt_window_px / 2 + 2;  // + the derivative and the sub-pixel start
  for (const auto& [keyframe, members] : by_reference)
  {
    const auto reference = reference_views_.find(keyframe);
    if (reference == reference_views_.end())
      continue;
    const Eigen::Matrix3d R_C_Cref = R_M_C.transpose() * reference->second.R_M_C;
    if (rotationAngle(R_C_Cref) < config_.warp_min_rotation_rad)
      continue;
    const Eigen::Matrix3d H = K * R_C_Cref * K.inverse();
    std::vector<cv::Point2f> from, to;
    for (size_t i : members)
    {
      const cv::Point2f& p = landmarks_[i].reference_pixel;
      const Eigen::Vector3d q = H * Eigen::Vector3d(p.x, p.y, 1.0);
      from.emplace_back(static_cast<float>(q.x() / q.z()), static_cast<float>(q.y() / q.z()));
      to.push_back(landmarks_[i].pixel);
    }
    warpWindows(reference->second.pyramid[0], H.inverse(), from, half, &warped, &filled);
    std::vector<std::uint8_t> status;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(warped, pyramid, from, to, status, error, kltWindow(), 0,
                             kltCriteria(), cv::OPTFLOW_USE_INITIAL_FLOW);
    // The warped track replaces the plain one (a lost one keeps it), even when it moves it by
    // more than the forward-backward tolerance: the shortfall is not spread evenly, and keeping
    // only the warped tracks within 0.7 px of the plain ones left two thirds of it. The
    // refinement's inlier test that follows judges both alike.
    for (size_t k = 0; k < members.size(); ++k)
      if (status[k])
        landmarks_[members[k]].pixel = to[k];
    retracked = true;
  }
  return retracked;
}

void StereoOdometry::warpWindows(const cv::Mat& reference, const Eigen::Matrix3d& H_inverse,
                                 const std::vector<cv::Point2f>& centres, int half, cv::Mat* warped,
                                 cv::Mat* filled) const
{
  // warped(x, y) = reference(H^-1 (x, y, 1)), bilinear, in a (2 half + 2) square around each
  // centre (the windows overlap: each pixel is computed once); a pixel whose source falls
  // outside the reference, or outside every window, stays 0.
  warped->setTo(cv::Scalar(0));
  filled->create(warped->size(), CV_8UC1);
  filled->setTo(cv::Scalar(0));
  const Eigen::Matrix3f Hi = H_inverse.cast<float>();
  const float last_u = static_cast<float>(reference.cols - 1);
  const float last_v = static_cast<float>(reference.rows - 1);
  const size_t stride = reference.step;
  for (const cv::Point2f& c : centres)
  {
    const int cx = static_cast<int>(std::floor(c.x)), cy = static_cast<int>(std::floor(c.y));
    const int x0 = std::max(0, cx - half), x1 = std::min(warped->cols - 1, cx + half + 1);
    const int y0 = std::max(0, cy - half), y1 = std::min(warped->rows - 1, cy + half + 1);
    for (int y = y0; y <= y1; ++y)
    {
      std::uint8_t* out = warped->ptr<std::uint8_t>(y);
      std::uint8_t* done = filled->ptr<std::uint8_t>(y);
      // The homogeneous source point moves by H^-1's first column along the row.
      float qx = Hi(0, 0) * x0 + Hi(0, 1) * y + Hi(0, 2);
      float qy = Hi(1, 0) * x0 + Hi(1, 1) * y + Hi(1, 2);
      float qz = Hi(2, 0) * x0 + Hi(2, 1) * y + Hi(2, 2);
      for (int x = x0; x <= x1; ++x, qx += Hi(0, 0), qy += Hi(1, 0), qz += Hi(2, 0))
      {
        if (done[x])
          continue;
        done[x] = 1;
        const float inv = 1.0f / qz;
        const float u = qx * inv, v = qy * inv;
        if (!(u >= 0.0f && v >= 0.0f && u < last_u && v < last_v))
          continue;
        const int iu = static_cast<int>(u), iv = static_cast<int>(v);
        const float a = u - iu, b = v - iv;
        const std::uint8_t* r0 = reference.data + iv * stride + iu;
        const std::uint8_t* r1 = r0 + stride;
        const float value =
            (1.0f - b) * ((1.0f - a) * r0[0] + a * r0[1]) + b * ((1.0f - a) * r1[0] + a * r1[1]);
        out[x] = static_cast<std::uint8_t>(value + 0.5f);
      }
    }
  }
}

bool StereoOdometry::estimatePose(const Eigen::Isometry3d& T_M_C_predicted,
                                  Eigen::Isometry3d* T_M_C, Matrix6d* covariance_fit, int* inliers,
                                  std::string* reason)
{
  const size_t n = landmarks_.size();
  std::vector<cv::Point3f> object(n);
  std::vector<cv::Point2f> image(n);
  // RANSAC in the predicted camera frame keeps the coordinates small and well conditioned.
  const Eigen::Isometry3d T_C_M_predicted = T_M_C_predicted.inverse();
  for (size_t i = 0; i < n; ++i)
  {
    const Eigen::Vector3d p = T_C_M_predicted * landmarks_[i].p_M;
    object[i] = cv::Point3f(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
    image[i] = landmarks_[i].pixel;
  }
  const cv::Matx33d K(camera_.fx_px, 0.0, camera_.cx_px, 0.0, camera_.fy_px, camera_.cy_px, 0.0,
                      0.0, 1.0);
  cv::Mat rvec, tvec;
  std::vector<int> ransac_inliers;
  // eVO's pose: P3P hypotheses in a RANSAC loop on the 2D-3D matches.
  const bool found =
      cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false,
                         config_.ransac_iterations, static_cast<float>(config_.ransac_threshold_px),
                         config_.ransac_confidence, ransac_inliers, cv::SOLVEPNP_AP3P);
  if (!found || static_cast<int>(ransac_inliers.size()) < config_.min_inliers)
  {
    *reason = formatted("too few inliers (%.0f of %.0f tracked)",
                        static_cast<double>(ransac_inliers.size()), static_cast<double>(n));
    return false;
  }
  cv::Matx33d R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Isometry3d T_Cransac_Cpred = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
      T_Cransac_Cpred.linear()(r, c) = R_cv(r, c);
    T_Cransac_Cpred.translation()(r) = tvec.at<double>(r);
  }
  const Eigen::Isometry3d T_M_C_ransac = T_M_C_predicted * T_Cransac_Cpred.inverse();
  for (Landmark& l : landmarks_)
    l.inlier = false;
  for (int i : ransac_inliers)
    landmarks_[i].inlier = true;
  return refinePose(T_M_C_ransac, T_M_C, covariance_fit, inliers, reason);
}

bool StereoOdometry::refinePose(const Eigen::Isometry3d& T_M_C_start, Eigen::Isometry3d* T_M_C,
                                Matrix6d* covariance_fit, int* inliers, std::string* reason)
{
  // Refinement: Gauss-Newton on the inliers (RANSAC's), then again on every landmark that the
  // refined pose explains (RANSAC's threshold is loose on purpose).
  const size_t n = landmarks_.size();
  PoseRefinementConfig refinement;
  refinement.iterations = config_.refinement_iterations;
  refinement.huber_threshold_px = config_.huber_threshold_px;
  refinement.min_pixel_sigma_px = config_.min_pixel_sigma_px;
  const Eigen::Isometry3d T_C_B = T_B_C_.inverse();
  Eigen::Isometry3d T_M_B = T_M_C_start * T_C_B;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  for (const Landmark& l : landmarks_)
    if (l.inlier)
    {
      points.push_back(l.p_M);
      pixels.emplace_back(l.pixel.x, l.pixel.y);
    }
  PoseRefinementResult refined;
  for (int pass = 0; pass < 2; ++pass)
  {
    refined = odometry::refinePose(points, pixels, camera_, T_B_C_, T_M_B, refinement);
    if (!refined.valid)
    {
      *reason = "pose refinement failed (degenerate landmark geometry)";
      return false;
    }
    T_M_B = refined.T_M_B;
    const Eigen::Isometry3d T_C_M = (T_M_B * T_B_C_).inverse();
    points.clear();
    pixels.clear();
    for (Landmark& l : landmarks_)
    {
      const Eigen::Vector2d pixel(l.pixel.x, l.pixel.y);
      l.inlier = reprojectionError(l.p_M, pixel, camera_, T_C_M) < config_.max_inlier_error_px;
      if (l.inlier)
      {
        points.push_back(l.p_M);
        pixels.push_back(pixel);
      }
    }
  }
  *inliers = static_cast<int>(points.size());
  if (*inliers < config_.min_inliers)
  {
    *reason = formatted("too few inliers after refinement (%.0f of %.0f tracked)", *inliers,
                        static_cast<double>(n));
    return false;
  }
  *T_M_C = T_M_B * T_B_C_;
  *covariance_fit = refined.covariance;
  return true;
}

bool StereoOdometry::needsKeyframe(const Eigen::Isometry3d& T_M_C, int inliers) const
{
  const Eigen::Isometry3d T_K_C = T_M_C_keyframe_.inverse() * T_M_C;
  // The count rule: below min_keyframe_inliers, once fewer than keyframe_refill_ratio of the
  // last keyframe's landmarks remain; within half of min_features of LOST, always (a keyframe on
  // every frame is then the lesser harm: over the wagon's bland paint it keeps the track).
  constexpr double kAlwaysRefillBelowMinFeatures = 1.5;
  const double refill_below =
      std::max(kAlwaysRefillBelowMinFeatures * config_.min_features,
               std::min<double>(config_.min_keyframe_inliers,
                                config_.keyframe_refill_ratio * keyframe_landmarks_));
  return inliers < config_.keyframe_inlier_ratio * keyframe_landmarks_ || inliers < refill_below ||
         T_K_C.translation().norm() > config_.keyframe_max_translation_m ||
         rotationAngle(T_K_C.rotation()) > config_.keyframe_max_rotation_rad;
}

StereoOdometry::Result StereoOdometry::process(double stamp_s, const cv::Mat& left,
                                               const cv::Mat& right,
                                               const Eigen::Quaterniond* attitude_M_B)
{
  const auto start = std::chrono::steady_clock::now();
  frame_has_up_ =
      attitude_M_B != nullptr && attitude_M_B->coeffs().allFinite() && attitude_M_B->norm() > 0.5;
  if (frame_has_up_)
    frame_up_C_ = T_B_C_.rotation().transpose() *
                  (attitude_M_B->normalized().conjugate() * Eigen::Vector3d::UnitZ());
  Result result = processFrame(stamp_s, left, right);
  result.processing_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

StereoOdometry::Result StereoOdometry::processFrame(double stamp_s, const cv::Mat& left_raw,
                                                    const cv::Mat& right_raw)
{
  Result result;
  result.keyframe_id = keyframe_id_;
  double mean_left = 0.0, mean_right = 0.0;
  const std::string bad_input = checkInput(left_raw, right_raw, &mean_left, &mean_right);
  if (!bad_input.empty())
    return fail(result, bad_input);

  if (!anchored_)
  {
    const cv::Mat& left = left_raw;
    // Lost: tell the caller whether this frame could restart tracking, so that it fetches an
    // anchor pose (reset) only when it is worth it.
    const size_t corners = detectCorners(left, estimateNoise(left)).size();
    result.features_tracked = static_cast<int>(corners);
    if (static_cast<int>(corners) < config_.min_features)
      return fail(result, formatted("too few features (%.0f corners)", corners));
    result.state = State::kReinitializing;
    result.reason = "trackable again, waiting for an anchor pose (reset)";
    return result;
  }

  double dt = 0.0;
  if (has_last_stamp_)
  {
    dt = stamp_s - last_stamp_s_;
    if (!(dt > 0.0))
      return fail(result, formatted("stamp not increasing (%.3f s after the last frame)", dt));
    if (dt > config_.max_frame_gap_s)
      return fail(result, formatted("frames dropped (gap %.3f s > max_frame_gap_s %.3f s)", dt,
                                    config_.max_frame_gap_s));
  }

  // Photometric normalisation: KLT assumes brightness constancy, which the gain jitter of
  // auto-exposure and the two sensors' different responses break (a 2 % gain error biases an
  // LK track by about 0.1 px). Each left image is scaled to the brightness of the previous one
  // (which follows the raw brightness slowly, so that a change of scene content is not taken
  // for a gain), the right image to the left one's, at keyframes only.
  double gain = 1.0;
  if (!initialize_next_)
    gain = std::clamp(reference_gray_ / mean_left, 0.8, 1.25);
  constexpr double kBrightnessFollow = 0.05;
  reference_gray_ = (1.0 - kBrightnessFollow) * gain * mean_left + kBrightnessFollow * mean_left;
  // A new buffer (as the right image's at keyframes): the caller's images are left as given.
  cv::Mat left;
  if (std::abs(gain - 1.0) > 1e-3)
    left_raw.convertTo(left, CV_8U, gain);
  else
    left = left_raw;
  const double right_gain = gain * mean_left / mean_right;
  right_gain_ = std::clamp(right_gain, 0.8, 1.25);
  const cv::Mat& right = right_raw;

  std::vector<cv::Mat> pyramid;
  buildPyramid(left, &pyramid);

  if (initialize_next_)
  {
    // First keyframe at the anchor pose (eVO's initialisation: stereo landmarks of one frame).
    const Eigen::Isometry3d T_M_C = T_M_B_anchor_ * T_B_C_;
    landmarks_.clear();
    last_pyramid_ = std::move(pyramid);
    ++keyframe_id_;
    int added = 0;
    addKeyframe(left, scaledRight(right), T_M_C, &added);
    if (added < config_.min_inliers)
      return fail(result, formatted("too few features (%.0f stereo landmarks)", added));
    initialize_next_ = false;
    T_M_C_keyframe_ = T_M_C;
    keyframe_landmarks_ = added;
    keyframe_covariance_ = anchor_covariance_;
    T_M_C_last_ = T_M_C;
    T_Cprev_C_last_ = Eigen::Isometry3d::Identity();
    last_dt_s_ = 0.0;
    last_stamp_s_ = stamp_s;
    has_last_stamp_ = true;
    result.state = State::kOk;
    result.T_M_B = T_M_B_anchor_;
    result.covariance = anchor_covariance_;
    result.features_tracked = added;
    result.inliers = added;
    result.keyframe_id = keyframe_id_;
    result.new_keyframe = true;
    last_tracks_.clear();
    for (const Landmark& l : landmarks_)
      last_tracks_.push_back(Track{l.pixel, true});
    return result;
  }

  if (adjustment_pending_)
  {
    // The last frame was a keyframe: its pose (and the motion model's end) move with the
    // window's adjustment, the landmarks too, before this frame is tracked against them.
    adjustment_pending_ = false;
    adjustWindowedKeyframes();
    T_M_C_keyframe_ = window_.back().T_M_C;
    T_M_C_last_ = T_M_C_keyframe_;
  }

  // Constant-velocity prediction of the camera (scaled to this frame's time step).
  Eigen::Isometry3d T_M_C_predicted = T_M_C_last_;
  if (last_dt_s_ > 0.0)
  {
    const double scale = dt / last_dt_s_;
    const Eigen::AngleAxisd rotation(T_Cprev_C_last_.rotation());
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::AngleAxisd(rotation.angle() * scale, rotation.axis()).toRotationMatrix();
    step.translation() = T_Cprev_C_last_.translation() * scale;
    T_M_C_predicted = T_M_C_last_ * step;
  }

  track(T_M_C_predicted, pyramid);
  result.features_tracked = static_cast<int>(landmarks_.size());
  if (static_cast<int>(landmarks_.size()) < config_.min_features)
    return fail(result, formatted("too few features tracked (%.0f)", landmarks_.size()));

  Eigen::Isometry3d T_M_C;
  Matrix6d covariance_fit;
  std::string why;
  int inliers = 0;
  if (!estimatePose(T_M_C_predicted, &T_M_C, &covariance_fit, &inliers, &why))
    return fail(result, why);
  const bool keyframe = needsKeyframe(T_M_C, inliers);
  if (keyframe && config_.track_from_reference && config_.warp_reference_rotation &&
      retrackUnderRotation(T_M_C.linear(), pyramid))
  {
    // The pose refined again from the re-tracked inliers (the first one stays if this fails).
    Eigen::Isometry3d T_M_C_warped;
    Matrix6d covariance_warped;
    int inliers_warped = 0;
    if (refinePose(T_M_C, &T_M_C_warped, &covariance_warped, &inliers_warped, &why))
    {
      T_M_C = T_M_C_warped;
      covariance_fit = covariance_warped;
      inliers = inliers_warped;
    }
  }
  result.inliers = inliers;

  const Eigen::Isometry3d T_Clast_C = T_M_C_last_.inverse() * T_M_C;
  const Eigen::Isometry3d T_C_B = T_B_C_.inverse();
  const Eigen::Isometry3d T_M_B = T_M_C * T_C_B;
  const double speed = (T_M_B.translation() - (T_M_C_last_ * T_C_B).translation()).norm() / dt;
  const double angular_speed = rotationAngle(T_Clast_C.rotation()) / dt;
  if (speed > config_.max_speed_mps)
    return fail(result, formatted("implausible jump (%.1f m/s > max_speed_mps %.1f)", speed,
                                  config_.max_speed_mps));
  if (angular_speed > config_.max_angular_speed_rad_s)
    return fail(result, formatted("implausible jump (%.1f rad/s > max_angular_speed_rad_s %.1f)",
                                  angular_speed, config_.max_angular_speed_rad_s));

  // Accepted: outliers leave the local map, the motion model and the frame move on.
  last_tracks_.clear();
  size_t kept = 0;
  for (size_t i = 0; i < landmarks_.size(); ++i)
  {
    last_tracks_.push_back(Track{landmarks_[i].pixel, landmarks_[i].inlier});
    if (landmarks_[i].inlier)
      landmarks_[kept++] = landmarks_[i];
  }
  landmarks_.resize(kept);
  T_Cprev_C_last_ = T_Clast_C;
  last_dt_s_ = dt;
  last_stamp_s_ = stamp_s;
  T_M_C_last_ = T_M_C;
  last_pyramid_ = std::move(pyramid);

  result.covariance = covariance_fit + keyframe_covariance_;
  if (keyframe)
  {
    // New keyframe: the landmarks still tracked stay (eVO's local map); new corners are
    // triangulated in the cells that lack them, from this frame's pose. What this pose's
    // error will do to them is added to the keyframe chain's uncertainty.
    const Eigen::Isometry3d T_K_C = T_M_C_keyframe_.inverse() * T_M_C;
    const double sigma_t = config_.keyframe_translation_noise_ratio * T_K_C.translation().norm();
    const double sigma_r = config_.keyframe_rotation_noise_ratio *
                           (rotationAngle(T_K_C.rotation()) + T_K_C.translation().norm());
    keyframe_covariance_ = result.covariance;
    keyframe_covariance_.topLeftCorner<3, 3>() += sigma_t * sigma_t * Eigen::Matrix3d::Identity();
    keyframe_covariance_.bottomRightCorner<3, 3>() +=
        sigma_r * sigma_r * Eigen::Matrix3d::Identity();
    // With the window on, this keyframe's pose and landmarks are adjusted at the next frame.
    ++keyframe_id_;
    int added = 0;
    T_M_C_keyframe_ = addKeyframe(left, scaledRight(right), T_M_C, &added);
    T_M_C_last_ = T_M_C_keyframe_;
    keyframe_landmarks_ = static_cast<int>(landmarks_.size());
    result.new_keyframe = true;
  }
  result.state = State::kOk;
  result.T_M_B = T_M_C_last_ * T_C_B;
  result.keyframe_id = keyframe_id_;
  return result;
}

}  // namespace odometry
}  // namespace surface_teleop
