// Sec. 3.2 of Geiger et al. (ACCV 2010): per-pixel MAP disparity under the piecewise-planar
// prior. Minus the log-posterior of the generative model, divided by beta so that the energy is in
// descriptor units:
//   E(d) = |f_ref - f_partner(d)|_1 + P(d - mu),
//   P(x) = (log(gamma + 1) - log(gamma + exp(-x^2 / (2 sigma^2)))) / beta   (zero on the plane).
// Only d in [mu - sradius, mu + sradius] and the grid cell's candidates are evaluated: the
// posterior is negligible elsewhere, which is what makes the method fast.
//
// With AVX-512 (AVX2) the search runs on 16 (8) consecutive pixels at once: for one disparity
// their partners are consecutive descriptors, i.e. four psadbw. The pixels of a chunk share
// the candidates of the grid cells they lie in and the union of their plane windows; each
// pixel only accepts a window disparity within its own sradius, as in the per-pixel search
// (the scalar path without AVX2).
#include "elas_internal.h"

#include <algorithm>
#include <climits>
#include <cmath>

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
// Energies are integers in 1/kScale descriptor units: the prior's steps are a few units.
constexpr int kScale = 8;
// Energies are packed with their disparity, (energy << kDispBits) | d, so that the arg-min is
// a branch-free min: which candidate wins is unpredictable. validate() bounds disp_max_px.
constexpr int kDispBits = 15;
constexpr uint32_t kDispMask = (1u << kDispBits) - 1;
constexpr uint32_t kNoCandidate = UINT32_MAX;
// The Gaussian part of the prior vanishes beyond this distance (validate() bounds sigma_px).
constexpr int kPenaltyTable = 16;

std::vector<int> priorPenalty(const ElasConfig& config)
{
  const int range = config.disp_max_px - config.disp_min_px + 1;
  std::vector<int> penalty(std::max(range, kPenaltyTable) + 1);
  const double zero = std::log(config.gamma + 1.0);
  for (size_t k = 0; k < penalty.size(); ++k)
  {
    const double gauss = std::exp(-0.5 * k * k / (config.sigma_px * config.sigma_px));
    // Capped so that a packed energy always fits in 32 bits.
    penalty[k] = static_cast<int>(std::min<double>(
        60000.0, std::lround(kScale * (zero - std::log(config.gamma + gauss)) / config.beta)));
  }
  return penalty;
}

// Sorted grid candidates of one chunk of pixels.
struct CandidateSpan
{
  const int16_t* begin = nullptr;
  const int16_t* end = nullptr;
};

struct RowContext
{
  const DescriptorImage* reference;
  const DescriptorImage* partner;
  const CandidateGrid* grid;
  const ElasConfig* config;
  const int* penalty;
  const float* mu;
  const uint16_t* texture;
  const int* cell_offsets;
  int v;
  int min_texture;
  const CandidateSpan* chunk_spans;  // the vector paths' grid candidates per chunk of the row
};

template <bool kReferenceIsLeft>
int maxDisparityAt(const RowContext& c, int u)
{
  return std::min(c.config->disp_max_px, kReferenceIsLeft ? u : c.reference->width - 1 - u);
}

template <bool kReferenceIsLeft>
inline int energyAt(const RowContext& c, const uint8_t* ref, const uint8_t* part, int d, int mu_i)
{
  constexpr int kStep = kReferenceIsLeft ? -kDescriptorBytes : kDescriptorBytes;
  return kScale * descriptorDistance(ref, part + kStep * d) + c.penalty[std::abs(d - mu_i)];
}

