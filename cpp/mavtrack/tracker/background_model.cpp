#include "mavtrack/tracker/background_model.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <numbers>

namespace mavtrack {
namespace {
// atan2 to ~1e-5 rad (Abramowitz & Stegun 4.4.49 on the reduced octant): a cell is 4e-3 rad, and
// the library call would be most of the cost of learning a return.
float fast_atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0.f) return 0.f;
  const float t = lo / hi, t2 = t * t;
  float a = t * (0.9998660f + t2 * (-0.3302995f + t2 * (0.1801410f + t2 * (-0.0851330f + t2 * 0.0208351f))));
  if (ay > ax) a = static_cast<float>(std::numbers::pi / 2) - a;
  if (x < 0.f) a = static_cast<float>(std::numbers::pi) - a;
  return y < 0.f ? -a : a;
}
}  // namespace

BackgroundModel::BackgroundModel(const BackgroundConfig& config) : config_(config) {
  if (!config_.enabled) return;
  const double cell = std::max(config_.cell_deg, 0.01);
  cols_ = static_cast<int>(std::ceil(360.0 / cell));
  rows_ = static_cast<int>(std::ceil(std::max(config_.max_el_deg - config_.min_el_deg, cell) / cell));
  inv_cell_ = static_cast<float>(180.0 / std::numbers::pi / cell);
  min_el_ = static_cast<float>(config_.min_el_deg * std::numbers::pi / 180.0);
  forget_ = static_cast<float>(config_.forget_s);
  min_static_ = static_cast<float>(config_.min_static_s);
  n_cells_ = static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_);
  allocate();
}

void BackgroundModel::allocate() {
  cells_.reset();  // the old grid goes back first
  cells_.reset(static_cast<Cell*>(std::calloc(n_cells_, sizeof(Cell))));
  if (!cells_) throw std::bad_alloc();
}

void BackgroundModel::clear() {
  if (t0_ < 0) return;  // nothing learned since the grid was last cleared (the grid is large)
  allocate();
  t0_ = -1;
}

bool BackgroundModel::locate(const Eigen::Vector3f& rel, std::size_t& index, float& range) const {
  if (n_cells_ == 0) return false;
  const float h2 = rel.x() * rel.x() + rel.y() * rel.y();
  const float h = std::sqrt(h2);
  range = std::sqrt(h2 + rel.z() * rel.z());
  if (!(range > 1e-3f)) return false;
  const float az = fast_atan2(rel.y(), rel.x()) + static_cast<float>(std::numbers::pi);
  const float el = fast_atan2(rel.z(), h);
  const int c = static_cast<int>(az * inv_cell_);
  const int r = static_cast<int>((el - min_el_) * inv_cell_);
  if (r < 0 || r >= rows_) return false;
  index =
      static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) + static_cast<std::size_t>(std::min(c, cols_ - 1));
  return true;
}

void BackgroundModel::learn(const Eigen::Vector3f& rel, TimeNs t) {
  std::size_t i = 0;
  float range = 0;
  if (!locate(rel, i, range)) return;
  if (t0_ < 0) t0_ = t;
  const float now = static_cast<float>(ns_to_s(t - t0_));
  const float tol = static_cast<float>(config_.range_tolerance);
  Cell& c = cells_[i];
  for (Surface& s : c.s)
    if (s.range > 0 && std::abs(range - s.range) <= tol) {
      s.range = std::max(s.range, range);  // the surface again
      s.seen = now;
      return;
    }
  // A new surface takes a free slot, or the one not seen for longest once it has not been seen
  // for forget_s (a surface that is still there keeps its slot; a MAV passing through a cell
  // whose slots both hold live surfaces is ignored).
  Surface& old = c.s[0].seen <= c.s[1].seen ? c.s[0] : c.s[1];
  if (old.range == 0 || now - old.seen > forget_) old = {range, now, now};
}

bool BackgroundModel::is_background(const Eigen::Vector3f& rel, float noise) const {
  std::size_t i = 0;
  float range = 0;
  if (!locate(rel, i, range)) return false;
  const float tol = static_cast<float>(config_.range_tolerance) + noise;
  for (const Surface& s : cells_[i].s)
    if (s.range > 0 && s.seen - s.first >= min_static_ && std::abs(range - s.range) <= tol) return true;
  return false;
}

float BackgroundModel::gap_to_surface(const Eigen::Vector3f& rel) const {
  std::size_t i = 0;
  float range = 0;
  if (!locate(rel, i, range)) return 0;
  const auto depth = static_cast<float>(config_.mixed_depth);
  float gap = 0;
  for (const Surface& s : cells_[i].s)
    if (s.range > 0 && s.seen - s.first >= min_static_ && s.range > range && s.range - range < depth &&
        (gap == 0 || s.range - range < gap))
      gap = s.range - range;
  return gap;
}

}  // namespace mavtrack
