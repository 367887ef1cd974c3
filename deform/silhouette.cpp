#include "deform/silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sketchbone::deform {

using Eigen::Vector2d;

namespace {

bool finite(const Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

// Twice the signed area of (a, b, p).
double edge(const Vector2d& a, const Vector2d& b, const Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

}  // namespace

ViewRegion::ViewRegion(const std::vector<Vector2d>& pixels,
                       const std::vector<std::array<int, 3>>& faces,
                       const Eigen::AlignedBox2d& frame, double cell, int max_cells) {
  if (frame.isEmpty() || !finite(frame.min()) || !finite(frame.max())) return;
  const Vector2d size = frame.sizes();
  max_cells = std::max(max_cells, 1);
  cell_ = std::max({cell, size.maxCoeff() / max_cells, 1e-9});
  width_ = std::clamp(static_cast<int>(std::ceil(size.x() / cell_)), 1, max_cells);
  height_ = std::clamp(static_cast<int>(std::ceil(size.y() / cell_)), 1, max_cells);
  origin_ = frame.min();
  covered_.assign(static_cast<std::size_t>(width_) * height_, 0);
  auto cover = [&](int x, int y) {
    covered_[static_cast<std::size_t>(y) * width_ + x] = 1;
    empty_ = false;
  };
  auto cell_of = [&](double u, double origin, int cells) {  // (clamped before the cast)
    return static_cast<int>(std::clamp(std::floor((u - origin) / cell_), 0.0, cells - 1.0));
  };
  auto inside_frame = [&](const Vector2d& p) {
    return p.x() >= origin_.x() && p.y() >= origin_.y() && p.x() < origin_.x() + width_ * cell_ &&
           p.y() < origin_.y() + height_ * cell_;
  };
  // Covered: each cell whose centre a face holds, and each cell a corner lies in (a face
  // smaller than a cell holds no centre).
  for (const auto& f : faces) {
    const Vector2d &a = pixels[f[0]], &b = pixels[f[1]], &c = pixels[f[2]];
    if (!finite(a) || !finite(b) || !finite(c)) continue;
    for (const Vector2d* p : {&a, &b, &c})
      if (inside_frame(*p))
        cover(cell_of(p->x(), origin_.x(), width_), cell_of(p->y(), origin_.y(), height_));
    const double area = edge(a, b, c);
    if (area == 0) continue;
    const Eigen::AlignedBox2d box = Eigen::AlignedBox2d(a).extend(b).extend(c);
    const int x0 = cell_of(box.min().x(), origin_.x(), width_);
    const int x1 = cell_of(box.max().x(), origin_.x(), width_);
    const int y0 = cell_of(box.min().y(), origin_.y(), height_);
    const int y1 = cell_of(box.max().y(), origin_.y(), height_);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vector2d q = origin_ + cell_ * Vector2d(x + 0.5, y + 0.5);
        const double u = edge(b, c, q), v = edge(c, a, q), w = edge(a, b, q);
        if (area > 0 ? (u >= 0 && v >= 0 && w >= 0) : (u <= 0 && v <= 0 && w <= 0)) cover(x, y);
      }
  }
}

double ViewRegion::distance(const Vector2d& p, double cap) const {
  if (empty_ || !finite(p) || !(cap > 0)) return cap;
  // p's cell (perhaps beyond the frame), then rings of cells around it, nearest first,
  // until no cell of the next ring can be nearer than the nearest covered one.
  const Vector2d local = (p - origin_) / cell_;
  const double lx = std::clamp(std::floor(local.x()), -1e7, 1e7);
  const double ly = std::clamp(std::floor(local.y()), -1e7, 1e7);
  const int px = static_cast<int>(lx), py = static_cast<int>(ly);
  // (the rings that can hold a cell within the frame start this far out)
  const int to_frame = std::max({0, -px, px - (width_ - 1), 0, -py, py - (height_ - 1)});
  double best = cap;
  auto look = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    if (!covered_[static_cast<std::size_t>(y) * width_ + x]) return;
    const Vector2d lo = origin_ + cell_ * Vector2d(x, y);
    const Vector2d out = (lo - p).cwiseMax(p - lo - Vector2d::Constant(cell_)).cwiseMax(0.0);
    best = std::min(best, out.norm());
  };
  // (each ring's sides clipped to the frame; beyond its farthest corner no ring holds a cell)
  const int most = std::max(width_, height_) + to_frame;
  for (int r = to_frame; r <= most; ++r) {
    if ((r - 1) * cell_ >= best) break;
    if (r == 0) {
      look(px, py);
      continue;
    }
    const int x0 = std::max(px - r, 0), x1 = std::min(px + r, width_ - 1);
    const int y0 = std::max(py - r + 1, 0), y1 = std::min(py + r - 1, height_ - 1);
    for (const int y : {py - r, py + r})
      if (y >= 0 && y < height_)
        for (int x = x0; x <= x1; ++x) look(x, y);
    for (const int x : {px - r, px + r})
      if (x >= 0 && x < width_)
        for (int y = y0; y <= y1; ++y) look(x, y);
  }
  return best;
}

double silhouette_moved(const std::vector<Vector2d>& before, const ViewRegion& before_region,
                        const std::vector<Vector2d>& after, const ViewRegion& after_region,
                        const std::vector<int>& samples, double enough) {
  const double n = 2.0 * static_cast<double>(samples.size());
  // (no bound asked: every distance as it is, up to the frame)
  const double cap = enough > 0 && std::isfinite(enough) ? enough * std::sqrt(n)
                                                         : std::numeric_limits<double>::infinity();
  const double over = cap * cap;  // a sum past it is an rms past `enough`, however many count
  double sum = 0;
  int count = 0;
  auto add = [&](const ViewRegion& region, const Vector2d& p) {
    const double d = region.distance(p, cap);
    if (!std::isfinite(cap) && !std::isfinite(d)) return true;  // (no bound: a region of
                                                                 // nothing is skipped)
    if (d >= cap) return false;
    sum += d * d;
    ++count;
    return sum <= over;
  };
  for (int i : samples) {
    if (finite(after[i]) && !add(before_region, after[i])) return cap;
    if (finite(before[i]) && !add(after_region, before[i])) return cap;
  }
  return count ? std::sqrt(sum / count) : 0.0;
}

Eigen::AlignedBox2d part_frame(const std::vector<Vector2d>& pixels, double margin) {
  Eigen::AlignedBox2d box;
  for (const Vector2d& p : pixels)
    if (finite(p)) box.extend(p);
  if (box.isEmpty()) return box;
  const Vector2d grow = Vector2d::Constant(margin) + 0.25 * box.sizes();
  return {box.min() - grow, box.max() + grow};
}

}  // namespace sketchbone::deform
