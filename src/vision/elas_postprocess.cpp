// Post-processing of the dense disparity, as in the experiments of Geiger et al. (ACCV 2010):
// left-right check, small segments, gap interpolation, then a median or an adaptive mean.
#include "elas_internal.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace surface_teleop
{
namespace vision
{
inline namespace SURFACE_TELEOP_ELAS_BUILD
{
namespace elas
{
void leftRightCheck(const cv::Mat& right, double threshold_px, cv::Mat* left)
{
  const int width = left->cols;
  const float threshold = static_cast<float>(threshold_px);
  for (int v = 0; v < left->rows; ++v)
  {
    float* l = left->ptr<float>(v);
    const float* r = right.ptr<float>(v);
    // Branch-free (validity is unpredictable near edges), so the compiler can vectorise it.
    for (int u = 0; u < width; ++u)
    {
      const float d = l[u];
      const float x_right = static_cast<float>(u) - d + 0.5f;
      const int u_right = static_cast<int>(x_right);  // rounds where x_right >= 0
      const bool inside = d >= 0.0f && x_right >= 0.0f && u_right < width;
      const float d_right = r[inside ? u_right : 0];
      const bool consistent = inside && d_right >= 0.0f && std::abs(d_right - d) <= threshold;
      l[u] = consistent ? d : kInvalidDisparity;
    }
  }
}

namespace
{
int findRoot(std::vector<int>& parent, int i)
{
  while (parent[i] != i)
  {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

}  // namespace

void removeSmallSegments(double similarity_px, int min_size_px, Workspace* ws, cv::Mat* disparity)
{
  if (min_size_px <= 1)
  {
    return;
  }
  // Connected components (4-connectivity, neighbours joined when their disparities differ by
  // at most similarity_px) over horizontal runs rather than pixels: a run is a maximal row
  // segment of joined pixels, and union-find links the runs that touch vertically. Far fewer
  // elements than pixels, and the per-pixel tests are predictable inside smooth surfaces.
  const int width = disparity->cols;
  const int height = disparity->rows;
  const float sim = static_cast<float>(similarity_px);
  std::vector<int>& parent = ws->labels;    // per run
  std::vector<int>& size = ws->sizes;       // per run: its length, then its segment's size
  std::vector<cv::Vec3i>& runs = ws->runs;  // row, begin, end (exclusive)
  parent.clear();
  size.clear();
  runs.clear();
  std::vector<int>& run_of = ws->run_of;  // run of each pixel of the current and previous row
  run_of.assign(2 * static_cast<size_t>(width), -1);
  for (int v = 0; v < height; ++v)
  {
    const float* row = disparity->ptr<float>(v);
    int* current = &run_of[(v % 2) * width];
    const int* previous = &run_of[((v + 1) % 2) * width];
    for (int u = 0; u < width; ++u)
    {
      if (!isValidDisparity(row[u]))
      {
        current[u] = -1;
        continue;
      }
      if (u > 0 && current[u - 1] >= 0 && std::abs(row[u] - row[u - 1]) <= sim)
      {
        current[u] = current[u - 1];
        ++runs.back()[2];
        continue;
      }
      current[u] = static_cast<int>(runs.size());
      parent.push_back(current[u]);
      runs.emplace_back(v, u, u + 1);
    }
    if (v == 0)
    {
      continue;
    }
    const float* up = disparity->ptr<float>(v - 1);
    int last_a = -1;
    int last_b = -1;
    for (int u = 0; u < width; ++u)
    {
      const int a = current[u];
      const int b = previous[u];
      if (a < 0 || b < 0 || (a == last_a && b == last_b) || std::abs(row[u] - up[u]) > sim)
      {
        continue;
      }
      last_a = a;
      last_b = b;
      const int ra = findRoot(parent, a);
      const int rb = findRoot(parent, b);
      if (ra != rb)
      {
        parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }
  size.assign(runs.size(), 0);
  for (size_t r = 0; r < runs.size(); ++r)
  {
    size[findRoot(parent, static_cast<int>(r))] += runs[r][2] - runs[r][1];
  }
  for (size_t r = 0; r < runs.size(); ++r)
  {
    if (size[findRoot(parent, static_cast<int>(r))] < min_size_px)
    {
      float* row = disparity->ptr<float>(runs[r][0]);
      std::fill(row + runs[r][1], row + runs[r][2], kInvalidDisparity);
    }
  }
}

namespace
{
// One line of gap interpolation; `at(i)` is the i-th disparity of the line.
template <typename At>
void interpolateLine(int length, const GapFill& fill, At at)
{
  const float discon = static_cast<float>(fill.discon_threshold_px);
  int i = 0;
  while (i < length)
  {
    if (isValidDisparity(at(i)))
    {
      ++i;
      continue;
    }
    const int begin = i;
    while (i < length && !isValidDisparity(at(i)))
    {
      ++i;
    }
    const int end = i;  // gap is [begin, end)
    if (end - begin > fill.max_width_px)
    {
      continue;
    }
    const bool has_left = begin > 0;
    const bool has_right = end < length;
    if (has_left && has_right)
    {
      const float d0 = at(begin - 1);
      const float d1 = at(end);
      if (std::abs(d1 - d0) <= discon)
      {
        const float step = (d1 - d0) / static_cast<float>(end - begin + 1);
        for (int k = begin; k < end; ++k)
        {
          at(k) = d0 + step * static_cast<float>(k - begin + 1);
        }
      }
      else if (fill.across_discontinuities)
      {
        // A depth edge: the gap is a half-occlusion, which belongs to the background.
        const float background = std::min(d0, d1);
        for (int k = begin; k < end; ++k)
        {
          at(k) = background;
        }
      }
    }
    else if ((has_left || has_right) && fill.from_border)
    {
      const float value = has_left ? at(begin - 1) : at(end);
      for (int k = begin; k < end; ++k)
      {
        at(k) = value;
      }
    }
  }
}

}  // namespace

void interpolateGaps(const GapFill& fill, cv::Mat* disparity)
{
  if (fill.max_width_px <= 0)
  {
    return;
  }
  for (int v = 0; v < disparity->rows; ++v)
  {
    float* row = disparity->ptr<float>(v);
    interpolateLine(disparity->cols, fill, [row](int i) -> float& { return row[i]; });
  }
  const size_t step = disparity->step1();
  for (int u = 0; u < disparity->cols; ++u)
  {
    float* col = disparity->ptr<float>() + u;
    interpolateLine(disparity->rows, fill, [col, step](int i) -> float& { return col[i * step]; });
  }
}

namespace
{
constexpr int kMeanRadius = 3;

// One pass of the adaptive mean over a line of n pixels; the neighbour at offset k of pixel
// i is at index i + k of `d_at` / `i_at` (the caller lays out rows or columns that way).
// Branch-free over i with the taps unrolled and the sums in registers, so that the compiler
// vectorises it over i (8 pixels per AVX2 step). The taps are summed in the order k = 0..6,
// as a scalar loop would, so the result does not depend on the vector width.
void adaptiveMeanPass(const float* __restrict d, const float* __restrict intensity,
                      const float* const* d_at, const float* const* i_at, int n,
                      float inv_threshold, float discon, float* __restrict out)
{
  const float* __restrict d0 = d_at[0];
  const float* __restrict d1 = d_at[1];
  const float* __restrict d2 = d_at[2];
  const float* __restrict d4 = d_at[4];
  const float* __restrict d5 = d_at[5];
  const float* __restrict d6 = d_at[6];
  const float* __restrict i0 = i_at[0];
  const float* __restrict i1 = i_at[1];
  const float* __restrict i2 = i_at[2];
  const float* __restrict i4 = i_at[4];
  const float* __restrict i5 = i_at[5];
  const float* __restrict i6 = i_at[6];
  static_assert(kMeanRadius == 3, "the taps are unrolled for a radius of 3");
  for (int i = 0; i < n; ++i)
  {
    const float dc = d[i];
    const float ic = intensity[i];
    // The centre has weight 1.
    float sum = dc;
    float weights = 1.0f;
    auto tap = [&](float dk, float ik)
    {
      const float w_intensity = std::max(0.0f, 1.0f - std::abs(ik - ic) * inv_threshold);
      // & rather than &&: no branch, which the vectoriser needs.
      const bool use = (dk >= 0.0f) & (std::abs(dk - dc) <= discon);
      const float w = use ? w_intensity : 0.0f;
      sum += w * dk;
      weights += w;
    };
    tap(d0[i], i0[i]);
    tap(d1[i], i1[i]);
    tap(d2[i], i2[i]);
    tap(d4[i], i4[i]);
    tap(d5[i], i5[i]);
    tap(d6[i], i6[i]);
    // weights >= 1: the division is safe to compute unconditionally (no branch).
    const float mean = sum / weights;
    out[i] = dc >= 0.0f ? mean : dc;
  }
}

}  // namespace

void adaptiveMean(const cv::Mat& image, double intensity_threshold, double discon_threshold_px,
                  Workspace* ws, cv::Mat* disparity)
{
  const float inv_threshold = static_cast<float>(1.0 / intensity_threshold);
  const float discon = static_cast<float>(discon_threshold_px);
  const int width = disparity->cols;
  const int height = disparity->rows;
  cv::Mat& intensity = ws->intensity;
  image.convertTo(intensity, CV_32F);
  // Horizontal pass: the neighbours are the row itself, shifted, over the valid span. Pixels
  // within kMeanRadius of the left/right border keep fewer neighbours through the padding.
  const int pad = kMeanRadius;
  cv::Mat& d_padded = ws->padded_disparity;
  cv::Mat& i_padded = ws->padded_intensity;
  cv::copyMakeBorder(*disparity, d_padded, 0, 0, pad, pad, cv::BORDER_CONSTANT,
                     cv::Scalar(kInvalidDisparity));
  cv::copyMakeBorder(intensity, i_padded, 0, 0, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat& horizontal = ws->filtered;
  horizontal.create(height, width, CV_32F);
  const float* d_at[2 * kMeanRadius + 1];
  const float* i_at[2 * kMeanRadius + 1];
  for (int v = 0; v < height; ++v)
  {
    for (int k = 0; k <= 2 * kMeanRadius; ++k)
    {
      d_at[k] = d_padded.ptr<float>(v) + k;
      i_at[k] = i_padded.ptr<float>(v) + k;
    }
    adaptiveMeanPass(d_at[pad], i_at[pad], d_at, i_at, width, inv_threshold, discon,
                     horizontal.ptr<float>(v));
  }
  // Vertical pass, a row at a time: the neighbours are whole rows above and below; rows
  // beyond the border are invalid (weight 0).
  std::vector<float>& outside = ws->line_sum;
  outside.assign(width, kInvalidDisparity);
  for (int v = 0; v < height; ++v)
  {
    for (int k = 0; k <= 2 * kMeanRadius; ++k)
    {
      const int r = v + k - kMeanRadius;
      const bool inside = r >= 0 && r < height;
      d_at[k] = inside ? horizontal.ptr<float>(r) : outside.data();
      i_at[k] = inside ? intensity.ptr<float>(r) : outside.data();
    }
    adaptiveMeanPass(horizontal.ptr<float>(v), intensity.ptr<float>(v), d_at, i_at, width,
                     inv_threshold, discon, disparity->ptr<float>(v));
  }
}

namespace
{
// Whether the `run` pixels from u on are matched and on one surface (neighbours within
// `similar` of the first) that also holds `value`.
bool matchedRunAt(const float* d, const uint8_t* matched, int width, int u, int run, float similar,
                  float value)
{
  if (u + run > width || std::abs(value - d[u]) > similar)
  {
    return false;
  }
  for (int k = 0; k < run; ++k)
  {
    if (!matched[u + k] || std::abs(d[u + k] - d[u]) > similar)
    {
      return false;
    }
  }
  return true;
}

}  // namespace

void checkFilledPixels(const DescriptorImage& left, const DescriptorImage& right,
                       const cv::Mat& matched, const FillCheck& check, cv::Mat* disparity)
{
  const int width = disparity->cols;
  const float similar = static_cast<float>(check.similarity_px);
  for (int v = 0; v < disparity->rows; ++v)
  {
    float* d = disparity->ptr<float>(v);
    const uint8_t* m = matched.ptr<uint8_t>(v);
    // Right to left, the first matched pixel right of u: the surface a band pixel continues.
    int next_matched = width;
    for (int u = width - 1; u >= 0; --u)
    {
      if (m[u])
      {
        next_matched = u;
        continue;
      }
      if (!isValidDisparity(d[u]))
      {
        continue;
      }
      const int di = static_cast<int>(d[u] + 0.5f);
      // The partners at di - 1 .. di + 1 must be inside the right image, except in the left
      // band, where a pixel continuing the matched surface on its right keeps its extension.
      if (u - di - 1 < 0 || u - di + 1 >= right.width)
      {
        const bool extends =
            check.band_run_px > 0 && u - di - 1 < 0 &&
            matchedRunAt(d, m, width, next_matched, check.band_run_px, similar, d[u]);
        if (!extends)
        {
          d[u] = kInvalidDisparity;
        }
        continue;
      }
      const uint8_t* ref = left.at(u, v);
      const uint8_t* run = right.at(u - di - 1, v);
      int costs[3];
      descriptorDistances<false>(ref, run, 3, costs);
      if (std::min({costs[0], costs[1], costs[2]}) > check.max_cost)
      {
        d[u] = kInvalidDisparity;
      }
    }
  }
}

void medianFilter(Workspace* ws, cv::Mat* disparity)
{
  // OpenCV's 3x3 float median; invalid pixels stay invalid and never replace a valid one.
  cv::Mat& filtered = ws->filtered;
  cv::medianBlur(*disparity, filtered, 3);
  for (int v = 0; v < disparity->rows; ++v)
  {
    float* d = disparity->ptr<float>(v);
    const float* f = filtered.ptr<float>(v);
    for (int u = 0; u < disparity->cols; ++u)
    {
      if (isValidDisparity(d[u]) && isValidDisparity(f[u]))
      {
        d[u] = f[u];
      }
    }
  }
}

}  // namespace elas
}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
