// The encoders' channel rounding written out with lround, as encode.hpp rounded before it did without a libm
// call: the reference test_encode and exhaustive_rounding hold the encoders to.
#pragma once

#include <algorithm>
#include <cmath>

namespace test {

// round((x/2 + 1/2) * Max) with x/2 + 1/2 clamped to [0, 1], in double.
template <int Max>
int unorm_code_lround(float x) {
    const double u = std::min(std::max(double(x) * 0.5 + 0.5, 0.0), 1.0);
    return int(std::lround(u * Max));
}
// round(x * 127) half away from zero, x clamped to [-1, 1].
inline int snorm8_code_lround(float x) { return int(std::lround(double(std::min(std::max(x, -1.0f), 1.0f)) * 127.0)); }

}  // namespace test
