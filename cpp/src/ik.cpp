#include "seqspa/ik.hpp"

#include <algorithm>
#include <cmath>

namespace seqspa {

namespace {

constexpr double kVerifyTolerance = 1e-7;  // m and rad: a branch that misses by more is dropped
constexpr double kAcosSlack = 1e-9;        // |cos| up to 1 + slack is clamped (round-off)

// Link twists of the UR chain: alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), as (cos, sin) to skip the trig.
enum Twist { kZero, kPlusHalfPi, kMinusHalfPi };

// One DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha), from ct = cos(theta), st = sin(theta).
Pose dh_link(double ct, double st, double d, double a, Twist alpha) {
  const double ca = alpha == kZero ? 1.0 : 0.0;
  const double sa = alpha == kPlusHalfPi ? 1.0 : (alpha == kMinusHalfPi ? -1.0 : 0.0);
  Pose T;
  T.matrix() << ct, -st * ca, st * sa, a * ct,
       st, ct * ca, -ct * sa, a * st,
       0, sa, ca, d,
       0, 0, 0, 1;
  return T;
}

double wrap_to_pi(double x) {
  return std::abs(x) < M_PI ? x : std::remainder(x, 2.0 * M_PI);  // in [-pi, pi]
}

// c clamped into [-1, 1] (round-off up to kAcosSlack beyond); false for a larger or non-finite c.
bool clamped_cos(double c, double& out) {
  if (!std::isfinite(c) || std::abs(c) > 1.0 + kAcosSlack) return false;
  out = std::clamp(c, -1.0, 1.0);
  return true;
}

bool clamped_acos(double c, double& out) {
  if (!clamped_cos(c, out)) return false;
  out = std::acos(out);
  return true;
}

// The cosine and sine of angle = atan2(y, x): (x, y) / |(x, y)|, or from the angle for (0, 0) (whose
// atan2 depends on the signs of the zeros).
void unit_direction(double x, double y, double angle, double& c, double& s) {
  const double r = std::hypot(x, y);
  c = r > 0.0 ? x / r : std::cos(angle);
  s = r > 0.0 ? y / r : std::sin(angle);
}

// ||a - b||_F / sqrt(2): equals the rotation angle between a and b to first order (cheaper than acos).
double rotation_error(const Mat3& a, const Mat3& b) { return (a - b).norm() * M_SQRT1_2; }

// Shift `x` by a multiple of 2 pi as close to `target` as [lo, hi] allows; false if none fits.
bool shift_near(double x, double target, double lo, double hi, double& out) {
  if (std::abs(x - target) < M_PI && x >= lo && x <= hi) {  // no other turn comes as near
    out = x;
    return true;
  }
  const double k = std::round((target - x) / (2.0 * M_PI));
  double best = 0.0, best_dist = INFINITY;
  for (double dk = -1.0; dk <= 1.0; dk += 1.0) {
    const double candidate = x + 2.0 * M_PI * (k + dk);
    if (candidate < lo - 1e-12 || candidate > hi + 1e-12) continue;
    const double dist = std::abs(candidate - target);
    if (dist < best_dist) {
      best_dist = dist;
      best = candidate;
    }
  }
  if (!std::isfinite(best_dist)) return false;
  out = std::clamp(best, lo, hi);
  return true;
}

}  // namespace

UrIk::UrIk(const UrDhParameters& dh, const Pose& world_T_dhbase, const Pose& dhflange_T_tool,
           const Vec6& lower_limit, const Vec6& upper_limit)
    : dh_(dh),
      world_T_dhbase_(world_T_dhbase),
      dhflange_T_tool_(dhflange_T_tool),
      dhbase_T_world_(world_T_dhbase.inverse()),
      tool_T_dhflange_(dhflange_T_tool.inverse()),
      lower_(lower_limit),
      upper_(upper_limit) {}

Pose UrIk::flange_in_dh_base(const Vec6& q) const {
  const auto link = [&q](int j, double d, double a, Twist alpha) {
    return dh_link(std::cos(q[j]), std::sin(q[j]), d, a, alpha);
  };
  return link(0, dh_.d1, 0.0, kPlusHalfPi) * link(1, 0.0, dh_.a2, kZero) * link(2, 0.0, dh_.a3, kZero) *
         link(3, dh_.d4, 0.0, kPlusHalfPi) * link(4, dh_.d5, 0.0, kMinusHalfPi) * link(5, dh_.d6, 0.0, kZero);
}

Pose UrIk::forward(const Vec6& q) const {
  return world_T_dhbase_ * flange_in_dh_base(q) * dhflange_T_tool_;
}

int UrIk::solve_all(const Pose& world_T_tool, Solutions& out, double q6_hint) const {
  return solve_branches(world_T_tool, out, nullptr, q6_hint, -1);
}

int UrIk::solve_branches(const Pose& world_T_tool, Solutions& out, Branches* branches, double q6_hint,
                         int only_branch) const {
  // Each angle's cosine and sine come from the algebra that gives the angle (acos: c and the root
  // sqrt((1 - c)(1 + c)); atan2: its normalized arguments), so a branch costs two atan2 and no
  // sin/cos beyond q1's and q2's; the check of each branch reuses the links the solution built.
  if (!world_T_tool.matrix().allFinite()) return 0;
  const Pose T = dhbase_T_world_ * world_T_tool * tool_T_dhflange_;  // flange in DH base
  const Vec3 p = T.translation();
  const Mat3 R = T.linear();
  const Vec3 X = R.col(0), Y = R.col(1);
  const double d1 = dh_.d1, a2 = dh_.a2, a3 = dh_.a3, d4 = dh_.d4, d5 = dh_.d5, d6 = dh_.d6;
  // The tool origin in the flange frame: the check compares tool points (the world frame is rigid).
  const Vec3 tool_point = dhflange_T_tool_.translation();
  const Vec3 tool_goal = T * tool_point;

  // q1: the wrist centre (frame 5 origin) lies at distance d4 from the plane of the arm.
  const Vec3 p05 = p - d6 * R.col(2);
  const double radius = std::hypot(p05.x(), p05.y());
  double phi = 0.0;
  if (radius < 1e-12 || !clamped_acos(d4 / radius, phi)) return 0;
  const double psi = std::atan2(p05.y(), p05.x());
  const double q1_branches[2] = {psi + phi + M_PI_2, psi - phi + M_PI_2};

  int count = 0;
  for (int b1 = 0; b1 < 2; ++b1) {
    if (only_branch >= 0 && (only_branch >> 2) != b1) continue;
    const double q1 = q1_branches[b1];
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    const Pose T01 = dh_link(c1, s1, d1, 0.0, kPlusHalfPi);
    const Pose T10 = T01.inverse();
    // q5: the tool z axis against the shoulder-lift axis z1 = (s1, -c1, 0).
    double c5 = 0.0;
    if (!clamped_cos((p.x() * s1 - p.y() * c1 - d4) / d6, c5)) continue;
    const double acos5 = std::acos(c5), sin_acos5 = std::sqrt((1.0 - c5) * (1.0 + c5));
    for (int b5 = 0; b5 < 2; ++b5) {
      if (only_branch >= 0 && ((only_branch >> 1) & 1) != b5) continue;
      const double q5 = b5 == 0 ? acos5 : -acos5;
      const double s5 = b5 == 0 ? sin_acos5 : -sin_acos5;
      double q6 = q6_hint, s6 = std::sin(q6_hint), c6 = std::cos(q6_hint);
      if (std::abs(s5) > 1e-10) {
        const double y = -(Y.x() * s1 - Y.y() * c1) / s5, x = (X.x() * s1 - X.y() * c1) / s5;
        q6 = std::atan2(y, x);
        unit_direction(x, y, q6, c6, s6);
      }
      // The planar 2-link problem of joints 2 and 3 in frame 1.
      const Pose T46 = dh_link(c5, s5, d5, 0.0, kMinusHalfPi) * dh_link(c6, s6, d6, 0.0, kZero);
      const Pose T14 = T10 * T * T46.inverse();
      const Vec3 p13 = T14 * Vec3(0.0, -d4, 0.0);
      double c3 = 0.0;
      if (!clamped_cos((p13.head<2>().squaredNorm() - a2 * a2 - a3 * a3) / (2.0 * a2 * a3), c3)) continue;
      const double acos3 = std::acos(c3), sin_acos3 = std::sqrt((1.0 - c3) * (1.0 + c3));
      const double towards_wrist = std::atan2(p13.y(), p13.x());
      for (int b3 = 0; b3 < 2; ++b3) {
        if (only_branch >= 0 && (only_branch & 1) != b3) continue;
        const double q3 = b3 == 0 ? acos3 : -acos3;
        const double s3 = b3 == 0 ? sin_acos3 : -sin_acos3;
        const double q2 = towards_wrist - std::atan2(a3 * s3, a2 + a3 * c3);
        const double s2 = std::sin(q2), c2 = std::cos(q2);
        const Pose T13 = dh_link(c2, s2, 0.0, a2, kZero) * dh_link(c3, s3, 0.0, a3, kZero);
        const Pose T34 = T13.inverse() * T14;
        const double q4 = std::atan2(T34.matrix()(1, 0), T34.matrix()(0, 0));
        double c4 = 1.0, s4 = 0.0;
        unit_direction(T34.matrix()(0, 0), T34.matrix()(1, 0), q4, c4, s4);

        Vec6 q;
        q << q1, q2, q3, q4, q5, q6;
        bool in_limits = true;
        for (int j = 0; j < kArmDof && in_limits; ++j) {
          in_limits = shift_near(wrap_to_pi(q[j]), 0.0, lower_[j], upper_[j], q[j]);
        }
        if (!in_limits) continue;
        const Pose check = T01 * T13 * dh_link(c4, s4, d4, 0.0, kPlusHalfPi) * T46;  // the flange at q
        if ((check * tool_point - tool_goal).norm() > kVerifyTolerance ||
            rotation_error(check.linear(), R) > kVerifyTolerance)
          continue;
        bool duplicate = false;
        for (int k = 0; k < count && !duplicate; ++k) {
          duplicate = (out[k] - q).cwiseAbs().maxCoeff() < 1e-9;
        }
        if (duplicate) continue;
        if (branches != nullptr) (*branches)[count] = 4 * b1 + 2 * b5 + b3;
        out[count++] = q;
      }
    }
  }
  return count;
}

std::optional<Vec6> UrIk::solve_nearest(const Pose& world_T_tool, const Vec6& seed, const Vec6& weights,
                                        int* branch) const {
  Solutions solutions;
  Branches ids;
  const int n = solve_branches(world_T_tool, solutions, &ids, seed[5], -1);
  std::optional<Vec6> best;
  double best_cost = INFINITY;
  for (int k = 0; k < n; ++k) {
    Vec6 q = solutions[k];
    bool ok = true;
    for (int j = 0; j < kArmDof && ok; ++j) ok = shift_near(q[j], seed[j], lower_[j], upper_[j], q[j]);
    if (!ok) continue;
    const double cost = (weights.array() * (q - seed).array().square()).sum();
    if (cost < best_cost) {
      best_cost = cost;
      best = q;
      if (branch != nullptr) *branch = ids[k];
    }
  }
  return best;
}

bool UrIk::shift_towards(Vec6& q, const Vec6& seed) const {
  for (int j = 0; j < kArmDof; ++j) {
    if (!shift_near(q[j], seed[j], lower_[j], upper_[j], q[j])) return false;
  }
  return true;
}

std::optional<Vec6> UrIk::solve_in_branch(const Pose& world_T_tool, int branch, const Vec6& seed) const {
  if (branch < 0 || branch >= kMaxSolutions) return std::nullopt;
  Solutions solutions;
  if (solve_branches(world_T_tool, solutions, nullptr, seed[5], branch) == 0) return std::nullopt;
  Vec6 q = solutions[0];
  if (!shift_towards(q, seed)) return std::nullopt;
  return q;
}

}  // namespace seqspa
