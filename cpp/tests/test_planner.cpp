#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "seqspa/planner.hpp"
#include "test_planner_requests.hpp"
#include "test_robot.hpp"

using namespace seqspa;
using seqspa::test::robot;
using seqspa::test::home;
using seqspa::test::deterministic_settings;
using seqspa::test::kPregraspHeight;
using seqspa::test::simple_request;
using seqspa::test::top_pregrasp;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

template <typename Derived>
bool same_bits(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      if (!same_bits(a(i, j), b(i, j))) return false;
  return true;
}

}  // namespace

TEST(Planner, ASlowTargetOnALineGivesAValidTrajectoryEndingAtThePregrasp) {
  const Planner planner(robot(), deterministic_settings());
  const PlanRequest request = simple_request();
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.candidates.size(), 1u);
  const Candidate& c = result.candidates[0];
  ASSERT_EQ(c.status, PlanStatus::Ok) << to_string(c.status);
  EXPECT_EQ(result.best, 0);
  ASSERT_TRUE(c.intersection.found);
  const double T = c.intersection.duration;
  EXPECT_GE(T, planner.settings().intersection_t_min_s - 1e-9);
  EXPECT_LE(T, planner.settings().intersection_t_max_s + 1e-9);
  EXPECT_NEAR(c.trajectory.duration(), T, 1e-9);
  EXPECT_NEAR(c.arrival_time, request.t_now + T, 1e-12);

  // Starts at the request's start state.
  const JointState s0 = c.trajectory.evaluate(0.0);
  EXPECT_LT((s0.q - request.start.q).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(s0.qd.cwiseAbs().maxCoeff(), 1e-7);

  // Ends at the pregrasp of the target's predicted position at the meeting time, computed here
  // independently, moving with the target.
  Pose world_T_object = Pose::Identity();
  world_T_object.translation() = request.target.motion.position(request.t_now + T);
  const Pose pregrasp = world_T_object * request.pregrasps[0];
  RobotWorkspace ws = robot().make_workspace();
  const JointState end = c.trajectory.evaluate(T);
  const Pose reached = robot().tool_pose(end.q, ws);
  EXPECT_LT((reached.translation() - pregrasp.translation()).norm(), 0.005);
  EXPECT_LT(Eigen::AngleAxisd(reached.linear().transpose() * pregrasp.linear()).angle(), 0.035);
  const Vec3 tool_velocity = (robot().frame_jacobian(end.q, robot().tool_frame(), ws) * end.qd).head<3>();
  EXPECT_LT((tool_velocity - request.target.motion.velocity(request.t_now + T)).norm(), 0.01);

  // Within the planning limits (the validation tolerance) on a dense grid.
  const PlannerSettings& s = planner.settings();
  for (int k = 0; k <= 400; ++k) {
    const JointState st = c.trajectory.evaluate(T * k / 400.0);
    EXPECT_LE(st.qd.cwiseAbs().maxCoeff(), s.limit_tolerance * s.max_velocity);
    EXPECT_LE(st.qdd.cwiseAbs().maxCoeff(), s.limit_tolerance * s.max_acceleration);
    EXPECT_TRUE((st.q.array() >= robot().limits().lower.array()).all());
    EXPECT_TRUE((st.q.array() <= robot().limits().upper.array()).all());
  }
  // No obstacles: the initial min-jerk spline is already valid and is kept without iterations.
  EXPECT_EQ(c.iterations, 0);
  EXPECT_TRUE(std::isfinite(c.cost.total));

  // Without that shortcut, L-BFGS runs and also gives a valid trajectory.
  PlannerSettings optimize_always = deterministic_settings();
  optimize_always.accept_valid_initial = false;
  const Candidate o = Planner(robot(), optimize_always).plan(request).candidates[0];
  EXPECT_EQ(o.status, PlanStatus::Ok) << to_string(o.status);
  EXPECT_GT(o.iterations, 0);
  EXPECT_LE(o.cost.smoothness, c.cost.smoothness + 1e-12);  // smoothing can only lower the jerk cost
}

