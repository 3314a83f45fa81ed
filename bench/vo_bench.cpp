// Accuracy and single-core speed of the stereo VO on sequences rendered by the simulator's
// camera (config/scenes/warehouse.yaml, 640x480 at 20 Hz, the sensor effects of
// config/m100_sim.yaml): the three missions' trajectories and three harder ones (fast yaw, a
// low-texture view, a long loop). Every error is absolute, without alignment: the VO starts
// at the true first pose, as it does in flight from the mission's initial pose. Targets
// (issue): ATE RMSE <= 5 cm, end drift <= 0.5 % of the distance, rotation drift <= 0.5
// deg/min; median <= 10 ms and p99 <= 20 ms per pair on one core.
//   bench_vo [--out DIR [--frames]] [--only NAME] [--ours-only] [--variant NAME:key=value,...]
// Beside ours, on the same frames, runs eVO's plain keyframe chain (<name>/chain; --ours-only
// leaves it out) and each --variant (ours with the named StereoOdometryConfig fields changed).
// DIR receives <name>_gt.tum and <name>_est.tum (`evo_ape tum DIR/x_gt.tum DIR/x_est.tum`),
// with --frames also <name>_frames.csv (per pair: state, tracks, inliers, keyframe, CPU time).
// The missions' trajectories are read from test/data/trajectories/<name>.tum when present
// (base_link in the mission's map frame), else analytic look-alikes are flown.
// Every run gets the autopilot's attitude with each frame, as in flight: the true attitude with
// the simulator's AHRS errors (sim::AttitudeModel, config/m100_sim.yaml's defaults, one seed
// per sequence), for the VO's gravity prior; tilt_max is the largest roll/pitch error.
// `--variant no_gravity:tilt_prior_std_rad=0` measures without the prior.
#include "surface_teleop/odometry/stereo_odometry.h"
#include "surface_teleop/odometry/trajectory.h"
#include "surface_teleop/sim/attitude_model.h"
#include "surface_teleop/sim/stereo_renderer.h"
#include "thread_cpu_time.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

using namespace surface_teleop;

