// Depth benchmark (issue 12): our ELAS-style matcher against OpenCV's StereoSGBM (MODE_SGBM and
// MODE_SGBM_3WAY) and StereoBM, all with the same numDisparities and one thread
// (cv::setNumThreads(1)), on real pairs with ground truth (Middlebury 2014 Motorcycle from
// python3-skimage, Middlebury 2006 Aloe from opencv-doc via scripts/fetch_aloe.sh; each at full
// and half size), on frames of the simulated warehouse and on synthetic frames.
//
// Every method of a dataset runs once per round, rounds repeated (--repeats, default 7): the
// machine's load weighs on all alike; each time is the median over the rounds. Our matcher runs
// in two builds of the same sources in this one binary: the default build (portable,
// -march=x86-64-v3 unless SURFACE_TELEOP_VISION_NATIVE) and a -march=native one.
//
// Scores follow the Middlebury conventions, over pixels with a valid ground truth: bad-N over
// all of them (a missing disparity counts as bad), bad-2 over the pixels the method estimated,
// density (share of them estimated); then the same outside the left band x < numDisparities,
// where a partner may lie outside the right image (SGBM and BM leave that band empty).
// Run by `scripts/run bench depth`; `bench_depth --help` for the options.
#include "depth_bench_elas.h"
#include "depth_bench_map.h"