TEST(Planner, AnObstacleOverlappingTheStartConfigurationGivesStartInCollision) {
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = simple_request(2);
  RobotWorkspace ws = robot().make_workspace();
  robot().forward_kinematics(home(), ws);
  Obstacle box;  // around the elbow
  box.half_extents = Vec3::Constant(0.05);
  box.motion = BodyMotion::fixed(ws.data.oMi[3].translation());
  request.obstacles.push_back(box);
  ASSERT_TRUE(planner.in_collision(home(), 0.0, request.obstacles, 0.0, ws));
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.candidates.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(result.candidates[k].status, PlanStatus::StartInCollision);
    EXPECT_EQ(result.candidates[k].pregrasp_index, k);
  }
  EXPECT_EQ(result.best, -1);
}

TEST(Planner, InvalidRequestsThrowNamingTheField) {
  const Planner planner(robot(), deterministic_settings());
  const auto expect_error = [&](const PlanRequest& r, const std::string& field) {
    try {
      planner.plan(r);
      ADD_FAILURE() << "expected seqspa::Error naming " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  PlanRequest r = simple_request();
  r.start.q[2] = std::nan("");
  expect_error(r, "start.q");
  r = simple_request();
  r.start.qd[0] = INFINITY;
  expect_error(r, "start.qd");
  r = simple_request();
  r.start.q[2] = 4.0;  // elbow beyond +-pi
  expect_error(r, "start.q[2]");
  r = simple_request();
  r.t_now = std::nan("");
  expect_error(r, "t_now");
  r = simple_request();
  r.pregrasps.clear();
  expect_error(r, "pregrasps");
  r = simple_request();
  r.pregrasps[0].translation().x() = std::nan("");
  expect_error(r, "pregrasps[0]");
  r = simple_request();
  r.target.rotation *= 2.0;
  expect_error(r, "target.rotation");
  r = simple_request();
  Obstacle bad;
  bad.half_extents[1] = -0.1;
  r.obstacles.push_back(bad);
  expect_error(r, "obstacles[0]");
}

TEST(Planner, BadSettingsThrow) {
  PlannerSettings s = deterministic_settings();
  s.threads = 0;
  EXPECT_THROW(Planner(robot(), s), Error);
  s = deterministic_settings();
  s.intersection_t_max_s = 0.1;  // below t_min
  EXPECT_THROW(Planner(robot(), s), Error);
  s = deterministic_settings();
  s.max_velocity = 0.0;
  EXPECT_THROW(Planner(robot(), s), Error);
  s = deterministic_settings();
  s.collision_weight = -1.0;
  EXPECT_THROW(Planner(robot(), s), Error);
  s = deterministic_settings();
  s.min_segments = 3;
  EXPECT_THROW(Planner(robot(), s), Error);
}

TEST(Planner, TwoThreadsGiveTheSameResultAsOneBitForBit) {
  PlannerSettings one = deterministic_settings(), two = deterministic_settings();
  one.plan_all = two.plan_all = true;  // every candidate optimized (lazy mode: see the next test)
  two.threads = 2;
  const Planner serial(robot(), one), parallel(robot(), two);
  PlanRequest request = simple_request(4);
  // An obstacle away from the arm's path, so that the collision term is evaluated too.
  Obstacle post;
  post.half_extents = Vec3(0.03, 0.03, 0.2);
  post.motion = BodyMotion::fixed(Vec3(-0.45, -0.3, 0.2));
  request.obstacles.push_back(post);
  const PlanResult a = serial.plan(request), b = parallel.plan(request);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  EXPECT_EQ(a.best, b.best);
  int ok = 0;
  for (std::size_t k = 0; k < a.candidates.size(); ++k) {
    const Candidate &ca = a.candidates[k], &cb = b.candidates[k];
    EXPECT_EQ(ca.status, cb.status) << k;
    EXPECT_EQ(ca.pregrasp_index, cb.pregrasp_index);
    EXPECT_EQ(ca.iterations, cb.iterations) << k;
    EXPECT_EQ(ca.evaluations, cb.evaluations) << k;
    EXPECT_TRUE(same_bits(ca.arrival_time, cb.arrival_time)) << k;
    EXPECT_TRUE(same_bits(ca.cost.total, cb.cost.total)) << k;
    EXPECT_TRUE(same_bits(ca.intersection.q_goal, cb.intersection.q_goal)) << k;
    EXPECT_TRUE(same_bits(ca.trajectory.points(), cb.trajectory.points())) << k;
    ok += ca.status == PlanStatus::Ok;
  }
  EXPECT_GE(ok, 1) << "the comparison should cover at least one optimized trajectory";
}

TEST(Planner, APregraspFarOutOfReachGivesNoIntersection) {
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = simple_request(2);
  Eigen::Matrix<double, 2, 3> line;
  line.row(0) = Vec3(3.0, 0.0, 0.1).transpose();
  line.row(1) = Vec3(3.3, 0.0, 0.1).transpose();
  request.target.motion = BodyMotion(line, 0.0, 10.0);
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.candidates.size(), 2u);
  for (const Candidate& c : result.candidates) {
    EXPECT_EQ(c.status, PlanStatus::NoIntersection) << to_string(c.status);
    EXPECT_FALSE(c.intersection.found);
    EXPECT_GT(c.intersection.samples, 0);
  }
  EXPECT_EQ(result.best, -1);
}

TEST(Planner, TheBestCandidateIsTheEarliestValidArrival) {
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = simple_request(3);
  // The middle pregrasp is out of reach (far above the target).
  request.pregrasps[1] = top_pregrasp(2.5);
  const PlanResult result = planner.plan(request);
  ASSERT_EQ(result.candidates.size(), 3u);
  EXPECT_EQ(result.candidates[1].status, PlanStatus::NoIntersection);
  ASSERT_GE(result.best, 0);
  const Candidate& best = result.candidates[static_cast<std::size_t>(result.best)];
  EXPECT_EQ(best.status, PlanStatus::Ok);
  for (const Candidate& c : result.candidates) {
    if (c.status == PlanStatus::Ok) {
      EXPECT_LE(best.arrival_time, c.arrival_time + 0.05);
    }
  }
  for (std::size_t k = 0; k < result.candidates.size(); ++k) EXPECT_EQ(result.candidates[k].pregrasp_index, k);
}

TEST(Planner, SkippingCandidatesThatCannotWinKeepsTheWinnerBitForBit) {
  PlannerSettings all = deterministic_settings();
  all.plan_all = true;
  PlanRequest request = simple_request(6);
  Obstacle post;
  post.half_extents = Vec3(0.03, 0.03, 0.2);
  post.motion = BodyMotion::fixed(Vec3(-0.45, -0.3, 0.2));
  request.obstacles.push_back(post);
  const PlanResult reference = Planner(robot(), all).plan(request);
  ASSERT_GE(reference.best, 0);
  for (const int threads : {1, 2}) {
    PlannerSettings lazy = deterministic_settings();
    lazy.threads = threads;
    const PlanResult result = Planner(robot(), lazy).plan(request);
    ASSERT_EQ(result.best, reference.best) << threads << " threads";
    const auto best = static_cast<std::size_t>(result.best);
    EXPECT_TRUE(same_bits(result.candidates[best].trajectory.points(), reference.candidates[best].trajectory.points()));
    int skipped = 0;
    for (std::size_t k = 0; k < result.candidates.size(); ++k) {
      const Candidate &c = result.candidates[k], &r = reference.candidates[k];
      EXPECT_EQ(c.intersection.found, r.intersection.found) << k;
      if (c.status == PlanStatus::NotPlanned) {
        ++skipped;
        EXPECT_EQ(c.trajectory.points().cols(), 0) << k;
        EXPECT_EQ(c.iterations, 0) << k;
        // a skipped candidate could not have won: later than the winner, or later in the request
        EXPECT_TRUE(r.status != PlanStatus::Ok || r.arrival_time > result.candidates[best].arrival_time + 0.05 ||
                    k > best) << k;
      } else {
        EXPECT_EQ(c.status, r.status) << k;  // optimized candidates give the plan_all outcome
      }
    }
    if (threads == 1) EXPECT_GE(skipped, 1) << "the request should let the planner skip some candidates";
  }
}

TEST(Planner, AStartInsideAnObstaclesClearanceIsOffsetForThatObstacleOnly) {
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = simple_request(2);
  CollisionWorkspace cws(robot());
  EXPECT_FALSE(planner.offset_start_clearance(request, cws).has_value());
  RobotWorkspace ws = robot().make_workspace();
  robot().forward_kinematics(home(), ws);
  Obstacle far;  // well away from the arm
  far.motion = BodyMotion::fixed(Vec3(1.5, 1.5, 0.0));
  Obstacle near;  // beside the elbow: no overlap of the OBBs, but inside the 0.05 m clearance
  near.half_extents = Vec3::Constant(0.03);
  near.motion = BodyMotion::fixed(ws.data.oMi[3].translation() + Vec3(0.0, 0.0, -0.16));
  request.obstacles = {far, near};
  ASSERT_FALSE(planner.in_collision(home(), 0.0, request.obstacles, 0.0, ws));
  Vec6 g;
  ASSERT_GT(collision_cost(robot(), cws, home(), 0.0, request.obstacles, g), 0.0);
  const std::optional<PlanRequest> offset = planner.offset_start_clearance(request, cws);
  ASSERT_TRUE(offset.has_value());
  EXPECT_EQ(offset->obstacles[0].distance_offset_m, 0.0);
  EXPECT_EQ(offset->obstacles[0].gripper_distance_offset_m, 0.0);
  EXPECT_GT(offset->obstacles[1].distance_offset_m + offset->obstacles[1].gripper_distance_offset_m, 0.0);
  EXPECT_EQ(collision_cost(robot(), cws, home(), 0.0, offset->obstacles, g), 0.0);
  // Offsets are only ever raised: the same configuration again changes nothing.
  std::vector<Obstacle> again = offset->obstacles;
  EXPECT_FALSE(planner.offset_clearance_at(home(), 0.0, again, cws));
  EXPECT_EQ(again[1].distance_offset_m, offset->obstacles[1].distance_offset_m);
  // The caller's request is untouched, and the plan still validates against the real clearance.
  EXPECT_EQ(request.obstacles[1].distance_offset_m, 0.0);
  const PlanResult result = planner.plan(request);
  for (const Candidate& c : result.candidates) EXPECT_NE(c.status, PlanStatus::StartInCollision);
}

TEST(Planner, TheIntersectionPrefersABranchWhoseGoalIsClear) {
  const PlanRequest request = simple_request(1);
  const PlannerSettings s = deterministic_settings();
  RobotWorkspace ws = robot().make_workspace();
  const Intersection free = find_intersection(robot(), ws, request.start, request.t_now, request.target,
                                              request.pregrasps[0], s);
  ASSERT_TRUE(free.found);
  // Goals of the unchecked answer's branch (the target drifts slowly: they stay near its goal) are
  // Tight, those of every other branch Clear.
  const auto same_branch = [&](const Vec6& q) { return (q - free.q_goal).norm() < 0.5; };
  const GoalCheck prefer_other_branch = [&](const Vec6& q, double) {
    return same_branch(q) ? GoalClearance::Tight : GoalClearance::Clear;
  };
  const Intersection other = find_intersection(robot(), ws, request.start, request.t_now, request.target,
                                               request.pregrasps[0], s, prefer_other_branch);
  ASSERT_TRUE(other.found);
  EXPECT_FALSE(same_branch(other.q_goal));
  EXPECT_GE(other.score, free.score);  // the clear branch costs more than the nearest one
  // With nothing Clear, the best Tight goal is taken; with everything Blocked, there is none.
  const GoalCheck all_tight = [](const Vec6&, double) { return GoalClearance::Tight; };
  const Intersection tight = find_intersection(robot(), ws, request.start, request.t_now, request.target,
                                               request.pregrasps[0], s, all_tight);
  ASSERT_TRUE(tight.found);
  EXPECT_TRUE((tight.q_goal - free.q_goal).norm() < 1e-9);
  const GoalCheck all_blocked = [](const Vec6&, double) { return GoalClearance::Blocked; };
  EXPECT_FALSE(find_intersection(robot(), ws, request.start, request.t_now, request.target,
                                 request.pregrasps[0], s, all_blocked)
                   .found);
}

namespace {

// A small box just below the gripper at home (it points down there), `gap` (m) beyond the validation
// margin from the lowest of its OBBs.
Obstacle box_below_tool(double gap, const PlannerSettings& s) {
  RobotWorkspace ws = robot().make_workspace();
  robot().forward_kinematics(home(), ws);
  double lowest = INFINITY;
  Vec3 at = Vec3::Zero();
  for (const auto& body : robot().collision().obbs()) {
    if (!body.gripper) continue;
    const Obb link = body.box.transformed(Pose(ws.data.oMi[body.joint].toHomogeneousMatrix()));
    const double bottom = link.center.z() - (link.rotation.row(2).cwiseAbs() * link.half_extents).value();
    if (bottom < lowest) {
      lowest = bottom;
      at = link.center;
    }
  }
  Obstacle box;
  box.half_extents = Vec3::Constant(0.02);
  box.motion = BodyMotion::fixed(Vec3(at.x(), at.y(), lowest - s.validation_margin_m - gap - 0.02));
  return box;
}

}  // namespace

TEST(Planner, ValidationCertifiesGapsDownToTheMinimumBeyondTheMargin) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  RobotWorkspace ws = robot().make_workspace();
  PlanRequest request = simple_request(1);
  const PlanResult free_plan = planner.plan(request);
  ASSERT_GE(free_plan.best, 0);
  const Candidate& c = free_plan.candidates[static_cast<std::size_t>(free_plan.best)];
  // A box the trajectory never comes near, then one the start (at rest at home) keeps 3 mm from
  // beyond the margin (certified: more than validation_min_gap_m), then 0.5 mm (not certified).
  request.obstacles = {box_below_tool(0.5, s)};
  EXPECT_EQ(planner.validate(c.trajectory, request, c.intersection, ws), PlanStatus::Ok);
  request.obstacles = {box_below_tool(0.003, s)};
  EXPECT_GT(planner.clearance_bound(home(), 0.0, request.obstacles, ws), s.validation_min_gap_m);
  request.obstacles = {box_below_tool(0.0005, s)};
  EXPECT_EQ(planner.clearance_bound(home(), 0.0, request.obstacles, ws), -1.0);
  EXPECT_EQ(planner.validate(c.trajectory, request, c.intersection, ws), PlanStatus::Collision);
}

