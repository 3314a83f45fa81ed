// Stereo visual odometry in the spirit of eVO (Sanfourche, Vittori, Le Besnerais, "eVO: a
// realtime embedded stereo odometry for MAV applications", IROS 2013), the on-board
// localization of the paper's Section III.
//
// eVO's split, kept here: the *localization* thread's work (track corners in the left image
// with KLT, pose from 2D-3D matches by P3P + RANSAC, then a reprojection-error refinement) runs
// on every frame; the *mapping* work (stereo matching of new corners at a keyframe and their
// triangulation into landmarks of the local map) runs only when a new keyframe is needed.
// Landmarks live in the map frame and stay in the local map as long as they are tracked, so
// that a point seen for many keyframes keeps anchoring the pose: drift only accrues through
// the landmarks created at each keyframe, from the pose of that keyframe.
//
// Two steps beyond eVO, both measured by `scripts/run bench vo` beside eVO's plain chain:
// landmarks are tracked from their reference keyframe's image rather than frame to frame (a
// frame-to-frame track's errors add up, and the pose inherits them), and after each keyframe
// the last keyframes and their landmarks are bundle-adjusted together (window_adjustment.h).
//
// One StereoOdometry is used by one thread at a time (it owns its image pyramids and map).
#pragma once

#include "surface_teleop/vision/stereo_camera.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <deque>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace surface_teleop
{
namespace odometry
{
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// Defaults fly the paper's missions with the on-board rig (640x480, 100 deg, 27 cm, 20 Hz).
struct StereoOdometryConfig
{
  // --- corner detection (eVO: Harris/FAST corners spread over a grid of cells) ---
  int grid_cols = 8;  // the image is cut into grid_cols x grid_rows cells
  int grid_rows = 6;
  int max_features_per_cell = 8;  // landmarks wanted per cell after a keyframe
  int fast_threshold_gray = 6;    // FAST intensity threshold (noise is ~1.5 gray levels)
  // Low texture: a cell short of corners at fast_threshold_gray takes weaker ones, down to
  // this threshold or fast_noise_factor x the image's own noise, whichever is higher; such a
  // weak corner must also stand out of the noise (patch contrast below).
  int min_fast_threshold_gray = 3;
  double fast_noise_factor = 2.0;
  // A weak corner's stereo patch must have a standard deviation of at least this many times
  // the image's noise (estimated per image): below, neither ZNCC nor KLT can localise it.
  double min_patch_contrast_noise_ratio = 1.5;
  double min_feature_distance_px = 10.0;  // a new corner keeps this far from tracked ones
  int border_px = 12;                     // corners this close to the image edge are ignored

  // --- KLT tracking in the left image, frame to frame ---
  int klt_window_px = 21;
  int klt_pyramid_levels = 3;
  int klt_iterations = 20;
  // Forward-backward check: a track is kept when tracking it back lands within this.
  double max_forward_backward_error_px = 0.7;
  // Frame-to-frame tracks wander: each KLT step's error adds up over a track's life, and the
  // pose inherits it. With track_from_reference, a landmark is tracked from its pixel in its
  // reference keyframe's left image to this one, starting where the motion model projects it
  // (klt_pyramid_levels), and checked by tracking back to the reference (reference_klt_levels:
  // the backward pass starts on the answer); false: eVO's frame-to-frame tracks with their
  // forward-backward check. rereference_at_keyframes: each keyframe becomes the reference of
  // the landmarks it still tracks (the view never drifts far from the reference; the track's
  // error then adds up once per keyframe instead of once per frame).
  bool track_from_reference = true;
  bool rereference_at_keyframes = true;
  int reference_klt_levels = 1;
  // KLT's translational window does not follow the perspective deformation a rotation brings
  // (the patch stretches unevenly across its window), and its answer falls short of the true
  // displacement by about 0.07 % of it with a 21 px window: a yaw spin is under-turned by
  // that much at every keyframe. At a keyframe, the landmarks whose reference keyframe is more
  // than warp_min_rotation_rad away in rotation are tracked again from that reference's left
  // image warped by the rotation's homography K R K^-1 (track_from_reference only); false:
  // no warp.
  bool warp_reference_rotation = true;
  double warp_min_rotation_rad = 0.02;

  // --- stereo matching at keyframes: ZNCC row search, then LK sub-pixel refinement ---
  int stereo_patch_px = 9;        // side of the ZNCC patch (odd)
  double min_stereo_score = 0.8;  // ZNCC of an accepted match
  // The best match's patch distance (1 - ZNCC) must be below this share of the second best
  // peak's: rejects the ambiguous matches of repetitive texture.
  double stereo_uniqueness_ratio = 0.4;
  double max_stereo_row_error_px = 1.0;  // |v_right - v_left| after refinement
  double min_disparity_px = 2.0;         // farther points (about 36 m) are not triangulated
  double max_disparity_px = 110.0;       // nearer than ~0.66 m: outside the rig's overlap
  // A landmark triangulated below this height of the map frame is not kept: nothing is seen
  // below the take-off floor (z = 0 of map), but the landed camera sees the floor nearer than
  // max_disparity_px allows, and its false matches land below it. -inf: off.
  double min_landmark_z_m = -std::numeric_limits<double>::infinity();

  // --- pose: P3P + RANSAC, then Gauss-Newton on the reprojection error ---
  double ransac_threshold_px = 2.0;
  int ransac_iterations = 100;
  double ransac_confidence = 0.999;
  int min_inliers = 25;             // fewer: LOST
  double huber_threshold_px = 1.0;  // robust weight of the refinement
  int refinement_iterations = 10;
  double max_inlier_error_px = 2.0;  // after refinement; larger landmarks are dropped

  // --- keyframe selection ---
  // A new keyframe when the inliers fall below this share of the landmarks the last
  // keyframe started with, or below min_keyframe_inliers, or the camera moved this much.
  double keyframe_inlier_ratio = 0.6;
  int min_keyframe_inliers = 120;
  // The min_keyframe_inliers rule waits until the inliers are also below this share of the
  // landmarks the last keyframe started with (not below 1.5 min_features: near LOST it
  // refills on every frame). A view with fewer corners than min_keyframe_inliers (take-off,
  // facing structure 6-25 m away over a bland floor) would otherwise take a keyframe on every
  // frame, and each keyframe freezes its frame's pose error into the landmarks it adds: the
  // climb missed by 5-10 cm. 1: eVO's plain count rule.
  double keyframe_refill_ratio = 0.85;
  double keyframe_max_translation_m = 1.0;
  double keyframe_max_rotation_rad = 0.35;

  // --- windowed bundle adjustment at keyframes (window_adjustment.h) ---
  // The last window_keyframes keyframes' poses (the oldest held) and the landmarks they saw
  // are adjusted together on every keyframe's left pixels and right matches; 1: off (eVO's
  // chain, each keyframe's landmarks from that keyframe's pose alone).
  int window_keyframes = 6;
  int window_iterations = 5;
  // An observation that the adjusted window leaves further than this from its landmark is
  // dropped, and a tracked landmark whose newest observation it was stops being tracked.
  double window_max_error_px = 2.0;
  // Gravity from the autopilot's attitude (process()'s attitude_M_B): each keyframe of the
  // window is pulled towards the roll and pitch it measured, with this standard deviation, and
  // the oldest keyframe is held in position and heading only, so the window turns upright as
  // a whole: the VO's tilt stays within the attitude's accuracy instead of drifting (a tilted
  // map moves the MAV along a facade's normal as it climbs). The weight against the images
  // takes their residuals at tilt_prior_pixel_sigma_px. 0: no prior (nor without attitudes).
  // Off by default: with the simulator's AHRS (0.3 deg RMS of tilt) the VO's own tilt drift
  // over a 2-3 minute mission is smaller (0.2-0.35 deg), and the prior held the tilt at the
  // AHRS's error instead (bench_vo: cylinder ATE 3.6 -> 5.1 cm); it pays where the drift
  // outgrows the attitude's error: long flights, or a better attitude (doc/stereo_odometry.md).
  double tilt_prior_std_rad = 0.0;
  double tilt_prior_pixel_sigma_px = 0.5;

  // --- plausibility of the input and of the result ---
  int min_features = 40;         // corners (or tracks) needed to estimate a pose
  double min_mean_gray = 8.0;    // darker image: LOST (lens covered, black frame)
  double max_mean_gray = 247.0;  // brighter: LOST (saturated)
  double max_speed_mps = 8.0;    // faster than the M100 can fly: LOST
  double max_angular_speed_rad_s = 5.0;
  double max_frame_gap_s = 0.5;  // larger gap between frames: LOST (frames dropped)

  // --- covariance ---
  // Reprojection noise floor: the residual's scale never goes below it.
  double min_pixel_sigma_px = 0.3;
  // Uncertainty added per keyframe for what the fit cannot see (landmark depth errors,
  // tracking bias): relative to the distance since the last keyframe, and per radian.
  double keyframe_translation_noise_ratio = 0.01;
  double keyframe_rotation_noise_ratio = 0.01;
};

class StereoOdometry
{
public:
  using Config = StereoOdometryConfig;

  enum class State
  {
    kOk,              // pose estimated for this frame
    kLost,            // no pose: reason says why; call reset() to restart
    kReinitializing,  // the frame could be tracked, but no anchor pose was given yet
  };

  struct Result
  {
    State state = State::kLost;
    std::string reason;                                       // empty when kOk
    Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();  // valid when kOk only
    // Of (x, y, z, rot_x, rot_y, rot_z) of base_link in map: position in map, rotation as a
    // small rotation of map (left perturbation R' = Exp(dtheta) R), REP-103 order.
    Matrix6d covariance = Matrix6d::Identity();
    int features_tracked = 0;
    int inliers = 0;
    std::uint32_t keyframe_id = 0;
    bool new_keyframe = false;
    double processing_time_ms = 0.0;
  };

  // Throws std::invalid_argument when validate(config) or vision::validate(camera) fails.
  // T_B_C: the left optical frame in base_link.
  StereoOdometry(const vision::StereoCameraConfig& camera, const Eigen::Isometry3d& T_B_C,
                 const Config& config = Config());

  // The pair must be rectified, CV_8UC1, of the camera's size; stamps strictly increase.
  // attitude_M_B: base_link's attitude at the frame's stamp as the autopilot measured it (only
  // its roll and pitch are used, the gravity direction; its heading may be off by any
  // constant); null when there is none.
  Result process(double stamp_s, const cv::Mat& left, const cv::Mat& right,
                 const Eigen::Quaterniond* attitude_M_B = nullptr);

  // The next processed frame is a new keyframe with base_link at T_M_B (covariance
  // `covariance`); the local map and motion model are cleared.
  void reset(const Eigen::Isometry3d& T_M_B, const Matrix6d& covariance = Matrix6d::Zero());

  // True until reset() is called after construction or a LOST frame.
  bool needsAnchor() const
  {
    return !anchored_;
  }

  const Config& config() const
  {
    return config_;
  }

  // The landmarks' pixels in the last processed frame and whether the pose explained them
  // (the node's debug image).
  struct Track
  {
    cv::Point2f pixel;
    bool inlier;
  };
  const std::vector<Track>& lastTracks() const
  {
    return last_tracks_;
  }

private:
  struct Landmark
  {
    Eigen::Vector3d p_M;  // position in map
    cv::Point2f pixel;    // in the last processed left image
    bool inlier;
    std::uint64_t id;  // key of its entry in window_points_
    // The keyframe whose left image it is tracked from, and its pixel there.
    std::uint32_t reference_keyframe;
    cv::Point2f reference_pixel;
  };
  // A landmark's observations at the keyframes of the window.
  struct KeyframeObservation
  {
    std::uint32_t keyframe_id;
    Eigen::Vector2d pixel;
    double right_u;  // < 0: not matched in the right image
  };
  struct WindowPoint
  {
    Eigen::Vector3d p_M;
    std::vector<KeyframeObservation> observations;
  };
  struct WindowKeyframeState
  {
    std::uint32_t id;
    Eigen::Isometry3d T_M_C;
    bool has_up;           // the autopilot's gravity direction at the keyframe:
    Eigen::Vector3d up_C;  // map's up in the left optical frame
  };

  Result processFrame(double stamp_s, const cv::Mat& left, const cv::Mat& right);
  Result fail(Result result, const std::string& reason);
  std::string checkInput(const cv::Mat& left, const cv::Mat& right, double* mean_left,
                         double* mean_right) const;
  void buildPyramid(const cv::Mat& image, std::vector<cv::Mat>* pyramid) const;
  // KLT of the landmarks from the last left image into `pyramid`; lost tracks leave the map.
  void track(const Eigen::Isometry3d& T_M_C_predicted, const std::vector<cv::Mat>& pyramid);
  void trackFromReferences(const std::vector<cv::Point2f>& predicted,
                           const std::vector<cv::Mat>& pyramid);
  // At a keyframe: the landmarks tracked again from their reference warped by the rotation
  // since (warp_reference_rotation). True when some were; their pose must then be estimated
  // again.
  bool retrackUnderRotation(const Eigen::Matrix3d& R_M_C, const std::vector<cv::Mat>& pyramid);
  // The landmarks' indices per reference keyframe (only the inliers when inliers_only).
  std::unordered_map<std::uint32_t, std::vector<size_t>> landmarksByReference(
      bool inliers_only) const;
  void warpWindows(const cv::Mat& reference, const Eigen::Matrix3d& H_inverse,
                   const std::vector<cv::Point2f>& centres, int half, cv::Mat* warped,
                   cv::Mat* filled) const;
  // Pose of the left camera from the tracked landmarks: false with reason when not enough.
  bool estimatePose(const Eigen::Isometry3d& T_M_C_predicted, Eigen::Isometry3d* T_M_C,
                    Matrix6d* covariance_fit, int* inliers, std::string* reason);
  // Gauss-Newton from T_M_C_start on the landmarks flagged inlier, twice (the second pass on
  // every landmark the first explains); updates the flags.
  bool refinePose(const Eigen::Isometry3d& T_M_C_start, Eigen::Isometry3d* T_M_C,
                  Matrix6d* covariance_fit, int* inliers, std::string* reason);
  // Detects corners in the cells that lack landmarks, matches them in the right image and
  // adds their triangulated points to the local map, seen from T_M_C; last_pyramid_ must be
  // the left image's. Returns how many were added.
  int addLandmarks(const cv::Mat& left, const cv::Mat& right, const Eigen::Isometry3d& T_M_C);
  // A new keyframe `keyframe_id_` at T_M_C: the tracked landmarks' right matches, the new
  // landmarks, the window slid (its adjustment is due at the next frame). right_scaled: the
  // right image at the left one's brightness (scaledRight). Returns the keyframe's pose and
  // how many landmarks were added.
  Eigen::Isometry3d addKeyframe(const cv::Mat& left, const cv::Mat& right_scaled,
                                const Eigen::Isometry3d& T_M_C, int* added);
  // The right image scaled by right_gain_, in a buffer of its own when scaled.
  cv::Mat scaledRight(const cv::Mat& right) const;
  // Right-image columns of the tracked landmarks (LK from the disparity T_M_C predicts, from
  // last_pyramid_, the left image's), -1 where no match passes the stereo checks.
  std::vector<double> matchTrackedInRight(const cv::Mat& right,
                                          const Eigen::Isometry3d& T_M_C) const;
  void observe(const Landmark& landmark, double right_u);
  void adjustWindowedKeyframes();
  bool windowEnabled() const
  {
    return config_.window_keyframes >= 2;
  }
  // Landmarks, window, reference images: what reset() and a LOST frame drop.
  void clearLocalMap();
  // KLT from `from` (in from_pyramid) to `to` (seeded there) over klt_pyramid_levels, then
  // back over back_levels: true where the track stays off the border and lands back within
  // max_forward_backward_error_px.
  std::vector<bool> trackChecked(const std::vector<cv::Mat>& from_pyramid,
                                 const std::vector<cv::Mat>& to_pyramid,
                                 const std::vector<cv::Point2f>& from, std::vector<cv::Point2f>* to,
                                 int back_levels) const;
  // Right-image columns of left_points matched at `disparities` (sub-pixel LK and the stereo
  // checks of a new landmark), -1 where refused. left_pyramid: the left image's buildPyramid
  // (its level 0 and the derivatives already computed there are used).
  std::vector<double> refineInRight(const std::vector<cv::Mat>& left_pyramid, const cv::Mat& right,
                                    const std::vector<cv::Point2f>& left_points,
                                    const std::vector<float>& disparities) const;
  cv::Size kltWindow() const;
  cv::TermCriteria kltCriteria() const;
  // ZNCC search of a left corner along its row of the right image: integer-plus-parabola
  // disparity, false when no unambiguous match.
  bool rowSearch(const cv::Mat& left, const cv::Mat& right, const cv::Point2f& corner,
                 float* disparity) const;
  // New corners of the left image in the grid cells the landmarks leave free; noise_gray the
  // image's noise (estimateNoise).
  std::vector<cv::Point2f> detectCorners(const cv::Mat& left, double noise_gray) const;
  bool needsKeyframe(const Eigen::Isometry3d& T_M_C, int inliers) const;

  vision::StereoCameraConfig camera_;
  Eigen::Isometry3d T_B_C_;
  Config config_;

  bool anchored_ = false;
  bool initialize_next_ = false;  // reset() called: the next frame is the first keyframe
  Eigen::Isometry3d T_M_B_anchor_ = Eigen::Isometry3d::Identity();
  Matrix6d anchor_covariance_ = Matrix6d::Zero();

  double last_stamp_s_ = 0.0;
  bool has_last_stamp_ = false;
  Eigen::Isometry3d T_M_C_last_ = Eigen::Isometry3d::Identity();
  // Camera motion of the last frame (T_Clast_Ccur) over its time step: constant velocity.
  Eigen::Isometry3d T_Cprev_C_last_ = Eigen::Isometry3d::Identity();
  double last_dt_s_ = 0.0;
  std::vector<cv::Mat> last_pyramid_;
  double reference_gray_ = 0.0;  // brightness the next left image is scaled to
  double right_gain_ = 1.0;      // scales the right image to the left one's brightness
  std::vector<Landmark> landmarks_;
  std::uint64_t next_landmark_id_ = 0;
  std::unordered_map<std::uint64_t, WindowPoint> window_points_;
  std::deque<WindowKeyframeState> window_;
  bool adjustment_pending_ = false;  // adjustWindowedKeyframes() due before the next frame
  // A reference keyframe's left pyramid and its camera's rotation in map.
  struct ReferenceView
  {
    std::vector<cv::Mat> pyramid;
    Eigen::Matrix3d R_M_C;
  };
  std::unordered_map<std::uint32_t, ReferenceView> reference_views_;

  std::uint32_t keyframe_id_ = 0;
  Eigen::Isometry3d T_M_C_keyframe_ = Eigen::Isometry3d::Identity();
  int keyframe_landmarks_ = 0;
  Matrix6d keyframe_covariance_ = Matrix6d::Zero();

  // Map's up in the left optical frame from the attitude given with the frame being processed.
  bool frame_has_up_ = false;
  Eigen::Vector3d frame_up_C_ = Eigen::Vector3d::UnitZ();

  std::vector<Track> last_tracks_;
  mutable std::vector<float> scores_;   // rowSearch's scratch
  mutable std::vector<float> scratch_;  // rowSearch's cross terms and column sums
};

// Empty when valid, else the first bad field and why ("min_inliers must be >= 4 (got 2)").
std::string validate(const StereoOdometryConfig& config);
const char* toString(StereoOdometry::State state);

}  // namespace odometry
}  // namespace surface_teleop
