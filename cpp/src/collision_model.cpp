#include "seqspa/collision_model.hpp"

#include <coal/BVH/BVH_model.h>
#include <coal/shape/geometric_shapes.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace seqspa {

void append_geometry_points(const pinocchio::GeometryObject& object, std::vector<Vec3>& points) {
  const Pose placement(object.placement.toHomogeneousMatrix());
  if (const auto* box = dynamic_cast<const coal::Box*>(object.geometry.get())) {
    for (int corner = 0; corner < 8; ++corner) {
      Vec3 sign((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0, (corner & 4) ? 1.0 : -1.0);
      points.push_back(placement * sign.cwiseProduct(box->halfSide));
    }
    return;
  }
  const auto* mesh = dynamic_cast<const coal::BVHModelBase*>(object.geometry.get());
  if (mesh == nullptr || !mesh->vertices || mesh->vertices->empty()) {
    throw Error("collision model: geometry '" + object.name +
                "' is neither a box nor a mesh with vertices (unsupported shape)");
  }
  for (const auto& v : *mesh->vertices) points.push_back(placement * Vec3(v.cast<double>()));
}


CollisionModel CollisionModel::build(const pinocchio::Model& model,
                                     const pinocchio::GeometryModel& geometry,
                                     const SphereLayout& layout,
                                     const std::vector<std::string>& gripper_bodies) {
  // At least 1 mm: the sphere count per body is 2 h / max_spacing_m (and must fit an int).
  if (!(layout.max_spacing_m >= 1e-3) || !std::isfinite(layout.max_spacing_m)) {
    throw Error("SphereLayout.max_spacing_m must be finite and >= 0.001 m, got " +
                std::to_string(layout.max_spacing_m));
  }
  // Group geometry objects by their URDF link (the parent frame's name), keeping URDF order.
  struct Group {
    std::size_t joint;
    bool gripper;
    std::vector<Vec3> points;
  };
  std::vector<std::string> order;
  std::map<std::string, Group> groups;
  for (const auto& object : geometry.geometryObjects) {
    const std::string& body = model.frames[object.parentFrame].name;
    auto it = groups.find(body);
    if (it == groups.end()) {
      order.push_back(body);
      const bool gripper = std::find(gripper_bodies.begin(), gripper_bodies.end(), body) != gripper_bodies.end();
      it = groups.emplace(body, Group{object.parentJoint, gripper, {}}).first;
    }
    append_geometry_points(object, it->second.points);
  }

  CollisionModel out;
  for (const auto& body : order) {
    const Group& group = groups.at(body);
    Eigen::Matrix3Xd matrix(3, group.points.size());
    for (std::size_t i = 0; i < group.points.size(); ++i) matrix.col(i) = group.points[i];
    out.obbs_.push_back({body, group.joint, fit_obb(matrix), group.gripper});
  }

  for (std::size_t b = 0; b < out.obbs_.size(); ++b) {
    const BodyObb& body = out.obbs_[b];
    const auto& skip = layout.bodies_without_spheres;
    if (std::find(skip.begin(), skip.end(), body.body) != skip.end()) continue;
    // fit_obb sorts half extents ascending: axis 2 is the longest.
    const Vec3& h = body.box.half_extents;
    const int count = std::max(1, static_cast<int>(std::ceil(2.0 * h[2] / layout.max_spacing_m - 1e-12)));
    const double half_spacing = h[2] / count;
    const double radius = std::sqrt(h[0] * h[0] + h[1] * h[1] + half_spacing * half_spacing);
    const Vec3 axis = body.box.rotation.col(2);
    SphereGroup group{body.joint, out.spheres_.size(), static_cast<std::size_t>(count),
                      body.box.center, h[2] - half_spacing + radius, body.gripper};
    for (int k = 0; k < count; ++k) {
      const double s = -h[2] + (2 * k + 1) * half_spacing;
      out.spheres_.push_back({b, body.joint, body.box.center + s * axis, radius, body.gripper});
    }
    out.groups_.push_back(group);
  }
  return out;
}

void CollisionModel::world_obbs(const pinocchio::Data& data, std::vector<Obb>& out) const {
  out.resize(obbs_.size());
  for (std::size_t i = 0; i < obbs_.size(); ++i) {
    out[i] = obbs_[i].box.transformed(Pose(data.oMi[obbs_[i].joint].toHomogeneousMatrix()));
  }
}

void CollisionModel::world_sphere_centers(const pinocchio::Data& data, Eigen::Matrix3Xd& out) const {
  out.resize(3, static_cast<Eigen::Index>(spheres_.size()));
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const auto& M = data.oMi[spheres_[i].joint];
    out.col(static_cast<Eigen::Index>(i)) = M.rotation() * spheres_[i].center + M.translation();
  }
}

}  // namespace seqspa