// Packed best candidate of pixel u, or kNoCandidate.
template <bool kReferenceIsLeft>
uint32_t bestOfPixel(const RowContext& c, int u)
{
  const float mu = c.mu[u];
  const int d_min = c.config->disp_min_px;
  const int d_max = maxDisparityAt<kReferenceIsLeft>(c, u);
  if (!isValidDisparity(mu) || c.texture[u] < c.min_texture || d_max < d_min)
  {
    return kNoCandidate;
  }
  const uint8_t* ref = c.reference->at(u, c.v);
  const uint8_t* part = c.partner->at(u, c.v);
  const int mu_i = static_cast<int>(mu + 0.5f);
  uint32_t best = kNoCandidate;
  for (int d = std::max(d_min, mu_i - c.config->sradius_px);
       d <= std::min(d_max, mu_i + c.config->sradius_px); ++d)
  {
    const uint32_t energy = energyAt<kReferenceIsLeft>(c, ref, part, d, mu_i);
    best = std::min(best, (energy << kDispBits) | static_cast<uint32_t>(d));
  }
  // Candidates repeating the window's are evaluated twice: cheaper than a branch each.
  const int cell = u / c.grid->cell_px;
  const int16_t* cand = c.grid->disparities.data() + c.cell_offsets[cell];
  const int16_t* cand_end = c.grid->disparities.data() + c.cell_offsets[cell + 1];
  for (; cand != cand_end && *cand <= d_max; ++cand)
  {
    const uint32_t energy = energyAt<kReferenceIsLeft>(c, ref, part, *cand, mu_i);
    best = std::min(best, (energy << kDispBits) | static_cast<uint32_t>(*cand));
  }
  return best;
}

// Equiangular fit of the energy around its minimum (an L1 cost is a V there).
inline float subpixel(const ElasConfig& config, int d, int energy, int e_minus, int e_plus)
{
  const int slope = std::max(e_minus, e_plus) - energy;
  if (!config.subpixel || slope <= 0)
  {
    return static_cast<float>(d);
  }
  return static_cast<float>(d) +
         0.5f * static_cast<float>(e_minus - e_plus) / static_cast<float>(slope);
}

// The disparity of pixel u from its packed best candidate, the energies at d +- 1 computed.
template <bool kReferenceIsLeft>
float finish(const RowContext& c, int u, uint32_t best)
{
  if (best == kNoCandidate)
  {
    return kInvalidDisparity;
  }
  const int d = static_cast<int>(best & kDispMask);
  if (!c.config->subpixel || d <= c.config->disp_min_px ||
      d >= maxDisparityAt<kReferenceIsLeft>(c, u))
  {
    return static_cast<float>(d);
  }
  const uint8_t* ref = c.reference->at(u, c.v);
  const uint8_t* part = c.partner->at(u, c.v);
  const int mu_i = static_cast<int>(c.mu[u] + 0.5f);
  return subpixel(*c.config, d, static_cast<int>(best >> kDispBits),
                  energyAt<kReferenceIsLeft>(c, ref, part, d - 1, mu_i),
                  energyAt<kReferenceIsLeft>(c, ref, part, d + 1, mu_i));
}

// Window energies of every lane, for the sub-pixel fit without new descriptor distances.
struct WindowEnergies
{
  static constexpr int kMaxWindow = 64;
  int lo = 0;
  int hi = -1;  // empty: not stored (window wider than kMaxWindow)
  alignas(64) int energy[kMaxWindow][16];
};

#if defined(__AVX512BW__) || defined(__AVX2__)
// The grid candidates of each chunk of `chunk` pixels along a row of grid cells: its cell's,
// or the union of its first and last cells' when it straddles two (neighbouring cells share
// most of theirs). The same for every pixel row of the cell row, so built once per cell row.
void buildChunkCandidates(const CandidateGrid& grid, int cell_row, int width, int chunk,
                          std::vector<int16_t>* merged, std::vector<CandidateSpan>* spans)
{
  const int* offsets = &grid.offsets[cell_row * grid.cols];
  const int16_t* data = grid.disparities.data();
  const int chunks = (width + chunk - 1) / chunk;
  auto cells_of = [&](int k, int* first, int* last)
  {
    const int u0 = k * chunk;
    *first = u0 / grid.cell_px;
    *last = (std::min(width, u0 + chunk) - 1) / grid.cell_px;
  };
  // The merged lists' storage is sized first: it must not move once pointed into.
  size_t total = 0;
  for (int k = 0; k < chunks; ++k)
  {
    int first, last;
    cells_of(k, &first, &last);
    if (first != last)
    {
      total += (offsets[first + 1] - offsets[first]) + (offsets[last + 1] - offsets[last]);
    }
  }
  merged->resize(total);
  spans->resize(chunks);
  int16_t* out = merged->data();
  for (int k = 0; k < chunks; ++k)
  {
    int first, last;
    cells_of(k, &first, &last);
    CandidateSpan& span = (*spans)[k];
    span.begin = data + offsets[first];
    span.end = data + offsets[first + 1];
    if (first != last)
    {
      int16_t* end =
          std::set_union(span.begin, span.end, data + offsets[last], data + offsets[last + 1], out);
      span.begin = out;
      span.end = end;
      out = end;
    }
  }
}

