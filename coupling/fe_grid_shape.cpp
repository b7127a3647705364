#include "fe_grid_shape.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fem/beam_model.hpp"

namespace bg::coupling {

FeGridShape::FeGridShape(const fem::GridDescription& laid, const fem::BeamModel& now,
                         const std::vector<int>& junction_nodes, double junction_size)
    : junctions_(junction_nodes), half_size_(0.5 * junction_size) {
  if (now.n_nodes() != laid.nodes.size())
    throw std::invalid_argument("FeGridShape: the model has " + std::to_string(now.n_nodes()) +
                                " nodes, the laid grid " + std::to_string(laid.nodes.size()));
  nodes_.reserve(laid.nodes.size());
  for (std::size_t n = 0; n < laid.nodes.size(); ++n)
    nodes_.push_back({laid.nodes[n].x, now.position(static_cast<int>(n)), now.rotation(static_cast<int>(n))});
  for (const auto& e : laid.elements)
    if (e.kind == 0) ribs_.push_back({e.n1, e.n2});
  if (ribs_.empty()) throw std::invalid_argument("FeGridShape: the grid has no rib elements");
}

Vec3 FeGridShape::map(const Vec3& X) const { return place(X).first; }

Mat3 FeGridShape::rotation(const Vec3& X) const { return place(X).second; }

std::pair<Vec3, Mat3> FeGridShape::place(const Vec3& X) const {
  // a junction block: rigid with its centre node
  int jn = -1;
  double best = 1e300;
  for (int n : junctions_) {
    const Vec3 d = X - nodes_[n].X;
    const double plan = std::max(std::abs(d.x()), std::abs(d.y()));
    if (plan <= half_size_ && plan < best) {
      best = plan;
      jn = n;
    }
  }
  if (jn >= 0) {
    const Node& c = nodes_[jn];
    return {c.x + c.R * (X - c.X), c.R};
  }
  // the nearest rib element's reference chord
  const Rib* rib = nullptr;
  double xi = 0.0;
  best = 1e300;
  for (const Rib& r : ribs_) {
    const Vec3 a = nodes_[r.n1].X, ab = nodes_[r.n2].X - a;
    const double s = std::clamp((X - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double dist = (X - (a + s * ab)).squaredNorm();
    if (dist < best) {
      best = dist;
      rib = &r;
      xi = s;
    }
  }
  const Node &p = nodes_[rib->n1], &q = nodes_[rib->n2];
  const Vec3 chord = q.X - p.X;
  const double L = chord.norm();
  const Vec3 e0 = chord / L;
  const double s2 = xi * xi, s3 = s2 * xi;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + xi, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  const double l = (q.x - p.x).norm();  // the corotated frame's length: a stretched beam stays uniform
  const Vec3 t1 = l * (p.R * e0), t2 = l * (q.R * e0);
  const Vec3 c = h00 * p.x + h10 * t1 + h01 * q.x + h11 * t2;
  // the section: the nodes' rotations slerped, then turned (least rotation) so that it is
  // normal to the cubic's tangent c'(xi), as the beam's own sections are
  const double g00 = 6 * s2 - 6 * xi, g10 = 3 * s2 - 4 * xi + 1, g11 = 3 * s2 - 2 * xi;
  const Vec3 tangent = (g00 * (p.x - q.x) + g10 * t1 + g11 * t2).normalized();
  const Mat3 Rs = Eigen::Quaterniond(p.R).slerp(xi, Eigen::Quaterniond(q.R)).toRotationMatrix();
  const Mat3 R = Eigen::Quaterniond::FromTwoVectors(Rs * e0, tangent).toRotationMatrix() * Rs;
  const Vec3 d = X - (p.X + xi * chord);
  return {c + R * d, R};
}

}  // namespace bg::coupling
