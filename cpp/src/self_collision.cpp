#include "seqspa/self_collision.hpp"

#include <coal/collision_data.h>
#include <coal/distance.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "seqspa/obstacles.hpp"

namespace seqspa {

namespace {

constexpr double kGjkTolerance = 1e-5;  // GJK's relative stopping tolerance (coal's default: 1e-6)

coal::Transform3s to_coal(const pinocchio::SE3& M) { return coal::Transform3s(M.rotation(), M.translation()); }

coal::DistanceRequest distance_request(bool signed_distance) {
  coal::DistanceRequest request;
  request.enable_signed_distance = signed_distance;
  request.enable_nearest_points = signed_distance;
  request.gjk_tolerance = kGjkTolerance;
  return request;
}

/// GJK's distance of two convex shapes, a lower bound (m, >= 0; 0 where they overlap); with `warm`,
/// from that request's last answer, leaving this one in it.
double convex_gap(const coal::CollisionGeometry* a, const coal::Transform3s& Ta, const coal::CollisionGeometry* b,
                  const coal::Transform3s& Tb, const coal::DistanceRequest* warm = nullptr) {
  // (a request per call or per caller: coal may write its guess into one)
  const coal::DistanceRequest request = warm != nullptr ? *warm : distance_request(false);
  coal::DistanceResult result;
  const double gap = coal::distance(a, Ta, b, Tb, request, result);
  if (warm != nullptr) warm->updateGuess(result);
  // (unsigned: an overlap gives <= 0; GJK stops within a relative kGjkTolerance, taken off)
  return std::max(gap, 0.0) * (1.0 - 10.0 * kGjkTolerance);
}

}  // namespace

double hull_gap(const SelfCollisionBody& a, const pinocchio::SE3& Ma, const SelfCollisionBody& b,
                const pinocchio::SE3& Mb, const coal::DistanceRequest* warm) {
  return convex_gap(a.hull.get(), to_coal(Ma), b.hull.get(), to_coal(Mb), warm);
}

double hull_box_gap(const SelfCollisionBody& a, const pinocchio::SE3& Ma, const Obb& box) {
  const coal::Box shape(2.0 * box.half_extents);
  return convex_gap(a.hull.get(), to_coal(Ma), &shape, coal::Transform3s(box.rotation, box.center));
}

SelfCollisionModel SelfCollisionModel::build(const pinocchio::Model& model, const pinocchio::GeometryModel& geometry,
                                             const std::vector<BodyObb>& boxes,
                                             const std::vector<std::pair<std::string, std::string>>& pairs) {
  SelfCollisionModel out;
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<Vec3>> points;
  for (std::size_t g = 0; g < geometry.geometryObjects.size(); ++g) {
    const auto& object = geometry.geometryObjects[g];
    const std::string& name = model.frames[object.parentFrame].name;
    auto it = index.find(name);
    if (it == index.end()) {
      it = index.emplace(name, out.bodies_.size()).first;
      out.bodies_.push_back({name, object.parentJoint, nullptr, {}, Vec3::Zero(), 0.0});
      points.emplace_back();
    }
    out.bodies_[it->second].objects.push_back(g);
    append_geometry_points(object, points[it->second]);
  }
  for (std::size_t b = 0; b < out.bodies_.size(); ++b) {
    SelfCollisionBody& body = out.bodies_[b];
    auto vertices = std::make_shared<std::vector<coal::Vec3s>>();
    Vec3 lo = points[b].front(), hi = points[b].front();
    for (const Vec3& p : points[b]) {
      vertices->push_back(p.cast<coal::CoalScalar>());
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    body.center = 0.5 * (lo + hi);
    for (const Vec3& p : points[b]) body.radius = std::max(body.radius, (p - body.center).norm());
    try {
      const auto n = static_cast<unsigned int>(vertices->size());
      body.hull.reset(coal::ConvexBase::convexHull(vertices, n, true, "Qt"));  // (triangles: GJK's hill climbing)
    } catch (const std::exception& e) {
      throw Error("self-collision model: no convex hull of link '" + body.name + "': " + e.what());
    }
    if (!body.hull) throw Error("self-collision model: no convex hull of link '" + body.name + "'");
    const auto box =
        std::find_if(boxes.begin(), boxes.end(), [&](const BodyObb& obb) { return obb.body == body.name; });
    if (box == boxes.end()) throw Error("self-collision model: link '" + body.name + "' has no OBB");
    body.box = box->box;
  }
  const auto ordered = [&](std::size_t a, std::size_t b) {
    SelfCollisionPair p;
    p.near = out.bodies_[a].joint <= out.bodies_[b].joint ? a : b;
    p.far = p.near == a ? b : a;
    const SelfCollisionBody& far = out.bodies_[p.far];
    double reach = far.center.norm() + far.radius;  // from the far link's own joint origin
    for (std::size_t k = far.joint; k > out.bodies_[p.near].joint && k >= 1; --k) {
      if (k <= static_cast<std::size_t>(kArmDof)) p.lever[static_cast<Eigen::Index>(k - 1)] = reach;
      reach += model.jointPlacements[k].translation().norm();  // joint k's origin from joint k - 1's
    }
    return p;
  };
  if (pairs.empty()) {
    for (std::size_t a = 0; a < out.bodies_.size(); ++a) {
      for (std::size_t b = a + 1; b < out.bodies_.size(); ++b) {
        const SelfCollisionPair p = ordered(a, b);
        if (out.bodies_[p.far].joint >= out.bodies_[p.near].joint + 2) out.pairs_.push_back(p);
      }
    }
  }
  for (const auto& [first, second] : pairs) {
    const auto a = index.find(first), b = index.find(second);
    if (a == index.end() || b == index.end()) {
      throw Error("self-collision pair (" + first + ", " + second + "): no link with collision geometry named '" +
                  (a == index.end() ? first : second) + "'");
    }
    const SelfCollisionPair p = ordered(a->second, b->second);
    if (out.bodies_[p.far].joint < out.bodies_[p.near].joint + 2) {
      throw Error("self-collision pair (" + first + ", " + second +
                  "): attached or adjacent links (fewer than two joints between them) cannot be checked");
    }
    out.pairs_.push_back(p);
  }
  out.tables_ = std::make_shared<Tables>();  // (built at the first table() call)
  out.tables_->model = model;
  return out;
}

const PairGapTable* SelfCollisionModel::table(std::size_t pair) const {
  if (!tables_ || pair >= pairs_.size()) return nullptr;
  std::call_once(tables_->once, [&] {
    for (const SelfCollisionPair& p : pairs_) {
      tables_->of_pair.push_back(PairGapTable::build(tables_->model, bodies_[p.near], bodies_[p.far], p.lever));
    }
  });
  return tables_->of_pair[pair].get();
}

double SelfCollisionModel::sphere_gap(const pinocchio::Data& data, std::size_t pair) const {
  const SelfCollisionBody& a = bodies_[pairs_[pair].near];
  const SelfCollisionBody& b = bodies_[pairs_[pair].far];
  const auto& Ma = data.oMi[a.joint];
  const auto& Mb = data.oMi[b.joint];
  const Vec3 ca = Ma.rotation() * a.center + Ma.translation();
  const Vec3 cb = Mb.rotation() * b.center + Mb.translation();
  return (ca - cb).norm() - a.radius - b.radius;
}

coal::DistanceRequest SelfCollisionModel::warm_request() {
  coal::DistanceRequest request = distance_request(false);
  request.gjk_initial_guess = coal::GJKInitialGuess::CachedGuess;
  return request;
}

double SelfCollisionModel::gap_bound(const pinocchio::Data& data, std::size_t pair, double enough,
                                     const coal::DistanceRequest* warm, const Vec6* q) const {
  const double sphere = sphere_gap(data, pair);
  if (sphere >= enough) return sphere;
  const PairGapTable* table = q != nullptr ? this->table(pair) : nullptr;
  const double tabulated = q != nullptr && table != nullptr ? table->at(*q) : -INFINITY;
  if (tabulated >= enough) return tabulated;
  const SelfCollisionBody& a = bodies_[pairs_[pair].near];
  const SelfCollisionBody& b = bodies_[pairs_[pair].far];
  const pinocchio::SE3& Ma = data.oMi[a.joint];
  const pinocchio::SE3& Mb = data.oMi[b.joint];
  const double boxes = boxes_separation(placed_box(a.box, Ma), placed_box(b.box, Mb));
  if (boxes >= enough) return boxes;
  return std::max({sphere, tabulated, boxes, hull_gap(a, Ma, b, Mb, warm)});
}

SelfDistance SelfCollisionModel::hull_distance(const pinocchio::Data& data, std::size_t pair) const {
  const coal::DistanceRequest request = distance_request(true);
  const SelfCollisionBody& a = bodies_[pairs_[pair].near];
  const SelfCollisionBody& b = bodies_[pairs_[pair].far];
  coal::DistanceResult result;
  SelfDistance out;
  out.distance = coal::distance(a.hull.get(), to_coal(data.oMi[a.joint]), b.hull.get(), to_coal(data.oMi[b.joint]),
                                request, result);
  out.on_near = result.nearest_points[0];
  out.on_far = result.nearest_points[1];
  out.normal = result.normal;
  return out;
}

double SelfCollisionModel::exact_distance(const pinocchio::Data& data, const pinocchio::GeometryModel& geometry,
                                          std::size_t pair) const {
  const coal::DistanceRequest request = distance_request(true);
  const SelfCollisionBody& a = bodies_[pairs_[pair].near];
  const SelfCollisionBody& b = bodies_[pairs_[pair].far];
  double smallest = INFINITY;
  for (const std::size_t i : a.objects) {
    const auto& oa = geometry.geometryObjects[i];
    const coal::Transform3s Ta = to_coal(data.oMi[a.joint] * oa.placement);
    for (const std::size_t j : b.objects) {
      const auto& ob = geometry.geometryObjects[j];
      coal::DistanceResult result;
      smallest = std::min(smallest, coal::distance(oa.geometry.get(), Ta, ob.geometry.get(),
                                                   to_coal(data.oMi[b.joint] * ob.placement), request, result));
    }
  }
  return smallest;
}

}  // namespace seqspa