TEST(Planner, ValidationFindsABoxOnThePathNearItsEndAsWellAsMidway) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  RobotWorkspace ws = robot().make_workspace();
  PlanRequest request = simple_request(1);
  const PlanResult free_plan = planner.plan(request);
  ASSERT_GE(free_plan.best, 0);
  const Candidate& c = free_plan.candidates[static_cast<std::size_t>(free_plan.best)];
  const double duration = c.trajectory.duration();
  // a small box where the wrist's last joint passes at a fraction of the duration (the end stretch is
  // checked first)
  for (const double fraction : {0.2, 0.5, 0.8, 0.95}) {
    robot().forward_kinematics(c.trajectory.evaluate(fraction * duration).q, ws);
    Obstacle box;
    box.half_extents = Vec3::Constant(0.01);
    box.motion = BodyMotion::fixed(ws.data.oMi[kArmDof].translation());
    request.obstacles = {box};
    EXPECT_EQ(planner.validate(c.trajectory, request, c.intersection, ws), PlanStatus::Collision) << fraction;
  }
}

TEST(Planner, AGoalTightOnlyAtTheToolIsToolTightAndOneTheValidationRejectsIsToolBlocked) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  RobotWorkspace ws = robot().make_workspace();
  Obstacle near = box_below_tool(0.003, s);  // 3 mm under the gripper: inside its 10 mm clearance
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {near}, ws), GoalClearance::ToolTight);
  near.gripper_clearance_m = 0.001;  // ... not inside a 1 mm one
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {near}, ws), GoalClearance::Clear);
  // nearer than the validation certifies (its margin plus min gap): no trajectory ending here validates
  Obstacle touching = box_below_tool(0.5 * s.validation_min_gap_m, s);
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {touching}, ws), GoalClearance::ToolBlocked);
  EXPECT_LT(planner.clearance_bound(home(), 0.0, {touching}, ws), 0.0);  // as the validation sees it
  Obstacle through = box_below_tool(-0.03, s);  // 2.5 cm into the gripper's box
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {through}, ws), GoalClearance::ToolBlocked);
  through.ignore_gripper = true;  // the grasp target: the gripper may touch it
  EXPECT_NE(planner.goal_clearance(home(), 0.0, {through}, ws), GoalClearance::ToolBlocked);
  // beside the elbow (an arm body): Tight, a state another IK branch may avoid
  robot().forward_kinematics(home(), ws);
  Obstacle elbow;
  elbow.half_extents = Vec3::Constant(0.03);
  elbow.motion = BodyMotion::fixed(ws.data.oMi[3].translation() + Vec3(0.0, 0.0, -0.16));
  EXPECT_EQ(planner.goal_clearance(home(), 0.0, {elbow}, ws), GoalClearance::Tight);
}