namespace
{
using surface_teleop::bench::threadCpuMs;

constexpr double kFrameRateHz = 20.0;
constexpr double kGravity = 9.81;

// A pose of the flight plan: position in map and heading.
struct Waypoint
{
  double x, y, z, yaw;
};

using PositionYaw = std::function<Waypoint(double)>;

// Base_link with the roll and pitch a multirotor needs for the plan's horizontal acceleration
// (the camera is rigidly mounted: the image tilts when the vehicle accelerates).
Eigen::Isometry3d vehiclePose(const PositionYaw& plan, double t)
{
  const double h = 0.05;
  const Waypoint a = plan(t - h), b = plan(t), c = plan(t + h);
  const Eigen::Vector2d accel((a.x - 2 * b.x + c.x) / (h * h), (a.y - 2 * b.y + c.y) / (h * h));
  const double cy = std::cos(b.yaw), sy = std::sin(b.yaw);
  const double forward = cy * accel.x() + sy * accel.y();
  const double left = -sy * accel.x() + cy * accel.y();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(b.x, b.y, b.z);
  T.linear() = (Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(std::atan(forward / kGravity), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(-std::atan(left / kGravity), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

// Straight segments between waypoints, each flown with a smooth (cosine) speed profile that
// stops at the waypoint, at most v_mps and w_rad_s on average.
struct WaypointPlan
{
  std::vector<Waypoint> points;
  std::vector<double> times;  // arrival time at each waypoint

  WaypointPlan(std::vector<Waypoint> waypoints, double v_mps, double w_rad_s)
    : points(std::move(waypoints))
  {
    times.push_back(0.0);
    for (size_t i = 1; i < points.size(); ++i)
    {
      const Waypoint& a = points[i - 1];
      const Waypoint& b = points[i];
      const double distance = std::sqrt((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y) +
                                        (b.z - a.z) * (b.z - a.z));
      times.push_back(times.back() +
                      std::max({distance / v_mps, std::abs(b.yaw - a.yaw) / w_rad_s, 1.0}));
    }
  }
  double duration() const
  {
    return times.back();
  }
  Waypoint operator()(double t) const
  {
    if (t <= 0.0)
      return points.front();
    if (t >= times.back())
      return points.back();
    const size_t i = std::upper_bound(times.begin(), times.end(), t) - times.begin();
    const double s = 0.5 - 0.5 * std::cos(M_PI * (t - times[i - 1]) / (times[i] - times[i - 1]));
    const Waypoint& a = points[i - 1];
    const Waypoint& b = points[i];
    return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.z + s * (b.z - a.z),
            a.yaw + s * (b.yaw - a.yaw)};
  }
};

struct Sequence
{
  std::string name;
  std::string scene_origin;
  std::string description;
  odometry::Trajectory ground_truth;  // at the frame stamps
};

odometry::Trajectory sample(const PositionYaw& plan, double duration_s)
{
  odometry::Trajectory trajectory;
  for (int i = 0; i <= static_cast<int>(duration_s * kFrameRateHz); ++i)
    trajectory.append(i / kFrameRateHz, vehiclePose(plan, i / kFrameRateHz));
  return trajectory;
}

// The lead's mission trajectory when it exists, resampled at the frame rate.
bool loadMission(const std::string& name, odometry::Trajectory* trajectory)
{
  const std::string path =
      std::string(SURFACE_TELEOP_SOURCE_DIR) + "/test/data/trajectories/" + name + ".tum";
  if (!std::ifstream(path))
    return false;
  const odometry::Trajectory file = odometry::Trajectory::loadTum(path);
  if (file.size() < 2)
    return false;
  const double t0 = file.poses().front().stamp_s;
  for (int i = 0;; ++i)
  {
    Eigen::Isometry3d T;
    if (!file.interpolate(t0 + i / kFrameRateHz, &T))
      break;
    trajectory->append(i / kFrameRateHz, T);
  }
  return true;
}

std::vector<Sequence> sequences()
{
  std::vector<Sequence> out;
  // cylinder: circling the pillar at 4.5 m from its axis, facing it, climbing from 1.5 m to
  // 7.5 m and back down (0.45 m/s along the circle).
  {
    Sequence s{"cylinder", "cylinder", "pillar, r 4.5 m, z 1.5-7.5 m", {}};
    if (!loadMission(s.name, &s.ground_truth))
    {
      const PositionYaw plan = [](double t)
      {
        const double angle = 0.1 * t;
        const double z = 4.5 - 3.0 * std::cos(2.0 * M_PI * t / 60.0);
        return Waypoint{4.5 * std::cos(angle), 4.5 * std::sin(angle), z, angle + M_PI};
      };
      s.ground_truth = sample(plan, 60.0);
    }
    else
      s.description = "test/data/trajectories/cylinder.tum";
    out.push_back(std::move(s));
  }
  // plane: lawnmower 4 m in front of the mezzanine facade (the virtual plane y = 0, facing +y).
  {
    Sequence s{"plane", "plane", "lawnmower, x -5..5 m, z 1.5/3.5/5.5 m", {}};
    if (!loadMission(s.name, &s.ground_truth))
    {
      const double yaw = M_PI / 2;
      const WaypointPlan plan({{-5, 0, 1.5, yaw},
                               {5, 0, 1.5, yaw},
                               {5, 0, 3.5, yaw},
                               {-5, 0, 3.5, yaw},
                               {-5, 0, 5.5, yaw},
                               {5, 0, 5.5, yaw}},
                              0.35, 0.3);
      s.ground_truth = sample(plan, plan.duration());
    }
    else
      s.description = "test/data/trajectories/plane.tum";
    out.push_back(std::move(s));
  }
  // tunnel: along the wagon's right side, over its roof looking along the axis, back along
  // its left side.
  {
    Sequence s{"tunnel", "tunnel", "wagon: side, roof, other side", {}};
    if (!loadMission(s.name, &s.ground_truth))
    {
      const double up = M_PI / 2;
      const WaypointPlan plan({{-6, -4.0, 0.8, up},
                               {6, -4.0, 0.8, up},
                               {6, -3.2, 2.3, up},
                               {6, 0.0, 3.5, 0.0},
                               {-6, 0.0, 3.5, 0.0},
                               {-6, 3.2, 2.3, -up},
                               {6, 3.2, 2.3, -up}},
                              0.35, 0.3);
      s.ground_truth = sample(plan, plan.duration());
    }
    else
      s.description = "test/data/trajectories/tunnel.tum";
    out.push_back(std::move(s));
  }
  // fast_yaw: spins at 0.9 rad/s (two turns) while drifting 2 m sideways near the pillar.
  {
    Sequence s{"fast_yaw", "cylinder", "two turns at 0.9 rad/s, 2 m sideways", {}};
    const PositionYaw plan = [](double t) {
      return Waypoint{4.5, -1.0 + 0.1 * t, 2.0 + 0.05 * t, M_PI + 0.9 * t};
    };
    s.ground_truth = sample(plan, 4.0 * M_PI / 0.9);
    out.push_back(std::move(s));
  }
  // low_texture: above the mezzanine deck, facing the freshly painted (textureless) stretch
  // of the back wall from 3 m, sliding along it.
  {
    Sequence s{"low_texture", "plane", "3 m from the painted wall, 4 m sideways", {}};
    const WaypointPlan plan(
        {{2.0, 11.0, 6.0, M_PI / 2}, {6.0, 11.0, 6.0, M_PI / 2}, {2.0, 11.0, 6.5, M_PI / 2}}, 0.3,
        0.3);
    s.ground_truth = sample(plan, plan.duration());
    out.push_back(std::move(s));
  }
  // long_loop: a 70 s loop of the hall around the pillar (radius 8 m) looking where it flies,
  // height waving between 1.5 and 3.5 m, back to the start.
  {
    Sequence s{"long_loop", "cylinder", "70 s loop r 8 m, flying forward", {}};
    const double period = 70.0;
    const PositionYaw plan = [period](double t)
    {
      const double angle = 2.0 * M_PI * t / period;
      return Waypoint{8.0 * std::cos(angle), 8.0 * std::sin(angle),
                      2.5 - std::cos(4.0 * M_PI * t / period), angle + M_PI / 2};
    };
    s.ground_truth = sample(plan, period);
    out.push_back(std::move(s));
  }
  return out;
}

double percentile(std::vector<double> v, double p)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
}
// One VO fed the sequence's frames, with what the table prints.
struct Run
{
  std::string name;
  odometry::StereoOdometry vo;
  odometry::Trajectory estimate;
  std::vector<double> cpu_ms, wall_ms;
  int lost = 0;
  double max_tilt_deg = 0.0;  // roll/pitch error: angle between the body z axes
  std::uint32_t keyframes = 0;
  std::string first_reason;
  std::ofstream frames;

  Run(std::string run_name, const vision::StereoCameraConfig& camera,
      const Eigen::Isometry3d& T_B_C, const odometry::StereoOdometry::Config& config)
    : name(std::move(run_name)), vo(camera, T_B_C, config)
  {
  }

  void process(const odometry::StampedPose& truth, const sim::StereoRenderer::Frame& frame,
               const Eigen::Quaterniond& attitude)
  {
    // As in flight: the first frame, and the first after a LOST one, are anchored on the
    // estimator's pose (here the ground truth).
    if (vo.needsAnchor())
      vo.reset(truth.T_M_B);
    const double cpu0 = threadCpuMs();
    const odometry::StereoOdometry::Result result =
        vo.process(truth.stamp_s, frame.left, frame.right, &attitude);
    cpu_ms.push_back(threadCpuMs() - cpu0);
    wall_ms.push_back(result.processing_time_ms);
    if (frames.is_open())
      frames << truth.stamp_s << ',' << static_cast<int>(result.state) << ','
             << result.features_tracked << ',' << result.inliers << ',' << result.keyframe_id << ','
             << cpu_ms.back() << ",\"" << result.reason << "\"\n";
    if (result.state == odometry::StereoOdometry::State::kOk)
    {
      estimate.append(truth.stamp_s, result.T_M_B);
      keyframes = result.keyframe_id;
      const double c = (result.T_M_B.linear().col(2)).dot(truth.T_M_B.linear().col(2));
      max_tilt_deg = std::max(max_tilt_deg, std::acos(std::min(1.0, c)) * 180.0 / M_PI);
    }
    else
    {
      ++lost;
      if (first_reason.empty())
        first_reason = result.reason;
    }
  }
};

// --variant NAME:key=value,...: one more VO beside ours, with some fields changed.
struct Variant
{
  std::string name;
  std::vector<std::pair<std::string, double>> fields;
};

bool parseVariant(const std::string& text, Variant* variant)
{
  const size_t colon = text.find(':');
  if (colon == std::string::npos || colon == 0)
    return false;
  variant->name = text.substr(0, colon);
  std::string rest = text.substr(colon + 1);
  while (!rest.empty())
  {
    const size_t comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      return false;
    variant->fields.emplace_back(item.substr(0, eq), std::atof(item.c_str() + eq + 1));
    rest = comma == std::string::npos ? std::string() : rest.substr(comma + 1);
  }
  return true;
}

// False when `key` is not one of the fields a variant may change.
bool setField(odometry::StereoOdometry::Config* c, const std::string& key, double value)
{
  if (key == "window_keyframes")
    c->window_keyframes = static_cast<int>(value);
  else if (key == "window_iterations")
    c->window_iterations = static_cast<int>(value);
  else if (key == "window_max_error_px")
    c->window_max_error_px = value;
  else if (key == "track_from_reference")
    c->track_from_reference = value != 0.0;
  else if (key == "rereference_at_keyframes")
    c->rereference_at_keyframes = value != 0.0;
  else if (key == "reference_klt_levels")
    c->reference_klt_levels = static_cast<int>(value);
  else if (key == "max_forward_backward_error_px")
    c->max_forward_backward_error_px = value;
  else if (key == "keyframe_inlier_ratio")
    c->keyframe_inlier_ratio = value;
  else if (key == "min_keyframe_inliers")
    c->min_keyframe_inliers = static_cast<int>(value);
  else if (key == "keyframe_refill_ratio")
    c->keyframe_refill_ratio = value;
  else if (key == "klt_window_px")
    c->klt_window_px = static_cast<int>(value);
  else if (key == "warp_reference_rotation")
    c->warp_reference_rotation = value != 0.0;
  else if (key == "warp_min_rotation_rad")
    c->warp_min_rotation_rad = value;
  else if (key == "border_px")
    c->border_px = static_cast<int>(value);
  else if (key == "max_features_per_cell")
    c->max_features_per_cell = static_cast<int>(value);
  else if (key == "tilt_prior_std_rad")
    c->tilt_prior_std_rad = value;
  else if (key == "tilt_prior_pixel_sigma_px")
    c->tilt_prior_pixel_sigma_px = value;
  else
    return false;
  return true;
}

// "plane/chain" -> "plane_chain" for the files of --out.
std::string fileName(std::string name)
{
  std::replace(name.begin(), name.end(), '/', '_');
  return name;
}
}  // namespace

int main(int argc, char** argv)
{
  std::string out_dir, only;
  bool frames_csv = false;  // --frames: <out>/<name>_frames.csv, one row per pair
  bool ours_only = false;   // --ours-only: without eVO's plain chain beside ours
  std::vector<Variant> variants;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out_dir = argv[++i];
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--frames"))
      frames_csv = true;
    else if (!std::strcmp(argv[i], "--ours-only"))
      ours_only = true;
    else if (!std::strcmp(argv[i], "--variant") && i + 1 < argc)
    {
      Variant v;
      odometry::StereoOdometry::Config probe;
      if (!parseVariant(argv[++i], &v))
      {
        std::fprintf(stderr, "bench_vo: --variant wants NAME:key=value,... (got '%s')\n", argv[i]);
        return 2;
      }
      for (const auto& [key, value] : v.fields)
        if (!setField(&probe, key, value))
        {
          std::fprintf(stderr, "bench_vo: --variant: no field '%s' to change\n", key.c_str());
          return 2;
        }
      variants.push_back(v);
    }
    else
    {
      std::fprintf(stderr,
                   "usage: bench_vo [--out DIR [--frames]] [--only NAME] [--ours-only] [--variant "
                   "NAME:key=value,...]...\n");
      return 2;
    }
  }
  if (frames_csv && out_dir.empty())
  {
    std::fprintf(stderr, "bench_vo: --frames needs --out DIR\n");
    return 2;
  }
  if (!out_dir.empty())
  {
    // Made (or refused) before the sequences are rendered and flown, not after.
    std::error_code error;
    std::filesystem::create_directories(out_dir, error);
    if (error || !std::filesystem::is_directory(out_dir))
    {
      std::fprintf(stderr, "bench_vo: --out %s: cannot create the directory (%s)\n",
                   out_dir.c_str(), error.message().c_str());
      return 2;
    }
  }
  cv::setNumThreads(1);  // the budget is for one core

  const std::string scene_file =
      std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/scenes/warehouse.yaml";
  sim::StereoRenderer::Config camera_config;  // config/m100_sim.yaml's camera block
  camera_config.noise_stddev_gray = 1.5;
  camera_config.gain_jitter = 0.02;
  camera_config.right_gain_ratio = 0.97;
  camera_config.optical_blur_sigma_px = 0.5;
  const sim::StereoRig rig;

  std::printf("bench_vo: %s, 640x480 at %.0f Hz, one thread; errors without alignment\n",
              scene_file.c_str(), kFrameRateHz);
  std::printf("%-15s %6s %8s %8s %8s %7s %9s %8s %5s %5s %7s %7s %7s\n", "sequence", "frames",
              "dist_m", "ate_cm", "max_cm", "end_%", "rot_d/min", "tilt_max", "lost", "kf",
              "med_ms", "p99_ms", "wall_ms");
  std::vector<double> all_cpu_ms;
  std::vector<Sequence> all = sequences();
  std::uint64_t attitude_seed = 0;
  for (Sequence& seq : all)
  {
    ++attitude_seed;  // per sequence, whichever are run
    if (!only.empty() && seq.name != only)
      continue;
    auto scene = std::make_shared<const sim::Scene>(sim::loadScene(scene_file, seq.scene_origin));
    sim::StereoRenderer renderer(scene, camera_config);
    vision::StereoCameraConfig camera;
    camera.fx_px = renderer.intrinsics().fx_px;
    camera.fy_px = renderer.intrinsics().fy_px;
    camera.cx_px = renderer.intrinsics().cx_px;
    camera.cy_px = renderer.intrinsics().cy_px;
    camera.baseline_m = camera_config.baseline_m;
    // As config/stereo_odometry.yaml: landmarks under the take-off floor are false matches.
    // SURFACE_TELEOP_VO_BENCH_FLOOR=off measures without (min_landmark_z_m = -inf).
    odometry::StereoOdometry::Config vo_config;
    const char* floor = std::getenv("SURFACE_TELEOP_VO_BENCH_FLOOR");
    if (!(floor && std::string(floor) == "off"))
      vo_config.min_landmark_z_m = -0.25;
    // Ours (the defaults) and, on the same frames, eVO's plain chain: frame-to-frame tracks
    // and each keyframe's landmarks from its pose alone (no window adjustment).
    std::vector<Run> runs;
    runs.emplace_back(seq.name, camera, rig.leftInBase(), vo_config);
    if (!ours_only)
    {
      odometry::StereoOdometry::Config chain = vo_config;
      chain.window_keyframes = 1;
      chain.track_from_reference = false;
      chain.rereference_at_keyframes = false;
      chain.keyframe_refill_ratio = 1.0;
      runs.emplace_back(seq.name + "/chain", camera, rig.leftInBase(), chain);
    }
    for (const Variant& v : variants)
    {
      odometry::StereoOdometry::Config changed = vo_config;
      for (const auto& [key, value] : v.fields)
        setField(&changed, key, value);
      const std::string why = odometry::validate(changed);
      if (!why.empty())
      {
        std::fprintf(stderr, "bench_vo: --variant %s: %s\n", v.name.c_str(), why.c_str());
        return 2;
      }
      runs.emplace_back(seq.name + "/" + v.name, camera, rig.leftInBase(), changed);
    }
    for (Run& run : runs)
      if (frames_csv && !out_dir.empty())
      {
        run.frames.open(out_dir + "/" + fileName(run.name) + "_frames.csv");
        run.frames << "stamp_s,state,features_tracked,inliers,keyframe_id,cpu_ms,reason\n";
      }
    sim::AttitudeModel::Config ahrs_config;
    ahrs_config.seed = attitude_seed;
    sim::AttitudeModel ahrs(ahrs_config);
    for (const odometry::StampedPose& truth : seq.ground_truth.poses())
    {
      const sim::StereoRenderer::Frame frame = renderer.render(truth.T_M_B * rig.leftInBase());
      const Eigen::Quaterniond attitude =
          ahrs.measure(Eigen::Quaterniond(truth.T_M_B.linear()), 1.0 / kFrameRateHz);
      for (Run& run : runs)
        run.process(truth, frame, attitude);
    }
    for (Run& run : runs)
    {
      if (run.name == seq.name)
        all_cpu_ms.insert(all_cpu_ms.end(), run.cpu_ms.begin(), run.cpu_ms.end());
      const odometry::TrajectoryErrors e = odometry::compare(seq.ground_truth, run.estimate);
      std::printf("%-15s %6zu %8.1f %8.2f %8.2f %7.2f %9.2f %8.2f %5d %5u %7.2f %7.2f %7.2f\n",
                  run.name.c_str(), seq.ground_truth.size(), e.distance_m, 100.0 * e.ate_rmse_m,
                  100.0 * e.max_error_m, e.end_drift_percent, e.rotation_drift_deg_per_min,
                  run.max_tilt_deg, run.lost, run.keyframes, percentile(run.cpu_ms, 0.5),
                  percentile(run.cpu_ms, 0.99), percentile(run.wall_ms, 0.5));
      if (!run.first_reason.empty())
        std::printf("%-15s first LOST: %s\n", "", run.first_reason.c_str());
      if (!out_dir.empty())
        run.estimate.saveTum(out_dir + "/" + fileName(run.name) + "_est.tum");
    }
    std::fflush(stdout);
    if (!out_dir.empty())
      seq.ground_truth.saveTum(out_dir + "/" + seq.name + "_gt.tum");
  }
  std::printf(
      "all: per pair %.2f ms median, %.2f ms p99 of CPU time on one core "
      "(targets 10 / 20 ms)\n",
      percentile(all_cpu_ms, 0.5), percentile(all_cpu_ms, 0.99));
  for (const Sequence& seq : all)
    if (only.empty() || seq.name == only)
      std::printf("  %-12s %s\n", seq.name.c_str(), seq.description.c_str());
  if (!ours_only)
    std::printf(
        "  <name>/chain: eVO's plain keyframe chain on the same frames (frame-to-frame "
        "tracks, no window adjustment)\n");
  return 0;
}
