#include <gtest/gtest.h>

#include <cmath>

#include "seqspa/grasp_stages.hpp"
#include "seqspa/planner.hpp"
#include "test_planner_requests.hpp"
#include "test_robot.hpp"

using namespace seqspa;
using seqspa::test::deterministic_settings;
using seqspa::test::robot;
using seqspa::test::simple_request;

namespace {

// The grasp 0.1 m below the pregrasp along its approach axis (z), as the grasp database places it.
GraspStages stages_for(const PlanRequest& request, std::vector<Obstacle> boxes) {
  GraspStages s;
  for (const Pose& pregrasp : request.pregrasps) {
    Pose grasp = pregrasp;
    grasp.translation() += 0.1 * pregrasp.linear().col(2);
    s.grasps.push_back(grasp);
    s.backoff_m.push_back(0.1);
  }
  s.boxes = std::move(boxes);
  return s;
}

Obstacle box_at(const Vec3& center) {
  Obstacle box;
  box.half_extents = Vec3::Constant(0.05);
  box.motion = BodyMotion::fixed(center);
  return box;
}

}  // namespace

TEST(GraspStages, TheGoalsApproachCloseAndLiftOnTheTurningTarget) {
  const PlanRequest request = simple_request(1);
  GraspStages s = stages_for(request, {box_at(Vec3(3.0, 3.0, 3.0))});
  s.yaw_rate = 0.4;
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix();
  const double t_end = 2.0;
  std::vector<double> times;
  std::vector<Pose> goals;
  grasp_stage_goals(s, 0, request.pregrasps[0], request.target.motion, R, 0.5, t_end, times, goals);
  const double total = s.approach_time_s + s.close_time_s + s.lift_time_s;
  ASSERT_EQ(times.size(), static_cast<std::size_t>(std::ceil((total + 1e-9) / s.step_s)));
  const auto X_O = [&](double t) {
    Pose X = Pose::Identity();
    X.linear() = Eigen::AngleAxisd(0.7 + s.yaw_rate * (t - 0.5), Vec3::UnitZ()).toRotationMatrix();
    X.translation() = request.target.motion.position(t);
    return X;
  };
  // APPROACH starts at the pregrasp and has moved backoff_m along its axis by its end; CLOSE holds the grasp
  EXPECT_TRUE(goals[0].isApprox(X_O(t_end) * request.pregrasps[0], 1e-12));
  const std::size_t closing = static_cast<std::size_t>(std::lround(s.approach_time_s / s.step_s)) + 1;
  EXPECT_TRUE(goals[closing].isApprox(X_O(times[closing]) * s.grasps[0], 1e-12));
  const Pose halfway = X_O(times[5]) * request.pregrasps[0];
  EXPECT_NEAR((goals[5].translation() - halfway.translation()).dot(halfway.linear().col(2)), 0.05, 1e-12);
  // LIFT rises from the grasp at the end of CLOSE, to lift_height_m at its end
  const Pose lift_start = X_O(t_end + s.approach_time_s + s.close_time_s) * s.grasps[0];
  EXPECT_TRUE(goals.back().linear().isApprox(lift_start.linear(), 1e-12));
  EXPECT_NEAR(goals.back().translation().z() - lift_start.translation().z(), s.lift_height_m, 1e-9);
  EXPECT_NEAR((goals.back().translation() - lift_start.translation()).head<2>().norm(), 0.0, 1e-12);
}

