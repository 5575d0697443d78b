// Comparing the example's frames (CPU reference or GL read-back) in the tests.
#pragma once

#include "assets.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace test {

inline int max_channel_difference(const example::Frame& a, const example::Frame& b) {
    REQUIRE(a.rgb.size() == b.rgb.size());
    int d = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) d = std::max(d, std::abs(int(a.rgb[i]) - int(b.rgb[i])));
    return d;
}

inline double mean_channel_difference(const example::Frame& a, const example::Frame& b) {
    REQUIRE(a.rgb.size() == b.rgb.size());
    double d = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) d += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
    return d / double(a.rgb.size());
}

inline double psnr(const example::Frame& a, const example::Frame& b) {
    REQUIRE(a.rgb.size() == b.rgb.size());
    double sum = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) sum += (double(a.rgb[i]) - b.rgb[i]) * (double(a.rgb[i]) - b.rgb[i]);
    const double mse = sum / double(a.rgb.size());
    return mse == 0 ? INFINITY : 10.0 * std::log10(255.0 * 255.0 / mse);
}

// Pixels that are not the black background.
inline std::size_t lit_pixels(const example::Frame& f) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < f.rgb.size(); i += 3) n += (f.rgb[i] | f.rgb[i + 1] | f.rgb[i + 2]) != 0;
    return n;
}

}  // namespace test