TEST(Planner, TheBlendOfTwoGuessesKeepsTheControlPointsWithinTheLimits) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  const double dt = 0.1;
  ControlPoints base = ControlPoints::Zero(kArmDof, 20);
  for (Eigen::Index i = 0; i < base.cols(); ++i) base.col(i).setConstant(0.05 * static_cast<double>(i) * dt);
  ControlPoints other = base;
  other.col(10).array() += 0.5;  // a spike far beyond the acceleration limit
  const ControlPoints blend = planner.blend_within_limits(base, other, dt);
  double worst = 0.0;
  for (Eigen::Index i = 0; i + 2 < blend.cols(); ++i) {
    worst = std::max(worst, ((blend.col(i + 2) - 2.0 * blend.col(i + 1) + blend.col(i)) / (dt * dt)).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, s.max_acceleration + 1e-9);
  EXPECT_NEAR(worst, s.max_acceleration, 1e-9);  // the largest share that fits: the cap is met
  const double share = (blend(0, 10) - base(0, 10)) / 0.5;
  EXPECT_GT(share, 0.0);
  EXPECT_LT(share, 1.0);
  // a guess already within the limits is taken whole
  ControlPoints gentle = base;
  gentle.col(10).array() += 0.001;
  EXPECT_TRUE(planner.blend_within_limits(base, gentle, dt).isApprox(gentle));
}

