// Building blocks of the ELAS-style matcher (see elas_matcher.h), private to the vision
// library. Plain functions on plain data; thread-safe as long as the outputs are not shared.
#pragma once

#include "surface_teleop/vision/elas_matcher.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace surface_teleop
{
namespace vision
{
inline namespace SURFACE_TELEOP_ELAS_BUILD
{
namespace elas
{
constexpr int kDescriptorBytes = 16;
// Descriptor footprint: Sobel (+-1) plus the sampling pattern (+-2).
constexpr int kDescriptorRadius = 2;
// Support points sum the descriptor distance at the centre and at (+-2, +-2) (Sec. 3.1 matches
// support points on a wider window than dense pixels, as they must be reliable).
constexpr int kSupportRadius = 2;

// Sec. 3.1: 16 bytes per pixel, row-major, rows of `stride` pixels (the width rounded up to
// 16) between `pad` zero descriptors on each side, 16-byte aligned so that one descriptor is
// one SSE register. The padding lets 16 pixels be compared at once with their partners at
// any disparity up to `pad` without bounds checks (the out-of-image lanes are masked out).
struct DescriptorImage
{
  int width = 0;
  int height = 0;
  int stride = 0;
  int pad = 0;
  cv::Mat data;     // height x ((pad + stride + pad) * 16), CV_8U
  cv::Mat texture;  // height x width, CV_16U: sum over the descriptor of |byte - 128|

  const uint8_t* at(int u, int v) const
  {
    return data.ptr<uint8_t>(v) + (pad + u) * kDescriptorBytes;
  }
  int textureAt(int u, int v) const
  {
    return texture.ptr<uint16_t>(v)[u];
  }
};

// Scratch buffers kept from one frame to the next: fresh multi-megabyte buffers cost a page
// fault per 4 KiB on first touch, which here is as much as the computation they hold.
struct Workspace
{
  cv::Mat padded;
  cv::Mat planes[2];
  std::vector<int> labels;
  std::vector<int> sizes;
  std::vector<cv::Vec3i> runs;
  std::vector<int> run_of;
  cv::Mat intensity;
  cv::Mat padded_disparity;
  cv::Mat padded_intensity;
  cv::Mat filtered;
  std::vector<float> line_sum;
  std::vector<float> line_weights;
};

// Runs task(i) for i in [0, tasks) on up to `threads` threads (the calling one included) and
// returns when all are done. Tasks must not share outputs.
void parallelTasks(int threads, int tasks, const std::function<void(int)>& task);

// Descriptors of a CV_8UC1 image, with pad_px descriptors of padding on each side of a row;
// reuses the buffers of *out when the size matches.
void computeDescriptors(const cv::Mat& image, int pad_px, Workspace* ws, DescriptorImage* out);

// L1 distance of two descriptors.
inline int descriptorDistance(const uint8_t* a, const uint8_t* b)
{
#if defined(__SSE2__)
  const __m128i s = _mm_sad_epu8(_mm_load_si128(reinterpret_cast<const __m128i*>(a)),
                                 _mm_load_si128(reinterpret_cast<const __m128i*>(b)));
  return _mm_cvtsi128_si32(s) + _mm_extract_epi16(s, 4);
#else
  int sum = 0;
  for (int k = 0; k < kDescriptorBytes; ++k)
  {
    sum += a[k] > b[k] ? a[k] - b[k] : b[k] - a[k];
  }
  return sum;
#endif
}

// costs[i] = (or += when kAccumulate) the L1 distance between `reference` and the i-th of
// n consecutive descriptors from `run`. Neighbouring disparities are neighbouring descriptors
// of a row, so one AVX-512 (AVX2) psadbw compares 4 (2) disparities.
template <bool kAccumulate>
inline void descriptorDistances(const uint8_t* reference, const uint8_t* run, int n, int* costs)
{
  int i = 0;
#if defined(__AVX512BW__)
  {
    const __m512i ref =
        _mm512_broadcast_i32x4(_mm_load_si128(reinterpret_cast<const __m128i*>(reference)));
    const __m256i pick = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
    for (; i + 4 <= n; i += 4)
    {
      __m512i s = _mm512_sad_epu8(ref, _mm512_loadu_si512(run + i * kDescriptorBytes));
      s = _mm512_add_epi64(s, _mm512_bsrli_epi128(s, 8));
      const __m128i four =
          _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm512_cvtepi64_epi32(s), pick));
      __m128i* out = reinterpret_cast<__m128i*>(costs + i);
      _mm_storeu_si128(out, kAccumulate ? _mm_add_epi32(_mm_loadu_si128(out), four) : four);
    }
  }
#endif
#if defined(__AVX2__)
  {
    const __m256i ref =
        _mm256_broadcastsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(reference)));
    for (; i + 2 <= n; i += 2)
    {
      __m256i s = _mm256_sad_epu8(
          ref, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(run + i * kDescriptorBytes)));
      s = _mm256_add_epi64(s, _mm256_bsrli_epi128(s, 8));
      const int c0 = _mm256_cvtsi256_si32(s);
      const int c1 = _mm256_extract_epi32(s, 4);
      costs[i] = kAccumulate ? costs[i] + c0 : c0;
      costs[i + 1] = kAccumulate ? costs[i + 1] + c1 : c1;
    }
  }
