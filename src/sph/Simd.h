// Float vectors for the solver's pair loops, with GCC/Clang vector extensions: 8 lanes where
// the target has AVX, 4 (SSE, NEON) otherwise -- a 32-byte vector without AVX is split into
// scalar code by the compiler and runs several times slower than plain SSE.
//
// We write the lanes out rather than rely on `#pragma omp simd`: GCC 12 vectorised those loops
// but took the scalar fallback at run time for the short candidate ranges (3 cells of a row).
// Rejected: replacing sqrt and the division by an rsqrt estimate plus a Newton step measured
// 8 % slower on the dam break (AMD EPYC): the square root and division are not what limits it.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__SSE__)
#include <immintrin.h>
#endif

namespace sph::simd {

#if defined(__AVX__)
inline constexpr int kLanes = 8;  // 16-lane AVX-512 measured no faster: the ranges are short
#else
inline constexpr int kLanes = 4;
#endif

typedef float vf __attribute__((vector_size(4 * kLanes)));
typedef int vi __attribute__((vector_size(4 * kLanes)));

inline vf splat(float x) { return vf{} + x; }
inline vf load(const float* p) {
    vf v;
    std::memcpy(&v, p, sizeof v);  // unaligned load
    return v;
}
// Lanes 0..count-1 true (count may exceed the lane count).
inline vi firstLanes(std::ptrdiff_t count) {
    vi lane;
    for (int k = 0; k < kLanes; ++k) lane[k] = k;
    const int c = count > kLanes ? kLanes : static_cast<int>(count);
    return lane < (vi{} + c);
}
inline vf select(vi mask, vf a, vf b) { return mask ? a : b; }
// Loads p[index[0]], ..., p[index[kLanes - 1]]: the lanes of a neighbour list.
inline vf gather(const float* p, const std::uint32_t* index) {
#if defined(__AVX2__)
    __m256i idx;
    std::memcpy(&idx, index, sizeof idx);
    __m256 r = _mm256_i32gather_ps(p, idx, 4);
    return reinterpret_cast<vf&>(r);
#else
    vf v;
    for (int k = 0; k < kLanes; ++k) v[k] = p[index[k]];
    return v;
#endif
}
// 16-bit fixed point for data kept per pair: lanes p[0..kLanes-1] as floats (v / 32767 of a
// scale the caller applies).
inline vf loadFixed16(const std::int16_t* p) {
#if defined(__AVX2__)
    const __m256 r = _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
    return reinterpret_cast<const vf&>(r);
#elif defined(__SSE4_1__) && !defined(__AVX__)
    const __m128 r = _mm_cvtepi32_ps(_mm_cvtepi16_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
    return reinterpret_cast<const vf&>(r);
#else
    vf v;
    for (int k = 0; k < kLanes; ++k) v[k] = static_cast<float>(p[k]);
    return v;
#endif
}
// Bit k set where lane k of the mask is.
inline unsigned bits(vi mask) {
#if defined(__AVX__)
    return static_cast<unsigned>(_mm256_movemask_ps(reinterpret_cast<__m256&>(mask)));
#elif defined(__SSE__)
    return static_cast<unsigned>(_mm_movemask_ps(reinterpret_cast<__m128&>(mask)));
#else
    unsigned b = 0;
    for (int k = 0; k < kLanes; ++k)
        if (mask[k]) b |= 1u << k;
    return b;
#endif
}
// Writes the lanes of index selected by mask (bit k: lane k) to out[0..popcount-1], in lane
// order, and returns their number. All kLanes entries of out are written: the ones past the
// count hold don't-care values.
inline unsigned leftPack(vi index, unsigned mask, std::uint32_t* out) {
#if defined(__AVX2__)
    // Per 8-bit mask, the selected lanes' numbers packed to the front, as 8 bytes.
    static constexpr auto table = [] {
        struct T { std::uint64_t lanes[256]; } t{};
        for (unsigned m = 0; m < 256; ++m) {
            std::uint64_t v = 0;
            unsigned o = 0;
            for (unsigned k = 0; k < 8; ++k)
                if (m & (1u << k)) v |= static_cast<std::uint64_t>(k) << (8 * o++);
            t.lanes[m] = v;
        }
        return t;
    }();
    const __m256i perm = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(table.lanes[mask])));
    const __m256i packed = _mm256_permutevar8x32_epi32(reinterpret_cast<const __m256i&>(index), perm);
    std::memcpy(out, &packed, sizeof packed);
#else
    unsigned o = 0;
    for (int k = 0; k < kLanes; ++k) out[k] = static_cast<std::uint32_t>(index[k]);
    for (unsigned m = mask; m; m &= m - 1) out[o++] = static_cast<std::uint32_t>(index[__builtin_ctz(m)]);
#endif
    return static_cast<unsigned>(__builtin_popcount(mask));
}
// True if any lane of the mask is set.
inline bool any(vi mask) {
#if defined(__AVX__)
    return _mm256_movemask_ps(reinterpret_cast<__m256&>(mask)) != 0;
#elif defined(__SSE__)
    return _mm_movemask_ps(reinterpret_cast<__m128&>(mask)) != 0;
#else
    for (int k = 0; k < kLanes; ++k)
        if (mask[k]) return true;
    return false;
#endif
}
inline float sum(vf v) {
    float s = 0.0f;
    for (int k = 0; k < kLanes; ++k) s += v[k];
    return s;
}
inline vf sqrt(vf v) {
#if defined(__AVX__)
    __m256 r = _mm256_sqrt_ps(reinterpret_cast<__m256&>(v));
    return reinterpret_cast<vf&>(r);
#elif defined(__SSE__)
    __m128 r = _mm_sqrt_ps(reinterpret_cast<__m128&>(v));
    return reinterpret_cast<vf&>(r);
#else
    for (int k = 0; k < kLanes; ++k) v[k] = std::sqrt(v[k]);
    return v;
#endif
}

}  // namespace sph::simd