#endif

// The candidate loop shared by the vector kernels, for a chunk whose windows span [lo, hi] and
// whose grid candidates are `span`: every window disparity (accepted by a lane within its
// sradius only, unless the grid also proposes it), then the other grid candidates.
// evaluate(d, window_only, energy_out or nullptr).
template <typename Evaluate>
void searchChunk(const RowContext& c, const CandidateSpan& span, int lo, int hi,
                 WindowEnergies* window, Evaluate&& evaluate)
{
  const bool store_window = window && hi - lo + 1 <= WindowEnergies::kMaxWindow;
  if (window)
  {
    window->lo = lo;
    window->hi = store_window ? hi : lo - 1;
  }
  const int16_t* candidates = span.begin;
  const int16_t* candidates_end = span.end;
  const int16_t* on_grid = std::lower_bound(candidates, candidates_end, static_cast<int16_t>(lo));
  for (int d = lo; d <= hi; ++d)
  {
    while (on_grid != candidates_end && *on_grid < d)
    {
      ++on_grid;
    }
    const bool grid_candidate = on_grid != candidates_end && *on_grid == d;
    evaluate(d, !grid_candidate, store_window ? window->energy[d - lo] : nullptr);
  }
  for (const int16_t* cand = candidates; cand != candidates_end && *cand <= c.config->disp_max_px;
       ++cand)
  {
    if (*cand < lo || *cand > hi)
    {
      evaluate(*cand, false, nullptr);
    }
  }
}

static_assert(kScale == 8, "the vector kernels scale by a shift of 3");

#if defined(__AVX512BW__)
constexpr int kChunk = 16;

