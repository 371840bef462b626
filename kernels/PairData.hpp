// The pieces of the contact loop that the production kernel and the benchmarks' variants share:
// pointers into the arrays, the per-sphere records, the law on one touching pair, the touching
// test and its compaction.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "kernels/ContactKernel.hpp"

namespace chute {

#if defined(__AVX2__)
namespace detail {
// PeriodicBox::wrapDx's select, lane by lane: d > L/2 ? d - L : (d < -L/2 ? d + L : d).
[[gnu::always_inline]] inline __m256d nearestImage(__m256d d, __m256d len, __m256d half,
                                                   __m256d nhalf) {
  return _mm256_blendv_pd(
      _mm256_blendv_pd(d, _mm256_add_pd(d, len), _mm256_cmp_pd(d, nhalf, _CMP_LT_OQ)),
      _mm256_sub_pd(d, len), _mm256_cmp_pd(d, half, _CMP_GT_OQ));
}

// The 4 x 4 block of doubles whose rows are r[0..3], as its columns c[0..3].
[[gnu::always_inline]] inline void transpose4(const __m256d (&r)[4], __m256d (&c)[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
  const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
  c[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  c[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  c[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  c[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}
} // namespace detail
#endif

// Pointers into the particle, list and history arrays, and the law on one touching pair.
struct PairData {
  const std::uint32_t *pi, *pj, *active;
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *im;
  double *sx, *sy, *sz, *touch, *plast;
  double *ofx, *ofy, *ofz, *otx, *oty, *otz;
  PeriodicBox box;
  ContactLaw law;
  // Each sphere's record of 12 doubles (x y z ims | vx vy vz 0 | wx wy wz 0, ims its inverse mass
  // as the law counts it), refreshed by packRecords; null where the kernel has none.
  const double* rec = nullptr;

  // The law's inputs for the pair (a, b): the one place they are formed, so every kernel and
  // benchmark that feeds the law gives it the same values.
  [[gnu::always_inline]] ContactInput input(std::uint32_t a, std::uint32_t b) const {
    ContactInput in;
    in.dx = box.wrapDx(x[a] - x[b]);
    in.dy = box.wrapDy(y[a] - y[b]);
    in.dz = z[a] - z[b];
    in.vx = vx[a] - vx[b];
    in.vy = vy[a] - vy[b];
    in.vz = vz[a] - vz[b];
    in.wix = wx[a];
    in.wiy = wy[a];
    in.wiz = wz[a];
    in.wjx = wx[b];
    in.wjy = wy[b];
    in.wjz = wz[b];
    in.meff = 1.0 / (std::max(im[a], law.bedInvMass) + std::max(im[b], law.bedInvMass));
    return in;
  }

  // Touching pair m of the compact list (pair k = active[m]): its result goes to entry m, so
  // that SIMD lanes store contiguously.
  // MEM: 2 x 10 gathered doubles + 5 history doubles in, 11 doubles out per touching pair.
  // Advance = false is the setup pass, which leaves the history alone (and does not read the
  // flags it would overwrite).
  template <class Real, bool Advance> [[gnu::always_inline]] void evaluate(std::ptrdiff_t m) const {
    const std::uint32_t k = active[m];
    const ContactInput in = input(pi[k], pj[k]);
    ContactOutput o;
    ContactState next;
    contactForce<Real>(law, in, sx[k], sy[k], sz[k], o, next);
    if constexpr (Advance) {
      sx[k] = next.sx;
      sy[k] = next.sy;
      sz[k] = next.sz;
      touch[k] = next.touching;
      plast[k] = next.plastic;
    }
    ofx[m] = o.fx;
    ofy[m] = o.fy;
    ofz[m] = o.fz;
    otx[m] = o.tx;
    oty[m] = o.ty;
    otz[m] = o.tz;
  }

#if defined(__AVX2__)
  // The staging of evaluateStaged from the records, 4 pairs at a time: a member's position, its
  // velocity and its spin are one 32-byte load each, the differences are taken as vectors and
  // 4 x 4 transposes turn them into columns. The same operations as input(), so the same values.
  // Returns the pairs staged (a multiple of 4); the rest are left to the scalar loop.
  [[gnu::always_inline]] std::ptrdiff_t
  stageFromRecords(const std::uint32_t* act, std::ptrdiff_t len, double (*c)[128]) const {
    const __m256d half = _mm256_setr_pd(0.5 * box.lx, 0.5 * box.ly, HUGE_VAL, HUGE_VAL);
    const __m256d len4 = _mm256_setr_pd(box.lx, box.ly, 0.0, 0.0);
    const __m256d nhalf = _mm256_sub_pd(_mm256_setzero_pd(), half);
    const __m256d one = _mm256_set1_pd(1.0);
    // Columns 0..2 of the block of rows r go to c0..c2; column 3 is returned.
    const auto store = [](const __m256d(&r)[4], double* c0, double* c1, double* c2) {
      __m256d col[4];
      detail::transpose4(r, col);
      _mm256_store_pd(c0, col[0]);
      _mm256_store_pd(c1, col[1]);
      _mm256_store_pd(c2, col[2]);
      return col[3];
    };
    std::ptrdiff_t q = 0;
    for (; q + 4 <= len; q += 4) {
      __m256d dr[4], dv[4], wa[4], wb[4];
      for (int l = 0; l < 4; ++l) {
        const std::uint32_t k = act[q + l];
        const double *ra = rec + 12 * std::size_t{pi[k]}, *rb = rec + 12 * std::size_t{pj[k]};
        const __m256d pa = _mm256_loadu_pd(ra), pb = _mm256_loadu_pd(rb);
        // Lanes x y z of a - b, lane 3 the sum of the inverse masses.
        const __m256d diff = _mm256_blend_pd(_mm256_sub_pd(pa, pb), _mm256_add_pd(pa, pb), 8);
        // box.wrapDx / wrapDy on lanes 0 and 1 (lanes 2 and 3 never reach an infinite half).
        dr[l] = detail::nearestImage(diff, len4, half, nhalf);
        dv[l] = _mm256_sub_pd(_mm256_loadu_pd(ra + 4), _mm256_loadu_pd(rb + 4));
        wa[l] = _mm256_loadu_pd(ra + 8);
        wb[l] = _mm256_loadu_pd(rb + 8);
        c[13][q + l] = sx[k];
        c[14][q + l] = sy[k];
        c[15][q + l] = sz[k];
      }
      // input()'s meff, divided in the register: read back from the column just stored, it
      // waited on a store that could not be forwarded (9% of this function's samples, Zen 4).
      _mm256_store_pd(c[12] + q, _mm256_div_pd(one, store(dr, c[0] + q, c[1] + q, c[2] + q)));
      store(dv, c[3] + q, c[4] + q, c[5] + q);
      store(wa, c[6] + q, c[7] + q, c[8] + q);
      store(wb, c[9] + q, c[10] + q, c[11] + q);
    }
    return q;
  }
#endif

  // The law over the touching pairs [m0, m1) of the compact list, in chunks whose inputs are
  // first staged into unit-stride columns that stay in L1 (from the records where there are any,
  // 4 pairs at a time, else by scalar loads from the columns). The law's SIMD loop
  // then loads whole vectors, and the next history goes back through the indices by scalar
  // stores. evaluate()'s values in evaluate()'s order, so the same bits; with AVX-512 this keeps
  // the compiler from the hardware gathers and scatters that are slower than scalar loads on the
  // AMD EPYC measured, while the law's arithmetic runs 8 wide (docs/performance.md).
  template <class Real, bool Advance>
  [[gnu::always_inline]] void evaluateStaged(std::ptrdiff_t m0, std::ptrdiff_t m1) const {
    constexpr std::ptrdiff_t kChunk = 128;
    alignas(64) double c[18][kChunk];
    for (std::ptrdiff_t c0 = m0; c0 < m1; c0 += kChunk) {
      const std::ptrdiff_t len = std::min(kChunk, m1 - c0);
      const std::uint32_t* act = active + c0;
      std::ptrdiff_t q0 = 0;
#if defined(__AVX2__)
      if (rec)
        q0 = stageFromRecords(act, len, c);
#endif
#if defined(__clang__)
#pragma clang loop vectorize(disable)
#endif
      for (std::ptrdiff_t q = q0; q < len; ++q) {
        const std::uint32_t k = act[q];
        const ContactInput in = input(pi[k], pj[k]);
        c[0][q] = in.dx;
        c[1][q] = in.dy;
        c[2][q] = in.dz;
        c[3][q] = in.vx;
        c[4][q] = in.vy;
        c[5][q] = in.vz;
        c[6][q] = in.wix;
        c[7][q] = in.wiy;
        c[8][q] = in.wiz;
        c[9][q] = in.wjx;
        c[10][q] = in.wjy;
        c[11][q] = in.wjz;
        c[12][q] = in.meff;
        c[13][q] = sx[k];
        c[14][q] = sy[k];
        c[15][q] = sz[k];
      }
      double *ox = ofx + c0, *oy = ofy + c0, *oz = ofz + c0;
      double *tx = otx + c0, *ty = oty + c0, *tz = otz + c0;
#pragma omp simd
      for (std::ptrdiff_t q = 0; q < len; ++q) {
        const ContactInput in{c[0][q], c[1][q], c[2][q], c[3][q],  c[4][q],  c[5][q], c[6][q],
                              c[7][q], c[8][q], c[9][q], c[10][q], c[11][q], c[12][q]};
        ContactOutput o;
        ContactState next;
        contactForce<Real>(law, in, c[13][q], c[14][q], c[15][q], o, next);
        if constexpr (Advance) {
          c[13][q] = next.sx;
          c[14][q] = next.sy;
          c[15][q] = next.sz;
          c[16][q] = next.touching;
          c[17][q] = next.plastic;
        }
        ox[q] = o.fx;
        oy[q] = o.fy;
        oz[q] = o.fz;
        tx[q] = o.tx;
        ty[q] = o.ty;
        tz[q] = o.tz;
      }
      if constexpr (Advance) {
#if defined(__clang__)
#pragma clang loop vectorize(disable)
#endif
        for (std::ptrdiff_t q = 0; q < len; ++q) {
          const std::uint32_t k = act[q];
          sx[k] = c[13][q];
          sy[k] = c[14][q];
          sz[k] = c[15][q];
          touch[k] = c[16][q];
          plast[k] = c[17][q];
        }
      }
    }
  }
};

inline PairData pairData(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                         const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  return PairData{list.i.data(),
                  list.j.data(),
                  out.active.data(),
                  store.x.data(),
                  store.y.data(),
                  store.z.data(),
                  store.vx.data(),
                  store.vy.data(),
                  store.vz.data(),
                  store.wx.data(),
                  store.wy.data(),
                  store.wz.data(),
                  store.invMass.data(),
                  history.sx.data(),
                  history.sy.data(),
                  history.sz.data(),
                  history.touching.data(),
                  history.plastic.data(),
                  out.fx.data(),
                  out.fy.data(),
                  out.fz.data(),
                  out.tx.data(),
                  out.ty.data(),
                  out.tz.data(),
                  box,
                  law};
}

// The records of spheres [p0, p1) (PairData::rec) from the columns, as the staged law and the
// touching test read them: every sphere's must be written before either runs.
inline void packRecords(const PairData& d, std::ptrdiff_t p0, std::ptrdiff_t p1, double* rec) {
  for (std::ptrdiff_t p = p0; p < p1; ++p) {
    double* r = rec + 12 * p;
    r[0] = d.x[p], r[1] = d.y[p], r[2] = d.z[p], r[3] = std::max(d.im[p], d.law.bedInvMass);
    r[4] = d.vx[p], r[5] = d.vy[p], r[6] = d.vz[p], r[7] = 0.0;
    r[8] = d.wx[p], r[9] = d.wy[p], r[10] = d.wz[p], r[11] = 0.0;
  }
}

// The touching test of pairs [k0, k1). It vectorises, where a branch on it would mispredict on
// about half the pairs.
[[gnu::always_inline]] inline void markTouching(const PairData& d, std::uint32_t* flag,
                                                std::ptrdiff_t k0, std::ptrdiff_t k1) {
  const std::uint32_t *pi = d.pi, *pj = d.pj;
  const double *x = d.x, *y = d.y, *z = d.z;
  const PeriodicBox box = d.box;
#if defined(__AVX2__)
  // From the records, 4 pairs at a time: one 32-byte load a member instead of three scalar
  // ones. The same differences, image shifts, squares and sums in the same order.
  if (d.rec) {
    const __m256d lx = _mm256_set1_pd(box.lx), ly = _mm256_set1_pd(box.ly);
    const __m256d hx = _mm256_set1_pd(0.5 * box.lx), hy = _mm256_set1_pd(0.5 * box.ly);
    const __m256d nhx = _mm256_sub_pd(_mm256_setzero_pd(), hx);
    const __m256d nhy = _mm256_sub_pd(_mm256_setzero_pd(), hy);
    const __m256d reach2 = _mm256_set1_pd(kDiameter * kDiameter);
    for (; k0 + 4 <= k1; k0 += 4) {
      __m256d r[4];
      for (int l = 0; l < 4; ++l)
        r[l] = _mm256_sub_pd(_mm256_loadu_pd(d.rec + 12 * std::size_t{pi[k0 + l]}),
                             _mm256_loadu_pd(d.rec + 12 * std::size_t{pj[k0 + l]}));
      __m256d col[4];
      detail::transpose4(r, col);
      const __m256d dx = detail::nearestImage(col[0], lx, hx, nhx);
      const __m256d dy = detail::nearestImage(col[1], ly, hy, nhy);
      const __m256d dz = col[2];
      const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      const __m256i inside = _mm256_castpd_si256(_mm256_cmp_pd(r2, reach2, _CMP_LT_OQ));
      // Each lane's 64-bit all-ones or zero, narrowed to a 32-bit 1 or 0.
      const __m256i lo32 =
          _mm256_permutevar8x32_epi32(inside, _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(flag + k0),
                       _mm_srli_epi32(_mm256_castsi256_si128(lo32), 31));
    }
  }
#endif
#pragma omp simd
  for (std::ptrdiff_t k = k0; k < k1; ++k) {
    const std::uint32_t a = pi[k], b = pj[k];
    const double dx = box.wrapDx(x[a] - x[b]), dy = box.wrapDy(y[a] - y[b]), dz = z[a] - z[b];
    flag[k] = dx * dx + dy * dy + dz * dz < kDiameter * kDiameter ? 1 : 0;
  }
}

// Writes the touching pairs of [k0, k1), ascending, to out[0 ..) and returns their number; pair
// k's place is base + (its index in out), recorded in position[k] for every pair of the range
// (for one that does not touch it is a harmless in-range index). A pair that does not touch
// keeps zero history, so only a contact that has just opened (rare, so the branch predicts
// well) needs its history reset. The plain loop: the oracle of the vector one, and its tail.
[[gnu::always_inline]] inline std::uint32_t
compactTouchingPlain(const PairData& d, const std::uint32_t* flag, std::ptrdiff_t k0,
                     std::ptrdiff_t k1, std::uint32_t* out, std::uint32_t* position,
                     std::uint32_t base, std::uint32_t count = 0) {
  const bool advance = d.law.advance > 0.0;
  for (std::ptrdiff_t k = k0; k < k1; ++k) {
    out[count] = static_cast<std::uint32_t>(k);
    position[k] = base + count;
    count += flag[k];
    if (advance && flag[k] == 0 && d.touch[k] != 0.0)
      d.sx[k] = d.sy[k] = d.sz[k] = d.touch[k] = d.plast[k] = 0.0;
  }
  return count;
}

#if defined(__AVX2__)
namespace detail {
// For each 8-bit mask of touching lanes: the lanes that touch, moved to the front in order
// (a vpermd index), and each lane's count of touching lanes before it.
struct CompressTables {
  alignas(32) std::uint32_t front[256][8];
  alignas(32) std::uint32_t before[256][8];
  constexpr CompressTables() : front{}, before{} {
    for (unsigned mask = 0; mask < 256; ++mask) {
      unsigned n = 0;
      for (unsigned lane = 0; lane < 8; ++lane) {
        before[mask][lane] = n;
        if (mask >> lane & 1u)
          front[mask][n++] = lane;
      }
    }
  }
};
inline constexpr CompressTables kCompress{};
} // namespace detail
#endif

// compactTouchingPlain's result, 8 pairs at a time where AVX2 is there: the touching test's
// flags become a mask, whose table entries give the compacted indices and every pair's place.
// The same indices and places, so the same bits downstream.
[[gnu::always_inline]] inline std::uint32_t
compactTouching(const PairData& d, const std::uint32_t* flag, std::ptrdiff_t k0, std::ptrdiff_t k1,
                std::uint32_t* out, std::uint32_t* position, std::uint32_t base) {
  std::uint32_t count = 0;
  std::ptrdiff_t k = k0;
#if defined(__AVX2__)
  const bool advance = d.law.advance > 0.0;
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (; k + 8 <= k1; k += 8) {
    const __m256i f = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(flag + k));
    const auto mask =
        static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_slli_epi32(f, 31))));
    const __m256i ks = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lanes);
    const __m256i front =
        _mm256_load_si256(reinterpret_cast<const __m256i*>(detail::kCompress.front[mask]));
    const __m256i before =
        _mm256_load_si256(reinterpret_cast<const __m256i*>(detail::kCompress.before[mask]));
    // Lanes past the touching ones store garbage that the next stores overwrite; out has room
    // for k1 - k0 entries and count + 8 <= k + 8 - k0 of them are written.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + count),
                        _mm256_permutevar8x32_epi32(ks, front));
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(position + k),
        _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(base + count)), before));
    if (advance && mask != 0xffu) {
      const __m256d zero = _mm256_setzero_pd();
      const unsigned open = static_cast<unsigned>(_mm256_movemask_pd(
                                _mm256_cmp_pd(_mm256_loadu_pd(d.touch + k), zero, _CMP_NEQ_UQ))) |
                            static_cast<unsigned>(_mm256_movemask_pd(
                                _mm256_cmp_pd(_mm256_loadu_pd(d.touch + k + 4), zero, _CMP_NEQ_UQ)))
                                << 4;
      for (unsigned reset = open & ~mask & 0xffu; reset != 0; reset &= reset - 1) {
        const std::ptrdiff_t r = k + std::countr_zero(reset);
        d.sx[r] = d.sy[r] = d.sz[r] = d.touch[r] = d.plast[r] = 0.0;
      }
    }
    count += static_cast<std::uint32_t>(std::popcount(mask));
  }
#endif
  return compactTouchingPlain(d, flag, k, k1, out, position, base, count);
}

} // namespace chute
