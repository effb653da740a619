#pragma once
/// Small batch kernels of the LMS-200 model, four floats at a time where SSE2 is there (every
/// x86-64 CPU) and one at a time elsewhere. Each gives bit for bit what its one-element
/// reference gives: they move data or use only IEEE-exact operations (+, -, *, /, sqrt) in
/// the reference's order.
#include <Eigen/Core>

namespace mineloop::sensors::detail {

/// out[3 i + 0, 1, 2] = a[i], b[i], c[i] for i < n: three columns into one, e.g. the
/// sub-rays 0, 1, 2 of consecutive beams into the ray order of the packets.
void interleave3(const float* a, const float* b, const float* c, float* out, Eigen::Index n);

/// In place, for i < n: (x, y, z)[i] = facingUnitNormal((x, y, z)[i], (dx, dy, dz)[i]).
void facingUnitNormals(float* x, float* y, float* z, const float* dx, const float* dy,
                       const float* dz, Eigen::Index n);

}  // namespace mineloop::sensors::detail
