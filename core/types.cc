#include "core/types.h"

#include <algorithm>

namespace headtrack {

Window Window::ClippedTo(double w, double h) const {
  Window c{std::clamp(x0, 0.0, w), std::clamp(y0, 0.0, h), std::clamp(x1, 0.0, w),
           std::clamp(y1, 0.0, h)};
  return c;
}

double IoU(const Window& a, const Window& b) {
  if (a.empty() || b.empty()) return 0.0;
  const double ix = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double iy = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (ix <= 0 || iy <= 0) return 0.0;
  const double inter = ix * iy;
  return inter / (a.area() + b.area() - inter);
}

const char* TrackStatusName(TrackStatus s) {
  switch (s) {
    case TrackStatus::kTracking: return "tracking";
    case TrackStatus::kLost: return "lost";
    case TrackStatus::kNoPerson: return "no_person";
  }
  return "no_person";
}

}  // namespace headtrack
