// Real stereo pairs with ground truth, for the depth benchmark and the matcher's tests:
// - Middlebury 2014 Motorcycle at 741x500, shipped by Debian's python3-skimage
//   (skimage/data/motorcycle_{left,right}.png, motorcycle_disp.npz: float32, inf = unknown);
// - Middlebury 2006 Aloe at 1282x1110, shipped by Debian's opencv-doc (aloeL.jpg, aloeR.jpg,
//   aloeGT.png: 8 bits, gray level = disparity in full-size pixels, 0 = unknown), fetched into
//   .ws/data/aloe/ by scripts/fetch_aloe.sh.
// Part of the surface_teleop_vision_datasets library (OpenCV imgcodecs, zlib), not of the
// on-board vision library.
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace surface_teleop
{
namespace vision
{
struct StereoDataset
{
  std::string name;  // e.g. "Aloe 641x555"
  cv::Mat left;      // CV_8UC1, rectified
  cv::Mat right;     // CV_8UC1
  // CV_32FC1 left disparity in pixels of this size; +inf where unknown.
  cv::Mat ground_truth;
  // Search range for a matcher: the ground truth's maximum + 1, rounded up to 16 (SGBM's
  // numDisparities; ELAS disp_max_px = num_disparities - 1).
  int num_disparities = 0;
};

// Divides the pair by `factor` (1: as shipped; 2: half size): images by area averaging, the
// ground truth by blocks of factor x factor: a block's disparity is its mean / factor when all
// its pixels are known and span at most `factor` full-size pixels, else unknown (a depth edge
// inside the block has no single disparity at the lower resolution).
StereoDataset downscaleDataset(const StereoDataset& full, int factor);

// Folder of python3-skimage's data.
std::string skimageDataDirectory();
// $SURFACE_TELEOP_ALOE_DIR when set, else <source>/.ws/data/aloe.
std::string aloeDataDirectory();

// Each returns false with the reason (missing file and how to get it) in *why; throws
// std::runtime_error when a file is there but malformed.
bool loadMotorcycle(const std::string& directory, int factor, StereoDataset* out, std::string* why);
bool loadAloe(const std::string& directory, int factor, StereoDataset* out, std::string* why);

// The first member of a .npz archive (stored or deflated) as a 2-D little-endian float32
// C-order array. Throws std::runtime_error on anything else.
cv::Mat readNpzFloat2d(const std::string& path);

}  // namespace vision
}  // namespace surface_teleop
