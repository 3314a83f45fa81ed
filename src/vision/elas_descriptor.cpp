// Sec. 3.1 of Geiger et al. (ACCV 2010): a pixel is described by horizontal and vertical Sobel
// responses sampled around it, 16 bytes compared with the L1 distance (one SSE psadbw).
#include "elas_internal.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>

namespace surface_teleop
{
namespace vision
{
inline namespace SURFACE_TELEOP_ELAS_BUILD
{
namespace elas
{
namespace
{
// Sampling pattern, ours: 9 horizontal-gradient taps (a cross and a diagonal ring, as
// rectified matching is most sensitive along rows) and 7 vertical-gradient taps.
struct Tap
{
  bool horizontal;
  int du;
  int dv;
};
constexpr std::array<Tap, kDescriptorBytes> kPattern = {{{true, 0, -2},
                                                         {true, -2, 0},
                                                         {true, 0, 0},
                                                         {true, 2, 0},
                                                         {true, 0, 2},
                                                         {true, -1, -1},
                                                         {true, 1, -1},
                                                         {true, -1, 1},
                                                         {true, 1, 1},
                                                         {false, -2, -2},
                                                         {false, 2, -2},
                                                         {false, -2, 2},
                                                         {false, 2, 2},
                                                         {false, 0, -1},
                                                         {false, 0, 0},
                                                         {false, 0, 1}}};

// Sobel padding: the descriptor taps (+-2) plus the Sobel kernel (+-1).
constexpr int kPad = kDescriptorRadius + 1;

#if defined(__SSE2__)
// 16x16 byte transpose: row k of `in` holds tap k of 16 consecutive pixels; row j of `out`
// becomes the descriptor of pixel j. Four rounds of interleaving (8, 16, 32, 64 bits).
inline void transpose16x16(const __m128i in[16], __m128i out[16])
{
  __m128i b[16];
  for (int i = 0; i < 8; ++i)
  {
    b[2 * i] = _mm_unpacklo_epi8(in[2 * i], in[2 * i + 1]);
    b[2 * i + 1] = _mm_unpackhi_epi8(in[2 * i], in[2 * i + 1]);
  }
  __m128i c[16];
  for (int j = 0; j < 4; ++j)
  {
    for (int h = 0; h < 2; ++h)
    {
      c[j * 4 + h * 2] = _mm_unpacklo_epi16(b[4 * j + h], b[4 * j + 2 + h]);
      c[j * 4 + h * 2 + 1] = _mm_unpackhi_epi16(b[4 * j + h], b[4 * j + 2 + h]);
    }
  }
  __m128i d[16];
  for (int m = 0; m < 2; ++m)
  {
    for (int q = 0; q < 4; ++q)
    {
      d[m * 8 + q * 2] = _mm_unpacklo_epi32(c[8 * m + q], c[8 * m + 4 + q]);
      d[m * 8 + q * 2 + 1] = _mm_unpackhi_epi32(c[8 * m + q], c[8 * m + 4 + q]);
    }
  }
  for (int e = 0; e < 8; ++e)
  {
    out[2 * e] = _mm_unpacklo_epi64(d[e], d[8 + e]);
    out[2 * e + 1] = _mm_unpackhi_epi64(d[e], d[8 + e]);
  }
}
#endif

// Sobel / 2 around 128 of the padded image, horizontal (planes[0]) and vertical (planes[1]),
// saturated, in one pass: what cv::Sobel (3x3, CV_16S) then convertTo(CV_8U, 0.5, 128) give,
// rounding half to even as they do, without their two 16-bit images. Only the pixels whose
// 3x3 neighbourhood lies inside `padded` are computed: the descriptor taps read no others.
void sobelPlanes(const cv::Mat& padded, cv::Mat planes[2])
{
  const int rows = padded.rows;
  const int cols = padded.cols;
  planes[0].create(rows, cols, CV_8U);
  planes[1].create(rows, cols, CV_8U);
  auto to_byte = [](int response)
  {
    const int twice = response + 256;  // 2 (response / 2 + 128)
    const int half = twice >> 1;       // floor
    const int rounded = half + (twice & half & 1);
    return static_cast<uint8_t>(std::clamp(rounded, 0, 255));
  };
  for (int r = 1; r + 1 < rows; ++r)
  {
    const uint8_t* __restrict above = padded.ptr<uint8_t>(r - 1);
    const uint8_t* __restrict row = padded.ptr<uint8_t>(r);
    const uint8_t* __restrict below = padded.ptr<uint8_t>(r + 1);
    uint8_t* __restrict horizontal = planes[0].ptr<uint8_t>(r);
    uint8_t* __restrict vertical = planes[1].ptr<uint8_t>(r);
    for (int c = 1; c + 1 < cols; ++c)
    {
      const int dx = (above[c + 1] - above[c - 1]) + 2 * (row[c + 1] - row[c - 1]) +
                     (below[c + 1] - below[c - 1]);
      const int dy = (below[c - 1] + 2 * below[c] + below[c + 1]) -
                     (above[c - 1] + 2 * above[c] + above[c + 1]);
      horizontal[c] = to_byte(dx);
      vertical[c] = to_byte(dy);
    }
  }
}

}  // namespace

void computeDescriptors(const cv::Mat& image, int pad_px, Workspace* ws, DescriptorImage* out)
{
  const int width = image.cols;
  const int height = image.rows;
  const int stride = (width + 15) / 16 * 16;
  const cv::Size data_size((pad_px + stride + pad_px) * kDescriptorBytes, height);
  if (out->data.size() != data_size || out->pad != pad_px)
  {
    out->data.create(data_size, CV_8U);
    out->data.setTo(0);
  }
  out->width = width;
  out->height = height;
  out->stride = stride;
  out->pad = pad_px;
  out->texture.create(height, width, CV_16U);

  // Replicated border so that every tap of every pixel (and of the padding up to the
  // stride) reads defined data. Responses are Sobel / 2 around 128, saturated: strong edges
  // carry no more matching information than moderate ones.
  cv::Mat& padded = ws->padded;
  cv::copyMakeBorder(image, padded, kPad, kPad, kPad, kPad + stride - width, cv::BORDER_REPLICATE);
  cv::Mat* planes = ws->planes;
  sobelPlanes(padded, planes);

  for (int v = 0; v < height; ++v)
  {
    const uint8_t* rows[kDescriptorBytes];
    for (int k = 0; k < kDescriptorBytes; ++k)
    {
      const Tap& tap = kPattern[k];
      rows[k] = planes[tap.horizontal ? 0 : 1].ptr<uint8_t>(v + kPad + tap.dv) + kPad + tap.du;
    }
    uint8_t* dst = out->data.ptr<uint8_t>(v) + pad_px * kDescriptorBytes;
    uint16_t* texture = out->texture.ptr<uint16_t>(v);
#if defined(__SSE2__)
    const __m128i mid = _mm_set1_epi8(static_cast<char>(128));
    for (int u0 = 0; u0 < stride; u0 += 16)
    {
      __m128i taps[16];
      __m128i desc[16];
      for (int k = 0; k < kDescriptorBytes; ++k)
      {
        taps[k] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[k] + u0));
      }
      transpose16x16(taps, desc);
      const int n = std::min(16, width - u0);
      for (int j = 0; j < 16; ++j)
      {
        _mm_store_si128(reinterpret_cast<__m128i*>(dst + (u0 + j) * kDescriptorBytes), desc[j]);
      }
      for (int j = 0; j < n; ++j)
      {
        const __m128i s = _mm_sad_epu8(desc[j], mid);
        texture[u0 + j] = static_cast<uint16_t>(_mm_cvtsi128_si32(s) + _mm_extract_epi16(s, 4));
      }
    }
#else
    for (int u = 0; u < stride; ++u)
    {
      int sum = 0;
      for (int k = 0; k < kDescriptorBytes; ++k)
      {
        const uint8_t value = rows[k][u];
        dst[u * kDescriptorBytes + k] = value;
        sum += value > 128 ? value - 128 : 128 - value;
      }
      if (u < width)
      {
        texture[u] = static_cast<uint16_t>(sum);
      }
    }
#endif
  }
}

}  // namespace elas
}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
