// Plain row-major 2-D images. Pixel (0,0) is the top-left; pixel centres are at +0.5.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ao/core/error.h"

namespace ao {

// A dense width×height image of T, row-major with no padding (stride == width).
// Modules that need aprons or SIMD-aligned strides make their own padded copies.
template <class T>
struct Image2D {
  int width = 0;
  int height = 0;
  std::vector<T> data;

  Image2D() = default;
  Image2D(int w, int h, T fill = T{}) : width(w), height(h), data(std::size_t(w) * std::size_t(h), fill) {
    AO_CHECK(w >= 0 && h >= 0);
  }
  T& operator()(int x, int y) {
    AO_DCHECK(x >= 0 && x < width && y >= 0 && y < height);
    return data[std::size_t(y) * std::size_t(width) + std::size_t(x)];
  }
  const T& operator()(int x, int y) const {
    AO_DCHECK(x >= 0 && x < width && y >= 0 && y < height);
    return data[std::size_t(y) * std::size_t(width) + std::size_t(x)];
  }
  std::size_t size() const { return data.size(); }
  bool empty() const { return data.empty(); }
  bool SameSize(const Image2D& o) const { return width == o.width && height == o.height; }
  template <class U>
  bool SameSize(const Image2D<U>& o) const {
    return width == o.width && height == o.height;
  }
};

using Plane = Image2D<float>;
using IdPlane = Image2D<std::int32_t>;

}  // namespace ao
