#include "sensors/simd_kernels.hpp"

#include "sensors/raycast_scene.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace mineloop::sensors::detail {

void interleave3(const float* a, const float* b, const float* c, float* out, Eigen::Index n) {
  Eigen::Index i = 0;
#if defined(__SSE2__)
  for (; i + 4 <= n; i += 4, out += 12) {
    const __m128 va = _mm_loadu_ps(a + i), vb = _mm_loadu_ps(b + i), vc = _mm_loadu_ps(c + i);
    const __m128 ab_lo = _mm_unpacklo_ps(va, vb);                                  // a0 b0 a1 b1
    const __m128 ab_hi = _mm_unpackhi_ps(va, vb);                                  // a2 b2 a3 b3
    const __m128 c0a1 = _mm_shuffle_ps(vc, ab_lo, _MM_SHUFFLE(3, 2, 0, 0));        // c0 c0 a1 b1
    const __m128 b1c1 = _mm_shuffle_ps(ab_lo, vc, _MM_SHUFFLE(1, 1, 3, 3));        // b1 b1 c1 c1
    const __m128 c2a3 = _mm_shuffle_ps(vc, ab_hi, _MM_SHUFFLE(3, 2, 3, 2));        // c2 c3 a3 b3
    _mm_storeu_ps(out, _mm_shuffle_ps(ab_lo, c0a1, _MM_SHUFFLE(2, 0, 1, 0)));      // a0 b0 c0 a1
    _mm_storeu_ps(out + 4, _mm_shuffle_ps(b1c1, ab_hi, _MM_SHUFFLE(1, 0, 2, 0)));  // b1 c1 a2 b2
    _mm_storeu_ps(out + 8, _mm_shuffle_ps(c2a3, c2a3, _MM_SHUFFLE(1, 3, 2, 0)));   // c2 a3 b3 c3
  }
#endif
  for (; i < n; ++i, out += 3) {
    out[0] = a[i];
    out[1] = b[i];
    out[2] = c[i];
  }
}

void facingUnitNormals(float* x, float* y, float* z, const float* dx, const float* dy,
                       const float* dz, Eigen::Index n) {
  Eigen::Index i = 0;
#if defined(__SSE2__)
  // facingUnitNormal, four at a time: Eigen's normalize() (squaredNorm summed as
  // x^2 + (y^2 + z^2), then each coordinate divided by the exact sqrt, skipped unless the
  // squared norm is > 0), then the sign bits flipped where dot(n, d) > 0 (also x + (y + z)).
  const __m128 zero = _mm_setzero_ps(), sign = _mm_set1_ps(-0.0f);
  for (; i + 4 <= n; i += 4) {
    __m128 vx = _mm_loadu_ps(x + i), vy = _mm_loadu_ps(y + i), vz = _mm_loadu_ps(z + i);
    const __m128 sq =
        _mm_add_ps(_mm_mul_ps(vx, vx), _mm_add_ps(_mm_mul_ps(vy, vy), _mm_mul_ps(vz, vz)));
    const __m128 scale = _mm_cmpgt_ps(sq, zero);
    // Lanes with sq <= 0 (or NaN) divide by 1 instead: they keep their value, as in Eigen.
    const __m128 root =
        _mm_or_ps(_mm_and_ps(scale, _mm_sqrt_ps(sq)), _mm_andnot_ps(scale, _mm_set1_ps(1.0f)));
    vx = _mm_div_ps(vx, root);
    vy = _mm_div_ps(vy, root);
    vz = _mm_div_ps(vz, root);
    const __m128 dot = _mm_add_ps(
        _mm_mul_ps(vx, _mm_loadu_ps(dx + i)),
        _mm_add_ps(_mm_mul_ps(vy, _mm_loadu_ps(dy + i)), _mm_mul_ps(vz, _mm_loadu_ps(dz + i))));
    const __m128 flip = _mm_and_ps(_mm_cmpgt_ps(dot, zero), sign);
    _mm_storeu_ps(x + i, _mm_xor_ps(vx, flip));
    _mm_storeu_ps(y + i, _mm_xor_ps(vy, flip));
    _mm_storeu_ps(z + i, _mm_xor_ps(vz, flip));
  }
#endif
  for (; i < n; ++i) {
    const Eigen::Vector3f v = facingUnitNormal({x[i], y[i], z[i]}, {dx[i], dy[i], dz[i]});
    x[i] = v.x();
    y[i] = v.y();
    z[i] = v.z();
  }
}

}  // namespace mineloop::sensors::detail