TEST(Planner, TheApproachGuessKeepsTheEndsAndHoldsTheToolBackBeforeTheEnd) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  PlannerWorkspace pws(robot(), s);
  const PlanRequest request = simple_request(1);
  const Candidate c = planner.intersect(request, 0, pws);
  ASSERT_TRUE(c.intersection.found);
  const Intersection& hit = c.intersection;
  const int K = 30;
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots(kArmDof, K + 1);
  for (int m = 0; m <= K; ++m)
    for (int j = 0; j < kArmDof; ++j) knots(j, m) = hit.primitives[j].position(m * hit.duration / K);
  const auto held = planner.approach_knots(knots, hit, pws.robot);
  EXPECT_TRUE(held.col(0).isApprox(knots.col(0)));
  EXPECT_TRUE(held.col(K).isApprox(knots.col(K)));
  // at the bump's peak the tool is backed off along the pregrasp's approach axis (z), by about
  // approach_guess_backoff_m (a first-order step from the goal)
  const double peak = std::max(0.5, 1.0 - s.approach_guess_lead_s / hit.duration);
  const int m = static_cast<int>(std::lround(peak * K));
  const Vec3 moved = robot().tool_pose(held.col(m), pws.robot).translation() -
                     robot().tool_pose(knots.col(m), pws.robot).translation();
  const Vec3 approach = hit.pregrasp.linear().col(2);
  EXPECT_LT(moved.dot(approach), -0.5 * s.approach_guess_backoff_m);
  EXPECT_GT(moved.dot(approach), -1.5 * s.approach_guess_backoff_m);
}

