// Micro-benchmarks of the robot model's hot calls: FK, Jacobian, analytic IK; and the baseline the
// analytic IK replaces, Pinocchio damped-least-squares IK (CLIK) from a nearby seed.
#include <benchmark/benchmark.h>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include <algorithm>
#include <random>

#include "seqspa/robot_model.hpp"

using namespace seqspa;

namespace {

const RobotModel& robot() {
  static const RobotModel model(SEQSPA_TEST_URDF);
  return model;
}

// 256 seeded random configurations and their tool poses.
struct Problems {
  std::vector<Vec6> q;
  std::vector<Pose> pose;
};
const Problems& problems() {
  static const Problems p = [] {
    Problems out;
    RobotWorkspace ws = robot().make_workspace();
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    for (int i = 0; i < 256; ++i) {
      Vec6 q;
      for (int j = 0; j < 6; ++j) q[j] = u(rng);
      out.q.push_back(q);
      out.pose.push_back(robot().tool_pose(q, ws));
    }
    return out;
  }();
  return p;
}

double p90(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[static_cast<std::size_t>(0.9 * (s.size() - 1))];
}

void BM_ToolPose(benchmark::State& state) {
  RobotWorkspace ws = robot().make_workspace();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot().tool_pose(problems().q[i++ & 255], ws));
  }
}

void BM_AllLinkFrames(benchmark::State& state) {
  RobotWorkspace ws = robot().make_workspace();
  std::size_t i = 0;
  for (auto _ : state) {
    robot().forward_kinematics(problems().q[i++ & 255], ws);
    benchmark::DoNotOptimize(ws.data.oMf.back());
  }
}

void BM_ToolJacobian(benchmark::State& state) {
  RobotWorkspace ws = robot().make_workspace();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot().frame_jacobian(problems().q[i++ & 255], robot().tool_frame(), ws));
  }
}

void BM_AnalyticIkAllBranches(benchmark::State& state) {
  UrIk::Solutions sols;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot().ik().solve_all(problems().pose[i++ & 255], sols));
  }
}

void BM_AnalyticIkNearestSeed(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 255;
    const Vec6 seed = problems().q[k] + Vec6::Constant(0.2);
    benchmark::DoNotOptimize(robot().ik().solve_nearest(problems().pose[k], seed));
  }
}

// One self-collision pair's hull distance (GJK), at the pair of the forearm and wrist 2 (the nearest
// pair in most poses), and the same pair's exact mesh distance (BVH traversal), for comparison.
std::size_t forearm_wrist_2() {
  const auto& self = robot().self_collision();
  for (std::size_t p = 0; p < self.pairs().size(); ++p) {
    if (self.bodies()[self.pairs()[p].near].name == "forearm_link" && self.bodies()[self.pairs()[p].far].name == "wrist_2_link")
      return p;
  }
  return 0;
}

void BM_SelfPairHullDistance(benchmark::State& state) {
  RobotWorkspace ws = robot().make_workspace();
  const std::size_t pair = forearm_wrist_2();
  std::size_t i = 0;
  for (auto _ : state) {
    pinocchio::forwardKinematics(robot().model(), ws.data, problems().q[i++ & 255]);
    benchmark::DoNotOptimize(robot().self_collision().hull_distance(ws.data, pair));
  }
}

void BM_SelfPairGapBound(benchmark::State& state) {
  RobotWorkspace ws = robot().make_workspace();
  const std::size_t pair = forearm_wrist_2();
  std::size_t i = 0;
  for (auto _ : state) {
    pinocchio::forwardKinematics(robot().model(), ws.data, problems().q[i++ & 255]);
    benchmark::DoNotOptimize(robot().self_collision().gap_bound(ws.data, pair, 1.0));
  }
}

void BM_SelfPairMeshDistance(benchmark::State& state) {
  RobotWorkspace ws = robot().make_workspace();
  const std::size_t pair = forearm_wrist_2();
  std::size_t i = 0;
  for (auto _ : state) {
    pinocchio::forwardKinematics(robot().model(), ws.data, problems().q[i++ & 255]);
    benchmark::DoNotOptimize(robot().self_collision().exact_distance(ws.data, robot().collision_geometry(), pair));
  }
}

// Baseline: Pinocchio CLIK (damped least squares on the SE3 log error), seed 0.2 rad from the answer,
// stop at 1e-9 error (the analytic IK's accuracy) or 200 iterations.
void BM_BaselinePinocchioDlsIk(benchmark::State& state) {
  const auto& model = robot().model();
  pinocchio::Data data(model);
  pinocchio::Data::Matrix6x J(6, model.nv);
  std::size_t i = 0;
  int failures = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 255;
    Eigen::VectorXd q = problems().q[k] + Vec6::Constant(0.2);
    const pinocchio::SE3 goal(problems().pose[k].linear(), problems().pose[k].translation());
    bool converged = false;
    for (int it = 0; it < 200; ++it) {
      pinocchio::forwardKinematics(model, data, q);
      const pinocchio::SE3& current = pinocchio::updateFramePlacement(model, data, robot().tool_frame());
      const Vec6 err = pinocchio::log6(current.actInv(goal)).toVector();
      if (err.norm() < 1e-9) {
        converged = true;
        break;
      }
      J.setZero();
      pinocchio::computeFrameJacobian(model, data, q, robot().tool_frame(), pinocchio::LOCAL, J);
      const Mat6 JJt = J * J.transpose() + 1e-6 * Mat6::Identity();
      q += J.transpose() * JJt.ldlt().solve(err);
    }
    failures += converged ? 0 : 1;
    benchmark::DoNotOptimize(q);
  }
  state.counters["failures"] = failures;
}

}  // namespace

#define SEQSPA_BENCH(fn)                                       \
  BENCHMARK(fn)                                                \
      ->Unit(benchmark::kMicrosecond)                          \
      ->Repetitions(15)                                        \
      ->ComputeStatistics("p90", p90)                          \
      ->ReportAggregatesOnly(true)

SEQSPA_BENCH(BM_ToolPose);
SEQSPA_BENCH(BM_AllLinkFrames);
SEQSPA_BENCH(BM_ToolJacobian);
SEQSPA_BENCH(BM_AnalyticIkAllBranches);
SEQSPA_BENCH(BM_AnalyticIkNearestSeed);
SEQSPA_BENCH(BM_BaselinePinocchioDlsIk);
SEQSPA_BENCH(BM_SelfPairHullDistance);
SEQSPA_BENCH(BM_SelfPairGapBound);
SEQSPA_BENCH(BM_SelfPairMeshDistance);

BENCHMARK_MAIN();
