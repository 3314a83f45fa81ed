// Loaders of the real stereo pairs (see stereo_datasets.h).
#include "surface_teleop/vision/stereo_datasets.h"

#include <zlib.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace vision
{
namespace
{
uint32_t readLe(const unsigned char* p, int bytes)
{
  uint32_t value = 0;
  for (int i = bytes - 1; i >= 0; --i)
  {
    value = (value << 8) | p[i];
  }
  return value;
}

// First member of a .npz (a zip of .npy files, stored or deflated), as the raw .npy bytes.
std::vector<unsigned char> readFirstNpzMember(const std::string& path)
{
  std::ifstream file(path, std::ios::binary);
  if (!file)
  {
    throw std::runtime_error("cannot open " + path);
  }
  const std::vector<unsigned char> zip((std::istreambuf_iterator<char>(file)),
                                       std::istreambuf_iterator<char>());
  if (zip.size() < 30 || readLe(zip.data(), 4) != 0x04034b50)
  {
    throw std::runtime_error(path + " is not a zip archive");
  }
  const uint32_t method = readLe(&zip[8], 2);
  uint32_t compressed = readLe(&zip[18], 4);
  const uint32_t size = readLe(&zip[22], 4);
  const size_t data = 30 + readLe(&zip[26], 2) + readLe(&zip[28], 2);
  if (size == 0 || compressed == 0 || data + compressed > zip.size())
  {
    throw std::runtime_error(path + ": member sizes missing from the local header");
  }
  std::vector<unsigned char> out(size);
  if (method == 0)
  {
    std::memcpy(out.data(), &zip[data], size);
    return out;
  }
  if (method != 8)
  {
    throw std::runtime_error(path + ": unsupported zip compression method");
  }
  z_stream stream{};
  stream.next_in = const_cast<unsigned char*>(&zip[data]);
  stream.avail_in = compressed;
  stream.next_out = out.data();
  stream.avail_out = size;
  // Raw deflate: zip members carry no zlib header.
  if (inflateInit2(&stream, -MAX_WBITS) != Z_OK || inflate(&stream, Z_FINISH) != Z_STREAM_END)
  {
    inflateEnd(&stream);
    throw std::runtime_error(path + ": corrupt deflate stream");
  }
  inflateEnd(&stream);
  return out;
}

// A little-endian float32, C-order, 2-D .npy array.
cv::Mat parseNpyFloat2d(const std::vector<unsigned char>& npy)
{
  if (npy.size() < 12 || std::memcmp(npy.data(), "\x93NUMPY", 6) != 0)
  {
    throw std::runtime_error("not a .npy array");
  }
  const int major = npy[6];
  const size_t header_len = major == 1 ? readLe(&npy[8], 2) : readLe(&npy[8], 4);
  const size_t header_start = major == 1 ? 10 : 12;
  const std::string header(reinterpret_cast<const char*>(&npy[header_start]), header_len);
  if (header.find("'<f4'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos)
  {
    throw std::runtime_error("expected a C-order float32 array, header: " + header);
  }
  int rows = 0;
  int cols = 0;
  const size_t shape = header.find("'shape': (");
  if (shape == std::string::npos ||
      std::sscanf(header.c_str() + shape, "'shape': (%d, %d)", &rows, &cols) != 2)
  {
    throw std::runtime_error("expected a 2-D array, header: " + header);
  }
  const size_t data = header_start + header_len;
  if (npy.size() < data + static_cast<size_t>(rows) * cols * 4)
  {
    throw std::runtime_error("truncated .npy array");
  }
  cv::Mat array(rows, cols, CV_32FC1);
  std::memcpy(array.data, &npy[data], static_cast<size_t>(rows) * cols * 4);
  return array;
}

bool fileExists(const std::string& path)
{
  return static_cast<bool>(std::ifstream(path));
}

int numDisparitiesOf(const cv::Mat& ground_truth)
{
  float max_d = 0.0f;
  for (int v = 0; v < ground_truth.rows; ++v)
  {
    const float* row = ground_truth.ptr<float>(v);
    for (int u = 0; u < ground_truth.cols; ++u)
    {
      if (std::isfinite(row[u]))
      {
        max_d = std::max(max_d, row[u]);
      }
    }
  }
  return (static_cast<int>(std::floor(max_d)) + 1 + 15) / 16 * 16;
}

std::string sizeName(const std::string& stem, const cv::Mat& image)
{
  return stem + " " + std::to_string(image.cols) + "x" + std::to_string(image.rows);
}

}  // namespace

cv::Mat readNpzFloat2d(const std::string& path)
{
  return parseNpyFloat2d(readFirstNpzMember(path));
}

StereoDataset downscaleDataset(const StereoDataset& full, int factor)
{
  if (factor < 1)
  {
    throw std::invalid_argument("downscaleDataset: factor must be >= 1");
  }
  if (factor == 1)
  {
    return full;
  }
  StereoDataset out;
  const cv::Size size(full.left.cols / factor, full.left.rows / factor);
  const cv::Rect crop(0, 0, size.width * factor, size.height * factor);
  cv::resize(full.left(crop), out.left, size, 0, 0, cv::INTER_AREA);
  cv::resize(full.right(crop), out.right, size, 0, 0, cv::INTER_AREA);
  out.ground_truth.create(size, CV_32FC1);
  const float unknown = std::numeric_limits<float>::infinity();
  for (int v = 0; v < size.height; ++v)
  {
    float* dst = out.ground_truth.ptr<float>(v);
    for (int u = 0; u < size.width; ++u)
    {
      double sum = 0.0;
      float lo = unknown;
      float hi = -unknown;
      bool known = true;
      for (int dv = 0; dv < factor && known; ++dv)
      {
        const float* src = full.ground_truth.ptr<float>(v * factor + dv) + u * factor;
        for (int du = 0; du < factor; ++du)
        {
          known = known && std::isfinite(src[du]) && src[du] > 0.0f;
          sum += src[du];
          lo = std::min(lo, src[du]);
          hi = std::max(hi, src[du]);
        }
      }
      dst[u] = known && hi - lo <= static_cast<float>(factor)
                   ? static_cast<float>(sum / (factor * factor) / factor)
                   : unknown;
    }
  }
  out.num_disparities = numDisparitiesOf(out.ground_truth);
  const size_t space = full.name.find(' ');
  out.name = sizeName(full.name.substr(0, space), out.left);
  return out;
}

std::string skimageDataDirectory()
{
  return "/usr/lib/python3/dist-packages/skimage/data";
}

std::string aloeDataDirectory()
{
  const char* dir = std::getenv("SURFACE_TELEOP_ALOE_DIR");
  if (dir != nullptr && dir[0] != '\0')
  {
    return dir;
  }
  return std::string(SURFACE_TELEOP_SOURCE_DIR) + "/.ws/data/aloe";
}

bool loadMotorcycle(const std::string& directory, int factor, StereoDataset* out, std::string* why)
{
  const std::string left = directory + "/motorcycle_left.png";
  const std::string right = directory + "/motorcycle_right.png";
  const std::string disp = directory + "/motorcycle_disp.npz";
  if (!fileExists(left) || !fileExists(right) || !fileExists(disp))
  {
    *why = "Motorcycle: " + directory +
           "/motorcycle_{left,right}.png or motorcycle_disp.npz not found: apt-get install "
           "python3-skimage";
    return false;
  }
  StereoDataset full;
  full.left = cv::imread(left, cv::IMREAD_GRAYSCALE);
  full.right = cv::imread(right, cv::IMREAD_GRAYSCALE);
  if (full.left.empty() || full.right.empty() || full.left.size() != full.right.size())
  {
    throw std::runtime_error("Motorcycle: cannot decode " + left + " and " + right);
  }
  // Unknown pixels are inf already.
  full.ground_truth = readNpzFloat2d(disp);
  if (full.ground_truth.size() != full.left.size())
  {
    throw std::runtime_error("Motorcycle: ground truth and images differ in size");
  }
  full.num_disparities = numDisparitiesOf(full.ground_truth);
  full.name = sizeName("Motorcycle", full.left);
  *out = downscaleDataset(full, factor);
  return true;
}

bool loadAloe(const std::string& directory, int factor, StereoDataset* out, std::string* why)
{
  const std::string left = directory + "/aloeL.jpg";
  const std::string right = directory + "/aloeR.jpg";
  const std::string gt = directory + "/aloeGT.png";
  if (!fileExists(left) || !fileExists(right) || !fileExists(gt))
  {
    *why = "Aloe: " + directory +
           "/{aloeL.jpg,aloeR.jpg,aloeGT.png} not found: run scripts/fetch_aloe.sh (from "
           "Debian's opencv-doc) or set SURFACE_TELEOP_ALOE_DIR";
    return false;
  }
  StereoDataset full;
  full.left = cv::imread(left, cv::IMREAD_GRAYSCALE);
  full.right = cv::imread(right, cv::IMREAD_GRAYSCALE);
  const cv::Mat gt8 = cv::imread(gt, cv::IMREAD_UNCHANGED);
  if (full.left.empty() || full.right.empty() || full.left.size() != full.right.size())
  {
    throw std::runtime_error("Aloe: cannot decode " + left + " and " + right);
  }
  if (gt8.type() != CV_8UC1 || gt8.size() != full.left.size())
  {
    throw std::runtime_error("Aloe: " + gt + " is not an 8-bit map of the images' size");
  }
  // Gray level = disparity at full size (the right image warped by it matches the left one
  // best at scale 1, checked against 0.5, 0.9, 1.1 and 2), 0 = unknown.
  gt8.convertTo(full.ground_truth, CV_32F);
  full.ground_truth.setTo(std::numeric_limits<float>::infinity(), gt8 == 0);
  full.num_disparities = numDisparitiesOf(full.ground_truth);
  full.name = sizeName("Aloe", full.left);
  *out = downscaleDataset(full, factor);
  return true;
}

}  // namespace vision
}  // namespace surface_teleop