TEST(Planner, AFinePassRunLaterGivesTheIntersectionOfOneRunAtOnce) {
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  PlannerWorkspace pws(robot(), s);
  PlanRequest request = simple_request(4);
  Obstacle post;
  post.half_extents = Vec3(0.03, 0.03, 0.2);
  post.motion = BodyMotion::fixed(Vec3(-0.45, -0.3, 0.2));
  request.obstacles.push_back(post);
  int moved = 0;
  for (std::size_t k = 0; k < request.pregrasps.size(); ++k) {
    const Candidate at_once = planner.intersect(request, k, pws);
    Candidate later = planner.intersect(request, k, pws, false);
    ASSERT_TRUE(at_once.intersection.found && later.intersection.found) << k;
    EXPECT_TRUE(at_once.intersection.refined);
    EXPECT_FALSE(later.intersection.refined);
    // the coarse meeting time lies within the fine pass's range of the refined one
    EXPECT_LE(std::abs(later.intersection.duration - at_once.intersection.duration),
              fine_steps(s) * s.intersection_step_s + 1e-9) << k;
    moved += later.intersection.duration != at_once.intersection.duration;
    planner.refine(request, later, pws);
    EXPECT_TRUE(later.intersection.refined);
    EXPECT_TRUE(same_bits(later.intersection.duration, at_once.intersection.duration)) << k;
    EXPECT_TRUE(same_bits(later.intersection.q_goal, at_once.intersection.q_goal)) << k;
    EXPECT_TRUE(same_bits(later.intersection.qd_goal, at_once.intersection.qd_goal)) << k;
    EXPECT_TRUE(same_bits(later.intersection.score, at_once.intersection.score)) << k;
    EXPECT_TRUE(same_bits(later.arrival_time, at_once.arrival_time)) << k;
    EXPECT_EQ(later.intersection.samples, at_once.intersection.samples) << k;
  }
  EXPECT_GE(moved, 1) << "the fine pass should move at least one meeting time";
}

