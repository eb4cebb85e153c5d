// Eight-lane float vectors for the solver's pair loops, with GCC/Clang vector extensions.
//
// The compiler maps them to AVX registers where the target has AVX and to pairs of SSE
// registers otherwise, so the same code is fast with or without -march=native. We write the
// lanes out rather than rely on `#pragma omp simd`: GCC 12 vectorised those loops but took the
// scalar fallback at run time for the short candidate ranges (3 cells of a grid row).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstring>

#if defined(__AVX__) || defined(__SSE__)
#include <immintrin.h>
#endif

namespace sph::simd {

typedef float f8 __attribute__((vector_size(32)));
typedef int i8 __attribute__((vector_size(32)));

inline constexpr int kLanes = 8;

inline f8 splat(float x) { return f8{x, x, x, x, x, x, x, x}; }
inline f8 load(const float* p) {
    f8 v;
    std::memcpy(&v, p, sizeof v);  // unaligned load
    return v;
}
// Lanes 0..count-1 true (count may exceed 8).
inline i8 firstLanes(std::ptrdiff_t count) {
    const i8 lane = {0, 1, 2, 3, 4, 5, 6, 7};
    const int c = count > kLanes ? kLanes : static_cast<int>(count);
    return lane < i8{c, c, c, c, c, c, c, c};
}
inline f8 select(i8 mask, f8 a, f8 b) { return mask ? a : b; }
inline float sum(f8 v) {
    return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
}
inline f8 sqrt(f8 v) {
#if defined(__AVX__)
    __m256 r = _mm256_sqrt_ps(reinterpret_cast<__m256&>(v));
    return reinterpret_cast<f8&>(r);
#elif defined(__SSE__)
    __m128 lo, hi;
    std::memcpy(&lo, &v, 16);
    std::memcpy(&hi, reinterpret_cast<const char*>(&v) + 16, 16);
    lo = _mm_sqrt_ps(lo);
    hi = _mm_sqrt_ps(hi);
    f8 r;
    std::memcpy(&r, &lo, 16);
    std::memcpy(reinterpret_cast<char*>(&r) + 16, &hi, 16);
    return r;
#else
    for (int k = 0; k < kLanes; ++k) v[k] = std::sqrt(v[k]);
    return v;
#endif
}

}  // namespace sph::simd
