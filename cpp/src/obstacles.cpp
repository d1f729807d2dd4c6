#include "seqspa/obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace seqspa {

void validate_obstacle(const Obstacle& obstacle, std::size_t index) {
  const std::string name = "obstacles[" + std::to_string(index) + "]";
  require_finite(obstacle.half_extents, name + ".half_extents");
  if ((obstacle.half_extents.array() <= 0.0).any()) throw Error(name + ".half_extents must be > 0");
  require_finite(obstacle.rotation, name + ".rotation");
  if ((obstacle.rotation.transpose() * obstacle.rotation - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      obstacle.rotation.determinant() < 0.0) {
    throw Error(name + ".rotation must be a rotation matrix");
  }
  if (!(obstacle.clearance_m > 0.0) || !(obstacle.gripper_clearance_m > 0.0) ||
      !std::isfinite(obstacle.clearance_m) || !std::isfinite(obstacle.gripper_clearance_m)) {
    throw Error(name + ".clearance_m and .gripper_clearance_m must be finite and > 0");
  }
  if (!(obstacle.distance_offset_m >= 0.0) || !(obstacle.gripper_distance_offset_m >= 0.0) ||
      !std::isfinite(obstacle.distance_offset_m) || !std::isfinite(obstacle.gripper_distance_offset_m)) {
    throw Error(name + ".distance_offset_m and .gripper_distance_offset_m must be finite and >= 0");
  }
}

double box_signed_distance(const Obb& box, const Vec3& x, Vec3& normal) {
  const Vec3 y = box.rotation.transpose() * (x - box.center);
  const Vec3 e = y.cwiseAbs() - box.half_extents;
  const Vec3 sign = y.unaryExpr([](double v) { return v < 0.0 ? -1.0 : 1.0; });
  if (e.maxCoeff() > 0.0) {
    const Vec3 outside = e.cwiseMax(0.0);
    const double distance = outside.norm();
    normal = box.rotation * (sign.cwiseProduct(outside) / distance);
    return distance;
  }
  int axis = 2;
  if (y.squaredNorm() > 0.0) e.maxCoeff(&axis);
  normal = box.rotation.col(axis) * sign[axis];
  return e[axis];
}

bool boxes_overlap(const Obb& a, const Obb& b, double inflation_m) {
  const Vec3 ha = a.half_extents.array() + inflation_m;
  const Vec3& hb = b.half_extents;
  // Broad phase: bounding spheres.
  const Vec3 d = b.center - a.center;
  const double reach = ha.norm() + hb.norm();
  if (d.squaredNorm() > reach * reach) return false;
  // a's bounding sphere against the box b (the largest per-axis excess bounds the distance below).
  if (((b.rotation.transpose() * d).cwiseAbs() - hb).maxCoeff() > ha.norm()) return false;
  const Mat3 R = a.rotation.transpose() * b.rotation;  // b's axes in a's frame
  const Mat3 absR = R.cwiseAbs().array() + 1e-12;
  const Vec3 t = a.rotation.transpose() * d;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > ha[i] + absR.row(i).dot(hb)) return false;
  }
  for (int j = 0; j < 3; ++j) {
    if (std::abs(t.dot(R.col(j))) > absR.col(j).dot(ha) + hb[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * absR(i2, j) + ha[i2] * absR(i1, j);
      const double rb = hb[j1] * absR(i, j2) + hb[j2] * absR(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb) return false;
    }
  }
  return true;
}

double boxes_separation(const Obb& a, const Obb& b) {
  const Vec3& ha = a.half_extents;
  const Vec3& hb = b.half_extents;
  const Mat3 R = a.rotation.transpose() * b.rotation;  // b's axes in a's frame
  const Mat3 absR = R.cwiseAbs();
  const Vec3 t = a.rotation.transpose() * (b.center - a.center);
  double best = -INFINITY;
  for (int i = 0; i < 3; ++i) best = std::max(best, std::abs(t[i]) - ha[i] - absR.row(i).dot(hb));
  for (int j = 0; j < 3; ++j) best = std::max(best, std::abs(t.dot(R.col(j))) - absR.col(j).dot(ha) - hb[j]);
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const double length = std::sqrt(std::max(0.0, 1.0 - R(i, j) * R(i, j)));  // |a_i x b_j|
      if (length < 1e-6) continue;  // parallel axes: the face axes cover them
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * absR(i2, j) + ha[i2] * absR(i1, j);
      const double rb = hb[j1] * absR(i, j2) + hb[j2] * absR(i, j1);
      best = std::max(best, (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) - ra - rb) / length);
    }
  }
  return best;
}

}  // namespace seqspa
