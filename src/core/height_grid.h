#pragma once
// A regular grid of ground heights z = h(x, y) (a DEM), sampled by bilinear interpolation. Node
// (i, j) lies at (x0 + i cell, y0 + j cell); j grows northwards (+y). Outside the grid the surface
// continues at its edge heights (flat in the direction that left the grid).
#include <array>
#include <cstddef>
#include <vector>

namespace molten {

class HeightGrid {
 public:
  /// heights[j * nx + i]; nx, ny >= 2, cell > 0 (checked by the loaders).
  HeightGrid(int nx, int ny, double x0, double y0, double cell, std::vector<double> heights);

  /// Bilinear height at (x, y), m.
  double height(double x, double y) const;
  /// (dh/dx, dh/dy) of the bilinear surface at (x, y).
  std::array<double, 2> slope(double x, double y) const;
  /// Height of node (i, j).
  double node(int i, int j) const { return h_[std::size_t(j) * std::size_t(nx_) + std::size_t(i)]; }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double x0() const { return x0_; }
  double y0() const { return y0_; }
  double cell() const { return cell_; }
  double minHeight() const { return lo_; }
  double maxHeight() const { return hi_; }

 private:
  struct Cell {
    int i, j;
    double fx, fy;
    bool insideX, insideY;
  };
  Cell locate(double x, double y) const;

  int nx_, ny_;
  double x0_, y0_, cell_;
  std::vector<double> h_;
  double lo_ = 0.0, hi_ = 0.0;
};

}  // namespace molten