TEST(Planner, TheGraspStageCheckFollowsTheNearestIkSolutionAtEveryPose) {
  // Tool poses along a joint-space sweep from home (small steps, then one jump), and a box that the
  // arm meets on the way: first_hit_along gives the time the nearest-solution walk does.
  const PlannerSettings s = deterministic_settings();
  const Planner planner(robot(), s);
  RobotWorkspace ws = robot().make_workspace();
  Vec6 far = home();
  far << 1.2, -1.2, 1.0, -1.4, -1.6, 0.5;
  std::vector<Pose> poses;
  std::vector<double> times;
  for (int k = 0; k <= 40; ++k) {
    const double u = k <= 30 ? k / 60.0 : 0.75 + (k - 30) / 100.0;  // a jump (0.26 in u) after k = 30
    poses.push_back(robot().tool_pose(home() + u * (far - home()), ws));
    times.push_back(0.05 * k);
  }
  const Vec6 probe = home() + 0.8 * (far - home());
  Obstacle box;
  box.half_extents = Vec3(0.05, 0.05, 0.05);
  box.motion = BodyMotion::fixed(robot().tool_pose(probe, ws).translation());
  const std::vector<Obstacle> obstacles{box};
  double expected = INFINITY;
  Vec6 q = home();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const std::optional<Vec6> next = robot().ik().solve_nearest(poses[k], q, Vec6::Ones());
    ASSERT_TRUE(next.has_value()) << k;
    q = *next;
    if (planner.in_collision(q, times[k], obstacles, 0.0, ws)) {
      expected = times[k];
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(expected));
  EXPECT_EQ(planner.first_hit_along(poses, times, home(), 0.0, obstacles, 0.0, ws), expected);
  EXPECT_EQ(planner.first_hit_along(poses, times, home(), expected + 1e-6, {}, 0.0, ws), INFINITY);
}