// Packed best candidates of pixels u0 .. u0 + 15 (those past the width get kNoCandidate).
// Lanes hold the pixels in the order the psadbw reduction produces: lane l is pixel
// 4 (l % 4) + l / 4 (a 4x4 transpose, its own inverse).
template <bool kReferenceIsLeft>
void bestOfChunk(const RowContext& c, int u0, uint32_t* best_out, WindowEnergies* window)
{
  const ElasConfig& config = *c.config;
  const int width = c.reference->width;
  const int n = std::min(16, width - u0);
  const __m512i order = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);

  float mu_buf[16];
  int texture_buf[16];
  for (int j = 0; j < 16; ++j)
  {
    mu_buf[j] = j < n ? c.mu[u0 + j] : kInvalidDisparity;
    texture_buf[j] = j < n ? c.texture[u0 + j] : 0;
  }
  const __m512 mu = _mm512_permutexvar_ps(order, _mm512_loadu_ps(mu_buf));
  const __m512i texture = _mm512_permutexvar_epi32(order, _mm512_loadu_si512(texture_buf));
  const __m512i u = _mm512_add_epi32(_mm512_set1_epi32(u0), order);
  const __m512i d_max =
      _mm512_min_epi32(_mm512_set1_epi32(config.disp_max_px),
                       kReferenceIsLeft ? u : _mm512_sub_epi32(_mm512_set1_epi32(width - 1), u));
  const __mmask16 valid = _mm512_cmp_ps_mask(mu, _mm512_setzero_ps(), _CMP_GE_OQ) &
                          _mm512_cmpge_epi32_mask(texture, _mm512_set1_epi32(c.min_texture)) &
                          _mm512_cmpge_epi32_mask(d_max, _mm512_set1_epi32(config.disp_min_px));
  window->hi = window->lo - 1;
  if (valid == 0)
  {
    std::fill(best_out, best_out + 16, kNoCandidate);
    return;
  }
  const __m512i mu_i = _mm512_cvttps_epi32(_mm512_add_ps(mu, _mm512_set1_ps(0.5f)));
  const int lo =
      std::max(config.disp_min_px, _mm512_mask_reduce_min_epi32(valid, mu_i) - config.sradius_px);
  const int hi =
      std::min(config.disp_max_px, _mm512_mask_reduce_max_epi32(valid, mu_i) + config.sradius_px);

  const uint8_t* ref = c.reference->at(u0, c.v);
  const uint8_t* part = c.partner->at(u0, c.v);
  __m512i r[4];
  for (int k = 0; k < 4; ++k)
  {
    r[k] = _mm512_loadu_si512(ref + 64 * k);
  }
  const __m512i penalty = _mm512_loadu_si512(c.penalty);
  const __m512i radius = _mm512_set1_epi32(config.sradius_px);
  __m512i best = _mm512_set1_epi32(-1);
  searchChunk(c, c.chunk_spans[u0 / kChunk], lo, hi, window,
              [&](int d, bool window_only, int* energy_out)
              {
                const uint8_t* p =
                    kReferenceIsLeft ? part - d * kDescriptorBytes : part + d * kDescriptorBytes;
                const __m512i s0 = _mm512_sad_epu8(r[0], _mm512_loadu_si512(p));
                const __m512i s1 = _mm512_sad_epu8(r[1], _mm512_loadu_si512(p + 64));
                const __m512i s2 = _mm512_sad_epu8(r[2], _mm512_loadu_si512(p + 128));
                const __m512i s3 = _mm512_sad_epu8(r[3], _mm512_loadu_si512(p + 192));
                // Each 128-bit lane of s_k holds the two half sums of pixel 4k + lane: interleave
                // and add.
                const __m512i b01 = _mm512_or_si512(s0, _mm512_bslli_epi128(s1, 4));
                const __m512i b23 = _mm512_or_si512(s2, _mm512_bslli_epi128(s3, 4));
                const __m512i sad = _mm512_add_epi32(_mm512_unpacklo_epi64(b01, b23),
                                                     _mm512_unpackhi_epi64(b01, b23));
                const __m512i dv = _mm512_set1_epi32(d);
                const __m512i dist = _mm512_abs_epi32(_mm512_sub_epi32(dv, mu_i));
                const __m512i pen = _mm512_permutexvar_epi32(
                    _mm512_min_epu32(dist, _mm512_set1_epi32(kPenaltyTable - 1)), penalty);
                const __m512i energy = _mm512_add_epi32(_mm512_slli_epi32(sad, 3), pen);
                const __m512i packed = _mm512_or_si512(_mm512_slli_epi32(energy, kDispBits), dv);
                __mmask16 allowed = valid & _mm512_cmple_epi32_mask(dv, d_max);
                if (window_only)
                {
                  allowed &= _mm512_cmple_epi32_mask(dist, radius);
                }
                best = _mm512_mask_min_epu32(best, allowed, best, packed);
                if (energy_out)
                {
                  _mm512_store_si512(energy_out, _mm512_permutexvar_epi32(order, energy));
                }
              });
  _mm512_storeu_si512(best_out, _mm512_permutexvar_epi32(order, best));
}

#elif defined(__AVX2__)
constexpr int kChunk = 8;

