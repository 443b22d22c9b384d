#include "core/height_grid.h"

#include <algorithm>
#include <cmath>

namespace molten {

HeightGrid::HeightGrid(int nx, int ny, double x0, double y0, double cell, std::vector<double> heights)
    : nx_(nx), ny_(ny), x0_(x0), y0_(y0), cell_(cell), h_(std::move(heights)) {
  const auto [lo, hi] = std::minmax_element(h_.begin(), h_.end());
  lo_ = *lo;
  hi_ = *hi;
}

HeightGrid::Cell HeightGrid::locate(double x, double y) const {
  const double u = (x - x0_) / cell_, v = (y - y0_) / cell_;
  // A NaN coordinate (a diverged particle) takes the first cell, not an index from NaN; its
  // distance stays NaN through the caller's arithmetic, and the step reports the divergence.
  const double uc = std::isnan(u) ? 0.0 : std::clamp(u, 0.0, double(nx_ - 1));
  const double vc = std::isnan(v) ? 0.0 : std::clamp(v, 0.0, double(ny_ - 1));
  Cell c;
  c.i = std::min(int(std::floor(uc)), nx_ - 2);
  c.j = std::min(int(std::floor(vc)), ny_ - 2);
  c.fx = uc - c.i;
  c.fy = vc - c.j;
  c.insideX = u == uc;
  c.insideY = v == vc;
  return c;
}

double HeightGrid::height(double x, double y) const {
  const Cell c = locate(x, y);
  const double h00 = node(c.i, c.j), h10 = node(c.i + 1, c.j);
  const double h01 = node(c.i, c.j + 1), h11 = node(c.i + 1, c.j + 1);
  return (h00 * (1 - c.fx) + h10 * c.fx) * (1 - c.fy) + (h01 * (1 - c.fx) + h11 * c.fx) * c.fy;
}

std::array<double, 2> HeightGrid::slope(double x, double y) const {
  const Cell c = locate(x, y);
  const double h00 = node(c.i, c.j), h10 = node(c.i + 1, c.j);
  const double h01 = node(c.i, c.j + 1), h11 = node(c.i + 1, c.j + 1);
  // Partial derivatives of the bilinear patch; zero along an axis where x or y left the grid.
  const double dx = ((h10 - h00) * (1 - c.fy) + (h11 - h01) * c.fy) / cell_;
  const double dy = ((h01 - h00) * (1 - c.fx) + (h11 - h10) * c.fx) / cell_;
  return {c.insideX ? dx : 0.0, c.insideY ? dy : 0.0};
}

}  // namespace molten