TEST(GraspStages, ACandidateWhoseLiftHitsABoxIsNotOptimized) {
  PlannerSettings settings = deterministic_settings();
  settings.stage_retries = 0;  // no later meeting tried (see the next test)
  const Planner planner(robot(), settings);
  PlanRequest request = simple_request(1);
  request.stages = stages_for(request, {box_at(Vec3(3.0, 3.0, 3.0))});  // far away: nothing to hit
  const PlanResult free = planner.plan(request);
  ASSERT_EQ(free.best, 0) << to_string(free.candidates[0].status);
  EXPECT_GT(free.candidates[0].stage_check_time_s, 0.0);
  // a box where the lift ends
  std::vector<double> times;
  std::vector<Pose> goals;
  grasp_stage_goals(request.stages, 0, request.pregrasps[0], request.target.motion, request.target.rotation,
                    request.t_now, free.candidates[0].arrival_time, times, goals);
  request.stages.boxes = {box_at(goals.back().translation() + Vec3(0.0, 0.0, 0.05))};
  const PlanResult blocked = planner.plan(request);
  const Candidate& c = blocked.candidates[0];
  EXPECT_EQ(c.status, PlanStatus::StageCollision);
  EXPECT_EQ(blocked.best, -1);
  EXPECT_EQ(c.iterations, 0);
  EXPECT_EQ(c.trajectory.points().cols(), 0);
  EXPECT_EQ(c.arrival_time, free.candidates[0].arrival_time);
  // no boxes: the check is off
  request.stages.boxes.clear();
  EXPECT_EQ(planner.plan(request).candidates[0].stage_check_time_s, 0.0);
}

TEST(GraspStages, ABlockedMeetingIsSearchedAgainLater) {
  // A box that the lift after the first meeting hits and that moves away: a later meeting is clear.
  const Planner planner(robot(), deterministic_settings());
  PlanRequest request = simple_request(1);
  request.stages = stages_for(request, {box_at(Vec3(3.0, 3.0, 3.0))});
  const PlanResult free = planner.plan(request);
  ASSERT_EQ(free.best, 0);
  const double first = free.candidates[0].arrival_time;
  std::vector<double> times;
  std::vector<Pose> goals;
  grasp_stage_goals(request.stages, 0, request.pregrasps[0], request.target.motion, request.target.rotation,
                    request.t_now, first, times, goals);
  const Vec3 top = goals.back().translation() + Vec3(0.0, 0.0, 0.05);
  // there until the first approach ends, then 1 m up within 0.3 s (a cubic at rest at both ends, so
  // its linear head and tail hold still)
  Eigen::Matrix<double, 4, 3> away;
  away.row(0) = away.row(1) = top.transpose();
  away.row(2) = away.row(3) = (top + Vec3(0.0, 0.0, 1.0)).transpose();
  Obstacle leaving = box_at(top);
  leaving.motion = BodyMotion(away, first + 0.5, 0.3);
  request.stages.boxes = {leaving};
  const PlanResult moved = planner.plan(request);
  ASSERT_EQ(moved.best, 0) << to_string(moved.candidates[0].status);
  EXPECT_GT(moved.candidates[0].arrival_time, first + 0.29);  // at least one retry step later
  // with the retries off, the same request has no plan
  PlannerSettings no_retry = deterministic_settings();
  no_retry.stage_retries = 0;
  EXPECT_EQ(Planner(robot(), no_retry).plan(request).best, -1);
}

TEST(GraspStages, BadStagesThrowNamingTheField) {
  const Planner planner(robot(), deterministic_settings());
  const PlanRequest good = [] {
    PlanRequest r = simple_request(2);
    r.stages = stages_for(r, {box_at(Vec3(3.0, 3.0, 3.0))});
    return r;
  }();
  const auto message = [&](const auto& spoil) {
    PlanRequest r = good;
    spoil(r.stages);
    try {
      planner.plan(r);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](GraspStages& s) { s.backoff_m.pop_back(); }).find("backoff_m"), std::string::npos);
  EXPECT_NE(message([](GraspStages& s) { s.step_s = 0.0; }).find("step_s"), std::string::npos);
  EXPECT_NE(message([](GraspStages& s) { s.step_s = 1e-6; }).find("step_s"), std::string::npos);
  EXPECT_NE(message([](GraspStages& s) { s.margin_m = NAN; }).find("margin_m"), std::string::npos);
  EXPECT_NE(message([](GraspStages& s) { s.yaw_rate = INFINITY; }).find("yaw_rate"), std::string::npos);
  EXPECT_NE(message([](GraspStages& s) { s.boxes[0].half_extents.x() = -1.0; }).find("grasp_stages.boxes"), std::string::npos);
}