inline int horizontalMin(__m256i x)
{
  __m128i m = _mm_min_epi32(_mm256_castsi256_si128(x), _mm256_extracti128_si256(x, 1));
  m = _mm_min_epi32(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_min_epi32(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtsi128_si32(m);
}

inline int horizontalMax(__m256i x)
{
  __m128i m = _mm_max_epi32(_mm256_castsi256_si128(x), _mm256_extracti128_si256(x, 1));
  m = _mm_max_epi32(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_max_epi32(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtsi128_si32(m);
}

// The same on 8 pixels (AVX2 has no mask registers: lanes are masked by all-ones words), and
// the disparities of pixels u0 .. u0 + 7 (those before the width) written to out. Lane l is
// pixel 2 (l % 4) + l / 4. The energies at d - 1 and d + 1 of each lane's best d are tracked
// in registers while the window's consecutive disparities are searched, so that the sub-pixel
// fit is one vector step; a lane whose best lies at the window's end or outside it gets them
// computed (finish), with the same values.
template <bool kReferenceIsLeft>
void matchChunk(const RowContext& c, int u0, float* out)
{
  const ElasConfig& config = *c.config;
  const int width = c.reference->width;
  const int n = std::min(8, width - u0);
  const __m256i order = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);    // lane -> pixel
  const __m256i restore = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);  // pixel -> lane

  __m256 mu_pixels;
  __m256i texture_pixels;
  if (n == 8)
  {
    mu_pixels = _mm256_loadu_ps(c.mu + u0);
    texture_pixels =
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(c.texture + u0)));
  }
  else
  {
    float mu_buf[8];
    int texture_buf[8];
    for (int j = 0; j < 8; ++j)
    {
      mu_buf[j] = j < n ? c.mu[u0 + j] : kInvalidDisparity;
      texture_buf[j] = j < n ? c.texture[u0 + j] : 0;
    }
    mu_pixels = _mm256_loadu_ps(mu_buf);
    texture_pixels = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(texture_buf));
  }
  const __m256 mu = _mm256_permutevar8x32_ps(mu_pixels, order);
  const __m256i texture = _mm256_permutevar8x32_epi32(texture_pixels, order);
  const __m256i u = _mm256_add_epi32(_mm256_set1_epi32(u0), order);
  const __m256i d_max =
      _mm256_min_epi32(_mm256_set1_epi32(config.disp_max_px),
                       kReferenceIsLeft ? u : _mm256_sub_epi32(_mm256_set1_epi32(width - 1), u));
  const __m256i valid = _mm256_and_si256(
      _mm256_castps_si256(_mm256_cmp_ps(mu, _mm256_setzero_ps(), _CMP_GE_OQ)),
      _mm256_and_si256(_mm256_cmpgt_epi32(texture, _mm256_set1_epi32(c.min_texture - 1)),
                       _mm256_cmpgt_epi32(d_max, _mm256_set1_epi32(config.disp_min_px - 1))));
  const __m256i mu_i = _mm256_cvttps_epi32(_mm256_add_ps(mu, _mm256_set1_ps(0.5f)));
  const int mu_lo = horizontalMin(_mm256_blendv_epi8(_mm256_set1_epi32(INT_MAX), mu_i, valid));
  const int mu_hi = horizontalMax(_mm256_blendv_epi8(_mm256_set1_epi32(INT_MIN), mu_i, valid));
  if (mu_lo > mu_hi)
  {
    std::fill(out, out + n, kInvalidDisparity);
    return;
  }
  const int lo = std::max(config.disp_min_px, mu_lo - config.sradius_px);
  const int hi = std::min(config.disp_max_px, mu_hi + config.sradius_px);

  const uint8_t* ref = c.reference->at(u0, c.v);
  const uint8_t* part = c.partner->at(u0, c.v);
  __m256i r[4];
  for (int k = 0; k < 4; ++k)
  {
    r[k] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ref + 32 * k));
  }
  const __m256i penalty_lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c.penalty));
  const __m256i penalty_hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c.penalty + 8));
  const __m256i radius = _mm256_set1_epi32(config.sradius_px);
  const __m256i all = _mm256_set1_epi32(-1);
  const __m256i none = _mm256_setzero_si256();
  __m256i best = all;
  // Per lane: the energies at d - 1 and d + 1 of its best d, whether both are known, whether
  // the best was found at the previous window disparity (e_plus is the next one's energy),
  // and the energies of the previous window disparity.
  __m256i e_minus = none;
  __m256i e_plus = none;
  __m256i known = none;
  __m256i pending = none;
  __m256i previous = none;
  searchChunk(c, c.chunk_spans[u0 / kChunk], lo, hi, nullptr,
              [&](int d, bool window_only, int*)
              {
                const uint8_t* p =
                    kReferenceIsLeft ? part - d * kDescriptorBytes : part + d * kDescriptorBytes;
                auto sad_of = [&](int k) {
                  return _mm256_sad_epu8(
                      r[k], _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32 * k)));
                };
                // Each 128-bit lane of s_k holds the two half sums of pixel 2k + lane.
                const __m256i b01 = _mm256_or_si256(sad_of(0), _mm256_bslli_epi128(sad_of(1), 4));
                const __m256i b23 = _mm256_or_si256(sad_of(2), _mm256_bslli_epi128(sad_of(3), 4));
                const __m256i sad = _mm256_add_epi32(_mm256_unpacklo_epi64(b01, b23),
                                                     _mm256_unpackhi_epi64(b01, b23));
                const __m256i dv = _mm256_set1_epi32(d);
                const __m256i dist = _mm256_min_epu32(_mm256_abs_epi32(_mm256_sub_epi32(dv, mu_i)),
                                                      _mm256_set1_epi32(kPenaltyTable - 1));
                // A 16-entry table from two 8-entry permutes.
                const __m256i pen =
                    _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(penalty_lo, dist),
                                       _mm256_permutevar8x32_epi32(penalty_hi, dist),
                                       _mm256_cmpgt_epi32(dist, _mm256_set1_epi32(7)));
                const __m256i energy = _mm256_add_epi32(_mm256_slli_epi32(sad, 3), pen);
                const __m256i packed = _mm256_or_si256(_mm256_slli_epi32(energy, kDispBits), dv);
                __m256i allowed = _mm256_andnot_si256(_mm256_cmpgt_epi32(dv, d_max), valid);
                if (window_only)
                {
                  allowed = _mm256_andnot_si256(_mm256_cmpgt_epi32(dist, radius), allowed);
                }
                // A lane that may not take d sees an all-ones (never smaller) candidate; packed
                // candidates differ in their disparity bits, so equal means not improved.
                const __m256i updated =
                    _mm256_min_epu32(best, _mm256_or_si256(packed, _mm256_xor_si256(allowed, all)));
                const __m256i improved = _mm256_xor_si256(_mm256_cmpeq_epi32(updated, best), all);
                best = updated;
                if (d >= lo && d <= hi)
                {
                  // The window comes first, d ascending: the previous call was d - 1.
                  e_plus = _mm256_blendv_epi8(e_plus, energy, pending);
                  known = _mm256_or_si256(_mm256_andnot_si256(improved, known), pending);
                  e_minus = _mm256_blendv_epi8(e_minus, previous, improved);
                  pending = d > lo ? improved : none;
                  previous = energy;
                }
                known = _mm256_andnot_si256(improved, known);
              });

  const __m256i d_best = _mm256_and_si256(best, _mm256_set1_epi32(kDispMask));
  const __m256i e_best = _mm256_srli_epi32(best, kDispBits);
  const __m256i found = _mm256_xor_si256(_mm256_cmpeq_epi32(best, all), all);
  // The fit also needs d + 1 within the lane's own range.
  known =
      _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_add_epi32(d_best, _mm256_set1_epi32(1)), d_max),
                          _mm256_and_si256(known, found));
  // subpixel(): d + 0.5 (e_minus - e_plus) / slope where slope = max(e_minus, e_plus) - e > 0,
  // the same operations in the same order as its scalar form.
  const __m256i slope = _mm256_sub_epi32(_mm256_max_epi32(e_minus, e_plus), e_best);
  const __m256 d_float = _mm256_cvtepi32_ps(d_best);
  const __m256 fitted = _mm256_add_ps(
      d_float, _mm256_div_ps(_mm256_mul_ps(_mm256_set1_ps(0.5f),
                                           _mm256_cvtepi32_ps(_mm256_sub_epi32(e_minus, e_plus))),
                             _mm256_cvtepi32_ps(slope)));
  const __m256i fit = config.subpixel ? _mm256_cmpgt_epi32(slope, none) : none;
  const __m256 value = _mm256_blendv_ps(d_float, fitted, _mm256_castsi256_ps(fit));
  alignas(32) float value_pixels[8];
  alignas(32) int known_pixels[8];
  alignas(32) uint32_t best_pixels[8];
  _mm256_store_ps(value_pixels, _mm256_permutevar8x32_ps(value, restore));
  _mm256_store_si256(reinterpret_cast<__m256i*>(known_pixels),
                     _mm256_permutevar8x32_epi32(known, restore));
  _mm256_store_si256(reinterpret_cast<__m256i*>(best_pixels),
                     _mm256_permutevar8x32_epi32(best, restore));
  for (int j = 0; j < n; ++j)
  {
    out[j] =
        known_pixels[j] ? value_pixels[j] : finish<kReferenceIsLeft>(c, u0 + j, best_pixels[j]);
  }
}
#endif