#endif
  for (; i < n; ++i)
  {
    const int c = descriptorDistance(reference, run + i * kDescriptorBytes);
    costs[i] = kAccumulate ? costs[i] + c : c;
  }
}

// Sec. 3.1: unique, textured, left-right consistent support points on the candidate grid,
// after the removal of inconsistent and redundant ones. Disparities are sub-pixel.
// Candidate rows are matched in `threads` bands in parallel (same result).
std::vector<SupportPoint> computeSupportPoints(const DescriptorImage& left,
                                               const DescriptorImage& right,
                                               const ElasConfig& config, int threads = 1);

// Adds points on the image border, each copying the disparity of the nearest support point
// on its row (left/right border) or column band (top/bottom border), and the four corners.
void addBorderSupport(cv::Size size, int column_band_px, std::vector<SupportPoint>* points);

// The left support points seen from the right image: (u - d, v, d).
std::vector<SupportPoint> toRightImage(const std::vector<SupportPoint>& left_points);

// Sec. 3.2: Delaunay triangulation; each triangle holds three indices into points.
struct Triangle
{
  int a = 0;
  int b = 0;
  int c = 0;
};
std::vector<Triangle> triangulate(const std::vector<SupportPoint>& points, cv::Size size);

// Piecewise-planar prior mu(u, v) (CV_32FC1): each triangle's plane through its three
// support points, kInvalidDisparity outside every triangle.
void rasterizePrior(const std::vector<SupportPoint>& points, const std::vector<Triangle>& triangles,
                    cv::Size size, cv::Mat* prior);

// Pixels given a disparity by the filling steps (not set in `matched`) keep it only when
// their partner at that disparity (+-1) is in the image and looks alike: descriptor distance
// <= max_cost. A filled pixel on a textureless surface passes; one whose partner shows something
// else (a half-occlusion filled with the background, a hole filled across) does not. A pixel of
// the left band, whose partner would lie left of the right image, keeps its disparity only when
// it is the extension of the surface on its right: the first matched pixel right of it and the
// band_run_px - 1 after it matched and within similarity_px of each other and of its value.
struct FillCheck
{
  int max_cost = 0;
  int band_run_px = 0;  // 0: the band stays invalid
  double similarity_px = 1.0;
};
void checkFilledPixels(const DescriptorImage& left, const DescriptorImage& right,
                       const cv::Mat& matched, const FillCheck& check, cv::Mat* disparity);

// Sec. 3.2: candidate disparities per grid cell (sorted), from the support points of the cell
// and its 8 neighbours.
struct CandidateGrid
{
  int cell_px = 1;
  int cols = 0;
  int rows = 0;
  std::vector<int> offsets;  // cols * rows + 1 entries into disparities
  std::vector<int16_t> disparities;
};
void buildCandidateGrid(const std::vector<SupportPoint>& points, cv::Size size,
                        const ElasConfig& config, CandidateGrid* grid);

// Sec. 3.2: MAP disparity of every pixel of `reference` given the prior and the grid.
// reference_is_left: the partner pixel of (u, v) is (u - d, v) in the right image; else the
// reference is the right image and the partner is (u + d, v) in the left one.
// Rows are matched in `threads` bands in parallel (the result does not depend on it).
void matchDense(const DescriptorImage& reference, const DescriptorImage& partner,
                bool reference_is_left, const cv::Mat& prior, const CandidateGrid& grid,
                const ElasConfig& config, int threads, cv::Mat* disparity);

// Post-processing, in place on CV_32FC1 disparity maps.
void leftRightCheck(const cv::Mat& right, double threshold_px, cv::Mat* left);
void removeSmallSegments(double similarity_px, int min_size_px, Workspace* ws, cv::Mat* disparity);
// Gap interpolation along rows then columns (see ElasConfig::ipol_*).
struct GapFill
{
  int max_width_px = 0;
  double discon_threshold_px = 0.0;
  bool across_discontinuities = true;  // fill with the background end when the ends disagree
  bool from_border = true;             // fill runs touching the border with their one end
};
void interpolateGaps(const GapFill& fill, cv::Mat* disparity);
void adaptiveMean(const cv::Mat& image, double intensity_threshold, double discon_threshold_px,
                  Workspace* ws, cv::Mat* disparity);
void medianFilter(Workspace* ws, cv::Mat* disparity);

}  // namespace elas
}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