#include "surface_teleop/sim/stereo_renderer.h"
#include "surface_teleop/vision/disparity_metrics.h"
#include "surface_teleop/vision/elas_matcher.h"
#include "surface_teleop/vision/stereo_datasets.h"
#include "surface_teleop/vision/synthetic_stereo.h"
#include "thread_cpu_time.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace
{
using surface_teleop::bench::threadCpuMs;

using surface_teleop::vision::DisparityErrors;
using surface_teleop::vision::ElasConfig;
using surface_teleop::vision::ElasMatcher;
using surface_teleop::vision::ElasPreset;
using surface_teleop::vision::evaluateDisparity;
using surface_teleop::vision::StereoDataset;

struct Options
{
  int repeats = 7;
  bool native = true;
  bool real_only = false;
  std::string only;         // substring of the dataset names to run
  std::string save_frames;  // folder to write the simulated frames to (PNG + ground truth)
};

// One method of the table: a name and a function filling a CV_32FC1 disparity (-1: none).
struct Method
{
  std::string name;
  std::function<void(cv::Mat*)> run;
  bool ours_robotics_default = false;  // the row the targets are checked on
  bool sgbm_3way = false;
  bool sgbm = false;
};

struct Row
{
  std::string name;
  double time_ms = 0.0;  // median CPU time of the thread (one-thread methods)
  double wall_ms = 0.0;  // median wall-clock time
  DisparityErrors all;
  DisparityErrors outside_band;
  cv::Mat disparity;
};

double medianOf(std::vector<double> values)
{
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::vector<Row> measure(const std::vector<Method>& methods, const StereoDataset& data, int repeats)
{
  std::vector<std::vector<double>> times(methods.size());
  std::vector<std::vector<double>> walls(methods.size());
  std::vector<cv::Mat> disparity(methods.size());
  // One untimed round first: buffers, page faults, the matcher's workspace.
  for (size_t m = 0; m < methods.size(); ++m)
  {
    methods[m].run(&disparity[m]);
  }
  for (int i = 0; i < repeats; ++i)
  {
    for (size_t m = 0; m < methods.size(); ++m)
    {
      const double cpu_start = threadCpuMs();
      const auto start = std::chrono::steady_clock::now();
      methods[m].run(&disparity[m]);
      walls[m].push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      times[m].push_back(threadCpuMs() - cpu_start);
    }
  }
  std::vector<Row> rows;
  for (size_t m = 0; m < methods.size(); ++m)
  {
    Row row;
    row.name = methods[m].name;
    row.time_ms = medianOf(times[m]);
    row.wall_ms = medianOf(walls[m]);
    row.all = evaluateDisparity(disparity[m], data.ground_truth);
    row.outside_band =
        evaluateDisparity(disparity[m], data.ground_truth, cv::Mat(), data.num_disparities);
    row.disparity = disparity[m];
    rows.push_back(row);
  }
  return rows;
}

// OpenCV's documented recommendation for P1 / P2 (8 and 32 x channels x block area).
cv::Ptr<cv::StereoSGBM> makeSgbm(int num_disparities, int mode)
{
  const int block = 5;
  return cv::StereoSGBM::create(0, num_disparities, block, 8 * block * block, 32 * block * block, 1,
                                63, 10, 100, 2, mode);
}

cv::Ptr<cv::StereoBM> makeBm(int num_disparities)
{
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(num_disparities, 9);
  bm->setPreFilterCap(31);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->setSpeckleWindowSize(100);
  bm->setSpeckleRange(2);
  bm->setDisp12MaxDiff(1);
  return bm;
}

// OpenCV's fixed point (4 fractional bits, invalid below minDisparity) to ours. Timed with the
// method: a user of its output needs the conversion too.
void fromFixedPoint(const cv::Mat& fixed_point, cv::Mat* disparity)
{
  fixed_point.convertTo(*disparity, CV_32F, 1.0 / 16.0);
  disparity->setTo(surface_teleop::vision::kInvalidDisparity, fixed_point < 0);
}

void printParameters()
{
  const cv::Ptr<cv::StereoSGBM> sgbm = makeSgbm(64, cv::StereoSGBM::MODE_SGBM_3WAY);
  std::printf(
      "StereoSGBM (MODE_SGBM and MODE_SGBM_3WAY): minDisparity=0 numDisparities=<dataset> "
      "blockSize=%d P1=%d P2=%d disp12MaxDiff=%d preFilterCap=%d uniquenessRatio=%d "
      "speckleWindowSize=%d speckleRange=%d\n",
      sgbm->getBlockSize(), sgbm->getP1(), sgbm->getP2(), sgbm->getDisp12MaxDiff(),
      sgbm->getPreFilterCap(), sgbm->getUniquenessRatio(), sgbm->getSpeckleWindowSize(),
      sgbm->getSpeckleRange());
  const cv::Ptr<cv::StereoBM> bm = makeBm(64);
  std::printf(
      "StereoBM: numDisparities=<dataset> blockSize=%d preFilterCap=%d textureThreshold=%d "
      "uniquenessRatio=%d speckleWindowSize=%d speckleRange=%d disp12MaxDiff=%d\n",
      bm->getBlockSize(), bm->getPreFilterCap(), bm->getTextureThreshold(),
      bm->getUniquenessRatio(), bm->getSpeckleWindowSize(), bm->getSpeckleRange(),
      bm->getDisp12MaxDiff());
  std::printf("OpenCV %s, cv::getNumThreads() = %d\n", CV_VERSION, cv::getNumThreads());
}

void printHeader()
{
  std::printf("%-24s %-34s %7s %7s %6s | %6s %6s %6s %6s %5s | %6s %6s %6s %6s\n", "dataset",
              "method", "cpu_ms", "wall_ms", "ratio", "dens%", "bad1%", "bad2%", "b2est%", "mae",
              "dens%", "bad1%", "bad2%", "b2est%");
  std::printf("%-24s %-34s %7s %7s %6s | %-34s | %-27s\n", "", "", "", "", "",
              "all valid ground-truth pixels", "outside the band x < ndisp");
}

// ratio: the row's time over `reference_ms`, CPU times unless on_wall.
void printRow(const std::string& dataset, const Row& row, double reference_ms, bool on_wall = false)
{
  const DisparityErrors& a = row.all;
  const DisparityErrors& b = row.outside_band;
  std::printf(
      "%-24s %-34s %7.1f %7.1f %5.2fx | %6.1f %6.1f %6.1f %6.2f %5.2f | %6.1f %6.1f %6.1f "
      "%6.2f\n",
      dataset.c_str(), row.name.c_str(), row.time_ms, row.wall_ms,
      (on_wall ? row.wall_ms : row.time_ms) / reference_ms, 100 * a.density, 100 * a.bad1,
      100 * a.bad2, 100 * a.bad2_estimated, a.mean_abs_error_px, 100 * b.density, 100 * b.bad1,
      100 * b.bad2, 100 * b.bad2_estimated);
  std::fflush(stdout);
}

// The two builds of our matcher side by side: the share of pixels whose disparity is the same
// float (an invalid pixel is the same as another invalid one).
void printIdentical(const std::string& dataset, const std::vector<Method>& methods,
                    const std::vector<Row>& rows)
{
  std::string line;
  for (size_t a = 0; a < rows.size(); ++a)
  {
    const size_t comma = methods[a].name.find(", default");
    if (comma == std::string::npos)
    {
      continue;
    }
    const std::string preset = methods[a].name.substr(0, comma);
    for (size_t b = 0; b < rows.size(); ++b)
    {
      if (methods[b].name.rfind(preset + ", native", 0) != 0)
      {
        continue;
      }
      const cv::Mat& x = rows[a].disparity;
      const cv::Mat& y = rows[b].disparity;
      size_t same = 0;
      for (int v = 0; v < x.rows; ++v)
      {
        for (int u = 0; u < x.cols; ++u)
        {
          const float p = x.at<float>(v, u);
          const float q = y.at<float>(v, u);
          same += p == q || (p < 0.0f && q < 0.0f);
        }
      }
      char part[96];
      std::snprintf(part, sizeof(part), "  %s %.2f %%", preset.c_str(),
                    100.0 * same / static_cast<double>(x.total()));
      line += part;
    }
  }
  if (!line.empty())
  {
    std::printf("%-24s identical pixels, default vs native build:%s\n", dataset.c_str(),
                line.c_str());
  }
}

// The issue's targets for the robotics preset, default build, one thread, against the SGBMs of
// the same run.
struct TargetCheck
{
  std::string dataset;
  bool time_ok, density_ok, bad2_est_ok, bad2_all_ok;
  double time_ratio, wall_ratio, density, sgbm_density, bad2_est, sgbm_bad2_est, bad2_ratio;
};

std::vector<StereoDataset> syntheticDatasets()
{
  using surface_teleop::vision::renderSyntheticPair;
  using surface_teleop::vision::StereoCameraConfig;
  using surface_teleop::vision::SyntheticBox;
  using surface_teleop::vision::SyntheticPlane;
  using surface_teleop::vision::SyntheticSceneConfig;
  // The on-board camera: 640x480, 100 deg horizontal field of view, 27 cm baseline, with the
  // stereo_depth node's range (disparities 0..95, depths from 0.76 m).
  constexpr int kNodeDisparities = 96;
  const StereoCameraConfig camera;
  std::vector<StereoDataset> sets;

  SyntheticSceneConfig wall = surface_teleop::vision::wallAndBoxScene(camera, 4.0, 0.5, 1.6);
  wall.noise_stddev = 2.0;
  auto pair = renderSyntheticPair(wall);
  sets.push_back(
      {"synthetic wall+box", pair.left, pair.right, pair.disparity_left, kNodeDisparities});

  // Floor 1.2 m below the camera, a back wall at 9 m, two crates: strongly slanted disparity.
  SyntheticSceneConfig floor;
  floor.camera = camera;
  floor.noise_stddev = 2.0;
  floor.planes.clear();
  SyntheticPlane ground;
  ground.point_m = Eigen::Vector3d(0.0, 1.2, 0.0);
  ground.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  ground.texture.cell_m = 0.02;
  ground.texture.mean_gray = 100.0;
  floor.planes.push_back(ground);
  SyntheticPlane back;
  back.point_m = Eigen::Vector3d(0.0, 0.0, 9.0);
  back.normal = Eigen::Vector3d(0.0, 0.0, -1.0);
  back.texture.cell_m = 0.05;
  back.texture.seed = 5;
  floor.planes.push_back(back);
  SyntheticBox crate;
  crate.min_m = Eigen::Vector3d(-1.6, 0.4, 2.5);
  crate.max_m = Eigen::Vector3d(-0.8, 1.2, 3.3);
  crate.texture.cell_m = 0.015;
  crate.texture.seed = 9;
  floor.boxes.push_back(crate);
  crate.min_m = Eigen::Vector3d(0.7, 0.0, 4.0);
  crate.max_m = Eigen::Vector3d(1.9, 1.2, 5.0);
  crate.texture.seed = 13;
  crate.texture.mean_gray = 150.0;
  floor.boxes.push_back(crate);
  pair = renderSyntheticPair(floor);
  sets.push_back(
      {"synthetic floor+crates", pair.left, pair.right, pair.disparity_left, kNodeDisparities});
  return sets;
}

// Frames of the simulator's warehouse (the on-board camera's view during the three missions),
// with the simulator's sensor effects; ground truth from its depth: d = fx B / Z.
std::vector<StereoDataset> warehouseDatasets()
{
  using namespace surface_teleop::sim;
  StereoRenderer::Config config;  // the camera block of config/m100_sim.yaml
  config.noise_stddev_gray = 1.5;
  config.gain_jitter = 0.02;
  config.right_gain_ratio = 0.97;
  config.optical_blur_sigma_px = 0.5;
  const std::string scene_file =
      std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/scenes/warehouse.yaml";
  struct View
  {
    const char* name;
    const char* mission;
    double x, y, z, yaw;  // the vehicle in the mission's map frame
  };
  const View views[] = {{"warehouse pillar", "cylinder", -4.5, 0.0, 3.0, 0.0},
                        {"warehouse mezzanine", "plane", 2.0, 0.0, 2.5, M_PI / 2},
                        {"warehouse deck, high", "plane", 4.0, 0.0, 5.9, M_PI / 2},
                        {"warehouse wagon side", "tunnel", 0.0, -3.4, 1.8, M_PI / 2}};
  std::vector<StereoDataset> sets;
  for (const View& v : views)
  {
    auto scene = std::make_shared<const Scene>(loadScene(scene_file, v.mission));
    StereoRenderer renderer(scene, config);
    Eigen::Isometry3d T_M_B = Eigen::Isometry3d::Identity();
    T_M_B.translation() = Eigen::Vector3d(v.x, v.y, v.z);
    T_M_B.linear() = Eigen::AngleAxisd(v.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const StereoRenderer::Frame frame = renderer.render(T_M_B * StereoRig().leftInBase());
    cv::Mat disparity(frame.depth_left_m.size(), CV_32FC1);
    const double fb = renderer.intrinsics().fx_px * config.baseline_m;
    for (int r = 0; r < disparity.rows; ++r)
      for (int c = 0; c < disparity.cols; ++c)
      {
        const float z = frame.depth_left_m.at<float>(r, c);
        disparity.at<float>(r, c) = std::isfinite(z) && z > 0.0f
                                        ? static_cast<float>(fb / z)
                                        : std::numeric_limits<float>::infinity();
      }
    // The search range covers the ground truth, as on the real pairs: the wagon's side is as
    // close as 0.58 m (124 px), nearer than the node's 96 disparities reach (0.76 m).
    double max_d = 0.0;
    cv::minMaxLoc(disparity, nullptr, &max_d, nullptr, nullptr, disparity < 1e6f);
    const int num_disparities = std::max(96, (static_cast<int>(max_d) + 1 + 15) / 16 * 16);
    sets.push_back({v.name, frame.left, frame.right, disparity, num_disparities});
  }
  return sets;
}

std::vector<Method> methodsFor(
    const StereoDataset& data, const Options& options,
    const std::vector<std::pair<std::string, depth_bench::ElasBuild>>& builds,
    std::vector<std::unique_ptr<depth_bench::ElasRunner>>* keep)
{
  std::vector<Method> methods;
  const int nd = data.num_disparities;
  for (const char* preset : {"robotics", "middlebury"})
  {
    for (const auto& [build_name, build] : builds)
    {
      keep->push_back(build.make(preset, nd, 1));
      depth_bench::ElasRunner* runner = keep->back().get();
      Method m;
      m.name = std::string("ours ") + preset + ", " + build_name + " " + build.simd_path;
      m.run = [runner, &data](cv::Mat* d) { runner->match(data.left, data.right, d); };
      m.ours_robotics_default = std::string(preset) == "robotics" && build_name == "default";
      methods.push_back(std::move(m));
    }
  }
  struct OpenCvState
  {
    cv::Ptr<cv::StereoMatcher> matcher;
    cv::Mat fixed_point;
  };
  auto opencv = [&](const std::string& name, cv::Ptr<cv::StereoMatcher> matcher)
  {
    auto state = std::make_shared<OpenCvState>();
    state->matcher = matcher;
    Method m;
    m.name = name;
    m.run = [state, &data](cv::Mat* d)
    {
      state->matcher->compute(data.left, data.right, state->fixed_point);
      fromFixedPoint(state->fixed_point, d);
    };
    return m;
  };
  methods.push_back(opencv("OpenCV StereoSGBM", makeSgbm(nd, cv::StereoSGBM::MODE_SGBM)));
  methods.back().sgbm = true;
  methods.push_back(
      opencv("OpenCV StereoSGBM 3-way", makeSgbm(nd, cv::StereoSGBM::MODE_SGBM_3WAY)));
  methods.back().sgbm_3way = true;
  methods.push_back(opencv("OpenCV StereoBM", makeBm(nd)));
  (void)options;
  return methods;
}

TargetCheck checkTargets(const std::string& dataset, const std::vector<Method>& methods,
                         const std::vector<Row>& rows)
{
  const Row* ours = nullptr;
  const Row* sgbm3 = nullptr;
  const Row* sgbm = nullptr;
  for (size_t i = 0; i < methods.size(); ++i)
  {
    ours = methods[i].ours_robotics_default ? &rows[i] : ours;
    sgbm3 = methods[i].sgbm_3way ? &rows[i] : sgbm3;
    sgbm = methods[i].sgbm ? &rows[i] : sgbm;
  }
  // Against the better of the two SGBM modes for each figure.
  const double best_density = std::max(sgbm->all.density, sgbm3->all.density);
  const double best_bad2_est = std::min(sgbm->all.bad2_estimated, sgbm3->all.bad2_estimated);
  const double best_bad2 = std::min(sgbm->all.bad2, sgbm3->all.bad2);
  TargetCheck t;
  t.dataset = dataset;
  t.time_ratio = ours->time_ms / sgbm3->time_ms;
  t.wall_ratio = ours->wall_ms / sgbm3->wall_ms;
  t.density = ours->all.density;
  t.sgbm_density = best_density;
  t.bad2_est = ours->all.bad2_estimated;
  t.sgbm_bad2_est = best_bad2_est;
  t.bad2_ratio = ours->all.bad2 / best_bad2;
  t.time_ok = t.time_ratio <= 0.7;
  t.density_ok = t.density >= best_density;
  t.bad2_est_ok = t.bad2_est <= best_bad2_est;
  t.bad2_all_ok = t.bad2_ratio <= 0.7;
  return t;
}

void printTargets(const std::vector<TargetCheck>& checks)
{
  std::printf(
      "\nTargets, ours robotics default build, one thread, against SGBM of the same run "
      "(time: 3-way's, judged on CPU time, wall-clock in brackets; the scores: the better of "
      "MODE_SGBM and MODE_SGBM_3WAY):\n");
  std::printf("%-24s %-22s %-22s %-22s %-18s\n", "dataset", "cpu (wall) <= 0.7x 3way",
              "density >= SGBM", "bad2 est <= SGBM", "bad2 <= 0.7x SGBM");
  int failed = 0;
  for (const TargetCheck& t : checks)
  {
    char a[64], b[64], c[64], d[64];
    std::snprintf(a, sizeof(a), "%.2fx (%.2fx) %s", t.time_ratio, t.wall_ratio,
                  t.time_ok ? "ok" : "MISSED");
    std::snprintf(b, sizeof(b), "%.1f/%.1f %s", 100 * t.density, 100 * t.sgbm_density,
                  t.density_ok ? "ok" : "MISSED");
    std::snprintf(c, sizeof(c), "%.2f/%.2f %s", 100 * t.bad2_est, 100 * t.sgbm_bad2_est,
                  t.bad2_est_ok ? "ok" : "MISSED");
    std::snprintf(d, sizeof(d), "%.2fx %s", t.bad2_ratio, t.bad2_all_ok ? "ok" : "MISSED");
    std::printf("%-24s %-22s %-22s %-22s %-18s\n", t.dataset.c_str(), a, b, c, d);
    failed += !t.time_ok + !t.density_ok + !t.bad2_est_ok + !t.bad2_all_ok;
  }
  std::printf("%d of %zu target figures missed\n", failed, 4 * checks.size());
}

// The robotics preset before issue 12 (confident pixels only: no border support, untextured
// pixels not matched, gaps up to 3 px filled, nothing checked), for the before / after table.
ElasConfig roboticsBeforeIssue12()
{
  ElasConfig c = ElasConfig::fromPreset(ElasPreset::kRobotics);
  c.candidate_step_px = 6;
  c.support_ratio = 0.85;
  c.add_border_support = false;
  c.gamma = 3.0;
  c.sradius_px = 2;
  c.match_texture = 1;
  c.ipol_gap_width_px = 3;
  c.fill_check_cost = 0;
  return c;
}

// Textureless areas (the wagon's bland panels): the robotics preset before (confident pixels
// only) and after (everything filled, then the filled pixels checked against the images).
void runBeforeAfter(const std::vector<StereoDataset>& sets, int repeats)
{
  std::printf(
      "\nRobotics preset before and after issue 12 (default build, one thread; ratio: CPU time "
      "relative to before)\n");
  printHeader();
  for (const StereoDataset& data : sets)
  {
    ElasConfig before = roboticsBeforeIssue12();
    before.disp_max_px = data.num_disparities - 1;
    ElasConfig after = ElasConfig::fromPreset(ElasPreset::kRobotics);
    after.disp_max_px = data.num_disparities - 1;
    ElasMatcher m_before(before);
    ElasMatcher m_after(after);
    std::vector<Method> methods(2);
    methods[0].name = "robotics before (confident only)";
    methods[0].run = [&](cv::Mat* d) { m_before.match(data.left, data.right, d); };
    methods[1].name = "robotics after (filled + checked)";
    methods[1].run = [&](cv::Mat* d) { m_after.match(data.left, data.right, d); };
    const std::vector<Row> rows = measure(methods, data, repeats);
    for (const Row& row : rows)
    {
      printRow(data.name, row, rows[0].time_ms);
    }
  }
}

// Optional multi-threaded mode: the robotics preset at 1 and 2 threads (default build).
void runThreadScaling(const std::vector<StereoDataset>& sets, int repeats)
{
  std::printf(
      "\nThreads (robotics preset, default build): time at 1 and 2 threads; ratio: wall-clock "
      "time relative to 1 thread (the CPU time column is the calling thread's only)\n");
  printHeader();
  for (const StereoDataset& data : sets)
  {
    std::vector<std::unique_ptr<ElasMatcher>> matchers;
    std::vector<Method> methods;
    for (int threads : {1, 2})
    {
      ElasConfig config = ElasConfig::fromPreset(ElasPreset::kRobotics);
      config.disp_max_px = data.num_disparities - 1;
      config.threads = threads;
      matchers.push_back(std::make_unique<ElasMatcher>(config));
      ElasMatcher* m = matchers.back().get();
      methods.push_back({"robotics, " + std::to_string(threads) + " thread(s)",
                         [m, &data](cv::Mat* d) { m->match(data.left, data.right, d); }});
    }
    const std::vector<Row> rows = measure(methods, data, repeats);
    for (const Row& row : rows)
    {
      printRow(data.name, row, rows[0].wall_ms, true);
    }
  }
}

void saveFrame(const std::string& directory, const StereoDataset& data)
{
  std::string stem = data.name;
  std::replace(stem.begin(), stem.end(), ' ', '_');
  stem = directory + "/" + stem;
  cv::imwrite(stem + "_left.png", data.left);
  cv::imwrite(stem + "_right.png", data.right);
  cv::FileStorage file(stem + "_disparity.yml.gz", cv::FileStorage::WRITE);
  file << "disparity" << data.ground_truth;
}

bool parseOptions(int argc, char** argv, Options* options)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "--repeats" && i + 1 < argc)
    {
      options->repeats = std::max(1, std::atoi(argv[++i]));
    }
    else if (arg == "--no-native")
    {
      options->native = false;
    }
    else if (arg == "--real-only")
    {
      options->real_only = true;
    }
    else if (arg == "--only" && i + 1 < argc)
    {
      options->only = argv[++i];
    }
    else if (arg == "--save-frames" && i + 1 < argc)
    {
      options->save_frames = argv[++i];
    }
    else
    {
      std::printf(
          "usage: bench_depth [--repeats N (7)] [--no-native] [--real-only] [--only NAME]\n"
          "                   [--save-frames DIR]\n"
          "  --no-native: time the default build only; --real-only: no simulated frames;\n"
          "  --only: datasets whose name contains NAME; --save-frames: write the simulated\n"
          "  frames to DIR (<name>_left.png, _right.png, _disparity.yml.gz). Aloe is read from\n"
          "  $SURFACE_TELEOP_ALOE_DIR or <source>/.ws/data/aloe (scripts/fetch_aloe.sh).\n");
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv)
{
  Options options;
  if (!parseOptions(argc, argv, &options))
  {
    return 2;
  }
  cv::setNumThreads(1);
  std::printf(
      "bench_depth: one thread on every side; each method once per round, %d rounds after an "
      "untimed one, median CPU time of the thread and median wall-clock time; ratio: CPU time "
      "over SGBM 3-way's. Scores over valid ground-truth pixels (Middlebury): bad-N "
      "counts a missing pixel as bad, b2est is bad-2 over the estimated pixels only.\n",
      options.repeats);
  printParameters();
  std::vector<std::pair<std::string, depth_bench::ElasBuild>> builds = {
      {"default", depth_bench::defaultElasBuild()}};
  if (options.native)
  {
    builds.push_back({"native", depth_bench::nativeElasBuild()});
  }
  for (const auto& [name, build] : builds)
  {
    std::printf("ours, %s build: %s, vector path %s\n", name.c_str(), build.flags, build.simd_path);
  }
  try
  {
    std::vector<StereoDataset> sets;
    std::string why;
    for (int factor : {1, 2})
    {
      StereoDataset data;
      if (surface_teleop::vision::loadMotorcycle(surface_teleop::vision::skimageDataDirectory(),
                                                 factor, &data, &why))
      {
        sets.push_back(data);
      }
      else
      {
        std::printf("skipped: %s\n", why.c_str());
      }
      if (surface_teleop::vision::loadAloe(surface_teleop::vision::aloeDataDirectory(), factor,
                                           &data, &why))
      {
        sets.push_back(data);
      }
      else
      {
        std::printf("skipped: %s\n", why.c_str());
      }
    }
    const size_t real = sets.size();
    if (!options.real_only)
    {
      for (StereoDataset& data : warehouseDatasets())
      {
        if (!options.save_frames.empty())
        {
          saveFrame(options.save_frames, data);
        }
        sets.push_back(std::move(data));
      }
      for (StereoDataset& data : syntheticDatasets())
      {
        sets.push_back(std::move(data));
      }
    }
    if (!options.only.empty())
    {
      sets.erase(std::remove_if(sets.begin(), sets.end(),
                                [&](const StereoDataset& d)
                                { return d.name.find(options.only) == std::string::npos; }),
                 sets.end());
    }
    for (const StereoDataset& data : sets)
    {
      std::printf("%s: numDisparities %d\n", data.name.c_str(), data.num_disparities);
    }
    printHeader();
    std::vector<TargetCheck> checks;
    for (size_t i = 0; i < sets.size(); ++i)
    {
      const StereoDataset& data = sets[i];
      std::vector<std::unique_ptr<depth_bench::ElasRunner>> keep;
      const std::vector<Method> methods = methodsFor(data, options, builds, &keep);
      const std::vector<Row> rows = measure(methods, data, options.repeats);
      double sgbm3_ms = 1.0;
      for (size_t m = 0; m < methods.size(); ++m)
      {
        sgbm3_ms = methods[m].sgbm_3way ? rows[m].time_ms : sgbm3_ms;
      }
      for (const Row& row : rows)
      {
        printRow(data.name, row, sgbm3_ms);
      }
      printIdentical(data.name, methods, rows);
      if (data.name.rfind("synthetic", 0) != 0)
      {
        checks.push_back(checkTargets(data.name, methods, rows));
      }
    }
    (void)real;
    printTargets(checks);
    runBeforeAfter(sets, options.repeats);
    if (!options.real_only)
    {
      ElasConfig band_invalid = ElasConfig::fromPreset(ElasPreset::kRobotics);
      band_invalid.band_extension_run_px = 0;
      depth_bench::printWagonMapCompleteness(
          SURFACE_TELEOP_SOURCE_DIR, {{"robotics before issue 12", roboticsBeforeIssue12()},
                                      {"robotics, left band invalid", band_invalid},
                                      {"robotics", ElasConfig::fromPreset(ElasPreset::kRobotics)}});
    }
    runThreadScaling(sets, options.repeats);
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "bench_depth: %s\n", e.what());
    return 1;
  }
  return 0;
}