template <bool kReferenceIsLeft>
void matchDenseImpl(const DescriptorImage& reference, const DescriptorImage& partner,
                    const cv::Mat& prior, const CandidateGrid& grid, const ElasConfig& config,
                    const std::vector<int>& penalty, int v_begin, int v_end, cv::Mat* disparity)
{
  const int width = reference.width;
#if defined(__AVX512BW__)
  std::vector<uint32_t> best(reference.stride);
#endif
#if defined(__AVX512BW__) || defined(__AVX2__)
  std::vector<int16_t> merged;
  std::vector<CandidateSpan> spans;
  int cell_row = -1;
#endif

  for (int v = v_begin; v < v_end; ++v)
  {
#if defined(__AVX512BW__) || defined(__AVX2__)
    if (v / grid.cell_px != cell_row)
    {
      cell_row = v / grid.cell_px;
      buildChunkCandidates(grid, cell_row, width, kChunk, &merged, &spans);
    }
#endif
    const RowContext c
    {
      &reference, &partner, &grid, &config, penalty.data(), prior.ptr<float>(v),
          reference.texture.ptr<uint16_t>(v), &grid.offsets[(v / grid.cell_px) * grid.cols], v,
          config.match_texture *kDescriptorBytes,
#if defined(__AVX512BW__) || defined(__AVX2__)
          spans.data()
    };
#else
          nullptr
    };
#endif
    float* out = disparity->ptr<float>(v);
#if defined(__AVX512BW__)
    WindowEnergies window;
    for (int u0 = 0; u0 < width; u0 += kChunk)
    {
      bestOfChunk<kReferenceIsLeft>(c, u0, &best[u0], &window);
      for (int u = u0; u < std::min(width, u0 + kChunk); ++u)
      {
        const int d = static_cast<int>(best[u] & kDispMask);
        if (best[u] != kNoCandidate && d - 1 >= window.lo && d + 1 <= window.hi &&
            d + 1 <= maxDisparityAt<kReferenceIsLeft>(c, u))
        {
          out[u] = subpixel(config, d, static_cast<int>(best[u] >> kDispBits),
                            window.energy[d - 1 - window.lo][u - u0],
                            window.energy[d + 1 - window.lo][u - u0]);
        }
        else
        {
          out[u] = finish<kReferenceIsLeft>(c, u, best[u]);
        }
      }
    }
#elif defined(__AVX2__)
    for (int u0 = 0; u0 < width; u0 += kChunk)
    {
      matchChunk<kReferenceIsLeft>(c, u0, out + u0);
    }
#else
      for (int u = 0; u < width; ++u)
      {
        out[u] = finish<kReferenceIsLeft>(c, u, bestOfPixel<kReferenceIsLeft>(c, u));
      }
#endif
  }
}

}  // namespace

void matchDense(const DescriptorImage& reference, const DescriptorImage& partner,
                bool reference_is_left, const cv::Mat& prior, const CandidateGrid& grid,
                const ElasConfig& config, int threads, cv::Mat* disparity)
{
  const int height = reference.height;
  disparity->create(height, reference.width, CV_32F);
  const std::vector<int> penalty = priorPenalty(config);
  const int bands = std::max(1, std::min(threads, height));
  parallelTasks(threads, bands,
                [&](int band)
                {
                  const int v_begin = height * band / bands;
                  const int v_end = height * (band + 1) / bands;
                  if (reference_is_left)
                  {
                    matchDenseImpl<true>(reference, partner, prior, grid, config, penalty, v_begin,
                                         v_end, disparity);
                  }
                  else
                  {
                    matchDenseImpl<false>(reference, partner, prior, grid, config, penalty, v_begin,
                                          v_end, disparity);
                  }
                });
}

}  // namespace elas
}  // namespace SURFACE_TELEOP_ELAS_BUILD
}  // namespace vision
}  // namespace surface_teleop