TEST(Planner, AReplanKeepsTheArrivalOfThePlanItReplacesWhenItCan) {
  PlannerSettings s = deterministic_settings();
  s.intersection_time_weight = 10.0;  // (a preferred meeting well after the earliest feasible one)
  const Planner planner(robot(), s);
  PlanRequest request = simple_request(1);
  const PlanResult free = planner.plan(request);
  ASSERT_EQ(free.best, 0);
  const double preferred = free.candidates[0].arrival_time;
  // a latest arrival before the preferred one: the meeting moves up to it, and the plan is valid
  request.target.latest_arrival = preferred - 0.3;
  const PlanResult kept = planner.plan(request);
  ASSERT_EQ(kept.best, 0) << to_string(kept.candidates[0].status);
  EXPECT_LE(kept.candidates[0].arrival_time, request.target.latest_arrival + 1e-9);
  EXPECT_GT(kept.candidates[0].intersection.score, free.candidates[0].intersection.score);
  // one that no meeting can keep changes nothing (every meeting is late alike)
  request.target.latest_arrival = request.t_now + 0.5 * s.intersection_t_min_s;
  const PlanResult none_kept = planner.plan(request);
  EXPECT_TRUE(same_bits(none_kept.candidates[0].arrival_time, preferred));
  EXPECT_TRUE(same_bits(none_kept.candidates[0].trajectory.points(), free.candidates[0].trajectory.points()));
  request.target.latest_arrival = std::nan("");
  EXPECT_THROW(planner.plan(request), Error);
}

TEST(Planner, ATargetAtRestIsMetWithTheGivenEndVelocity) {
  // METHOD 7.3's no-prediction case: the target held at its current pose, met with its measured
  // velocity; the trajectory ends at the pregrasp moving with it (validation checks the tool velocity).
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = simple_request(1);
  const Vec3 here = request.target.motion.position(request.t_now);
  request.target.motion = BodyMotion::fixed(here);
  request.target.end_velocity = Vec3(0.03, 0.0, 0.0);
  const PlanResult met = planner.plan(request);
  ASSERT_EQ(met.best, 0) << to_string(met.candidates[0].status);
  const Candidate& c = met.candidates[0];
  EXPECT_TRUE(c.intersection.pregrasp_velocity.isApprox(request.target.end_velocity, 1e-12));
  EXPECT_NEAR((c.intersection.pregrasp.translation() - here).norm(),
              (request.pregrasps[0].translation()).norm(), 1e-9);  // the pose does not move on
  RobotWorkspace ws = robot().make_workspace();
  const Mat6 J = robot().frame_jacobian(c.intersection.q_goal, robot().tool_frame(), ws);
  EXPECT_LT(((J * c.intersection.qd_goal).head<3>() - request.target.end_velocity).norm(), 1e-3);
  request.target.end_velocity = Vec3(NAN, 0.0, 0.0);  // partly NaN: refused
  EXPECT_THROW(planner.plan(request), Error);
}
