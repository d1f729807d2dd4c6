#include "seqspa/planner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <thread>
#include <utility>

namespace seqspa {

std::string to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Ok: return "ok";
    case PlanStatus::NoIntersection: return "no_intersection";
    case PlanStatus::StartInCollision: return "start_in_collision";
    case PlanStatus::Collision: return "collision";
    case PlanStatus::LimitViolation: return "limit_violation";
    case PlanStatus::TerminalMismatch: return "terminal_mismatch";
    case PlanStatus::NotPlanned: return "not_planned";
    case PlanStatus::StageCollision: return "stage_collision";
    case PlanStatus::SelfCollision: return "self_collision";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

Planner::Planner(const RobotModel& robot, const PlannerSettings& settings) : robot_(robot), settings_(settings) {
  check_planner_settings(settings_);
  for (const auto& body : robot_.collision().obbs()) {  // the link hulls that refine an OBB's gap
    const auto& hulls = robot_.self_collision().bodies();
    const auto it = std::find_if(hulls.begin(), hulls.end(), [&](const auto& h) { return h.name == body.body; });
    hull_of_body_.push_back(it != hulls.end() && it->hull ? static_cast<int>(it - hulls.begin()) : -1);
  }
  // Lever arms: joint k carries bodies on joints >= k; bound their reach by the chain's link lengths.
  const auto& model = robot_.model();
  lever_arm_.setZero();
  for (const auto& body : robot_.collision().obbs()) {
    const double body_reach = body.box.center.norm() + body.box.half_extents.norm();
    for (std::size_t k = 1; k <= body.joint && k <= static_cast<std::size_t>(kArmDof); ++k) {
      double chain = 0.0;
      for (std::size_t i = k + 1; i <= body.joint; ++i) chain += model.jointPlacements[i].translation().norm();
      lever_arm_[static_cast<Eigen::Index>(k - 1)] =
          std::max(lever_arm_[static_cast<Eigen::Index>(k - 1)], chain + body_reach);
    }
  }
}

void Planner::validate_request(const PlanRequest& r) const {
  require_finite(r.start.q, "start.q");
  require_finite(r.start.qd, "start.qd");
  require_finite(r.start.qdd, "start.qdd");
  const JointLimits& lim = robot_.limits();
  for (int j = 0; j < kArmDof; ++j) {
    if (r.start.q[j] < lim.lower[j] || r.start.q[j] > lim.upper[j]) {
      throw Error("start.q[" + std::to_string(j) + "] = " + std::to_string(r.start.q[j]) +
                  " is outside the joint limits [" + std::to_string(lim.lower[j]) + ", " +
                  std::to_string(lim.upper[j]) + "]");
    }
  }
  if (!std::isfinite(r.t_now)) throw Error("t_now must be finite");
  if (std::isnan(r.target.latest_arrival)) throw Error("target.latest_arrival must not be NaN (inf: none)");
  if (!r.target.end_velocity.allFinite() && !r.target.end_velocity.array().isNaN().all()) {
    throw Error("target.end_velocity must be finite, or NaN in every entry (the motion's velocity)");
  }
  require_finite(r.target.rotation, "target.rotation");
  if ((r.target.rotation.transpose() * r.target.rotation - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6) {
    throw Error("target.rotation must be a rotation matrix");
  }
  if (r.pregrasps.empty()) throw Error("pregrasps must not be empty");
  for (std::size_t k = 0; k < r.pregrasps.size(); ++k) {
    require_finite(r.pregrasps[k].matrix(), "pregrasps[" + std::to_string(k) + "]");
  }
  for (std::size_t k = 0; k < r.obstacles.size(); ++k) validate_obstacle(r.obstacles[k], k);
  validate_grasp_stages(r.stages, r.pregrasps.size());
}

Candidate Planner::plan_one(const PlanRequest& request, std::size_t index, PlannerWorkspace& ws) const {
  Candidate c = intersect(request, index, ws);
  if (!c.intersection.found) return c;
  refine(request, c, ws);
  if (!stages_blocked(request, c, ws) || meet_later(request, c, ws)) optimize(request, c, ws);
  return c;
}

Candidate Planner::intersect(const PlanRequest& request, std::size_t index, PlannerWorkspace& ws,
                             bool refine) const {
  const auto start_time = Clock::now();
  Candidate c;
  c.pregrasp_index = index;
  // Goals whose arm overlaps an obstacle at the meeting time cannot be planned to; goals inside the
  // optimizer's clearance keep a collision cost at the fixed end, so a clear branch is preferred.
  const GoalCheck goal_ok = [&](const Vec6& q, double t) { return goal_clearance(q, t, request.obstacles, ws.robot); };
  c.intersection = find_intersection(robot_, ws.robot, request.start, request.t_now, request.target,
                                     request.pregrasps[index], settings_, goal_ok, refine);
  c.intersection_time_s = seconds_since(start_time);
  c.solve_time_s = c.intersection_time_s;
  c.status = c.intersection.found ? PlanStatus::NotPlanned : PlanStatus::NoIntersection;
  if (c.intersection.found) c.arrival_time = request.t_now + c.intersection.duration;
  return c;
}

void Planner::refine(const PlanRequest& request, Candidate& c, PlannerWorkspace& ws) const {
  if (!c.intersection.found || c.intersection.refined) return;
  const auto start_time = Clock::now();
  const GoalCheck goal_ok = [&](const Vec6& q, double t) { return goal_clearance(q, t, request.obstacles, ws.robot); };
  refine_intersection(robot_, ws.robot, request.start, request.t_now, request.target,
                      request.pregrasps[c.pregrasp_index], settings_, goal_ok, c.intersection);
  c.intersection_time_s += seconds_since(start_time);
  c.solve_time_s = c.intersection_time_s;
  c.arrival_time = request.t_now + c.intersection.duration;
}

bool Planner::stages_blocked(const PlanRequest& request, Candidate& c, PlannerWorkspace& ws) const {
  if (!request.stages.active()) return false;
  refine(request, c, ws);
  const auto start_time = Clock::now();
  grasp_stage_goals(request.stages, c.pregrasp_index, request.pregrasps[c.pregrasp_index], request.target.motion,
                    request.target.rotation, request.t_now, c.arrival_time, ws.stage_times, ws.stage_goals);
  const bool hit = first_hit_along(ws.stage_goals, ws.stage_times, c.intersection.q_goal, c.arrival_time,
                                   request.stages.boxes, request.stages.margin_m, ws.robot, true) < INFINITY;
  c.stage_check_time_s += seconds_since(start_time);
  c.solve_time_s = c.intersection_time_s + c.stage_check_time_s;
  if (hit) c.status = PlanStatus::StageCollision;
  return hit;
}

bool Planner::meet_later(const PlanRequest& request, Candidate& c, PlannerWorkspace& ws,
                         const std::function<bool(const Candidate&)>& can_win) const {
  // the earliest feasible meeting from stage_retry_step_s after the blocked one (past the score's
  // minimum, the earliest meeting is also the best-scoring one, nearly always)
  PlannerSettings later = settings_;
  later.intersection_earliest = true;
  const GoalCheck goal_ok = [&](const Vec6& q, double t) { return goal_clearance(q, t, request.obstacles, ws.robot); };
  for (int attempt = 0; attempt < settings_.stage_retries; ++attempt) {
    later.intersection_t_min_s = c.intersection.duration + settings_.stage_retry_step_s;
    if (later.intersection_t_min_s > later.intersection_t_max_s) return false;
    const auto search_start = Clock::now();
    Intersection again = find_intersection(robot_, ws.robot, request.start, request.t_now, request.target,
                                           request.pregrasps[c.pregrasp_index], later, goal_ok, true);
    c.intersection_time_s += seconds_since(search_start);
    c.solve_time_s = c.intersection_time_s + c.stage_check_time_s;
    if (!again.found) return false;
    c.intersection = again;
    c.arrival_time = request.t_now + again.duration;
    if (can_win && !can_win(c)) return false;  // (still StageCollision: its meetings so far are blocked)
    if (!stages_blocked(request, c, ws)) return true;
  }
  return false;
}

void Planner::optimize(const PlanRequest& request, Candidate& c, PlannerWorkspace& ws, bool rescue) const {
  refine(request, c, ws);
  const auto start_time = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(c.intersection_time_s));
  const double earlier_work_s = rescue ? c.solve_time_s - c.intersection_time_s - c.stage_check_time_s : 0.0;
  const PlannerSettings& s = settings_;
  // the rescue's effort (PlannerSettings::rescue_max_iterations); the first run's otherwise
  const int max_iterations = rescue ? s.rescue_max_iterations : s.max_iterations;
  const bool collision_restart = rescue || s.collision_restart;
  const double feasibility_restart_factor = rescue ? s.rescue_feasibility_restart_factor : s.feasibility_restart_factor;
  const Intersection& hit = c.intersection;
  const int K = std::max(s.min_segments, static_cast<int>(std::ceil(hit.duration / s.segment_duration_s - 1e-9)));
  const double dt = hit.duration / K;
  Eigen::Matrix<double, kArmDof, Eigen::Dynamic> knots(kArmDof, K + 1);
  for (int m = 0; m <= K; ++m) {
    for (int j = 0; j < kArmDof; ++j) knots(j, m) = hit.primitives[j].position(m * dt);
  }
  JointState goal;
  goal.q = hit.q_goal;
  goal.qd = hit.qd_goal;
  goal.qdd = hit.qdd_goal;
  const ControlPoints plain = fit_bspline(knots, request.start, goal, dt);
  // A guess through other knots, blended toward the plain spline as far as the limits require.
  const auto guess_points = [&](const Eigen::Matrix<double, kArmDof, Eigen::Dynamic>& other) {
    return blend_within_limits(plain, fit_bspline(other, request.start, goal, dt), dt);
  };
  // The first guess: the min-jerk path (or, approach_guess_first, with its tool held back along the
  // approach axis before the end).
  const bool approach_first = s.approach_guess && s.approach_guess_first;
  const Eigen::Matrix<double, kArmDof, Eigen::Dynamic> first_knots =
      approach_first ? approach_knots(knots, hit, ws.robot) : knots;
  const ControlPoints initial = approach_first ? guess_points(first_knots) : plain;

  // A goal inside an obstacle's clearance keeps a collision cost at the fixed end that no spline can
  // remove: for this candidate, that obstacle's distances are offset as for the start.
  ws.obstacles = request.obstacles;
  offset_clearance_at(hit.q_goal, request.t_now + hit.duration, ws.obstacles, ws.collision);
  ws.cost.setup(request.start, hit.q_goal, hit.qd_goal, dt, K, request.t_now, &ws.obstacles);
  Eigen::VectorXd x = ws.cost.pack(initial, hit.qdd_goal);
  const Lbfgs::Objective objective = [&ws](const Eigen::VectorXd& v, Eigen::VectorXd& g) {
    return ws.cost.evaluate(v, g);
  };
  LbfgsOptions options;
  options.memory = s.lbfgs_memory;
  options.max_iterations = max_iterations;
  options.gradient_tolerance = s.gradient_tolerance;
  options.relative_decrease_tolerance = s.relative_decrease_tolerance;
  options.time_budget_s = s.time_budget_s > 0 ? std::max(1e-6, s.time_budget_s - seconds_since(start_time)) : 0.0;

  ControlPoints Q;
  if (s.accept_valid_initial && !rescue) {
    // The min-jerk spline already clear of every obstacle by its clearance and within the limits:
    // L-BFGS could only smooth it a little further; keep it if it validates.
    Eigen::VectorXd g;
    ws.cost.evaluate(x, g);
    const CostBreakdown& b = ws.cost.breakdown();
    c.evaluations = 1;
    if (b.collision == 0.0 && b.feasibility == 0.0 && b.joint_limits == 0.0) {
      ws.cost.unpack(x, Q);
      c.trajectory = UniformBspline(Q, dt);
      c.cost = b;
      c.stop = LbfgsStop::Iterations;  // zero iterations run
      const auto validate_start = Clock::now();
      c.status = validate(c.trajectory, request, hit, ws.robot);
      c.validation_time_s += seconds_since(validate_start);
      if (c.status == PlanStatus::Ok) {
        c.arrival_time = request.t_now + hit.duration;
        c.solve_time_s = seconds_since(start_time) + c.stage_check_time_s;
        return;
      }
      if (c.status == PlanStatus::SelfCollision) ws.cost.set_self_collision_weight(s.collision_weight);
    }
  }
  // L-BFGS from x, validated; once more with a raised weight when the result collides or breaks a limit.
  const auto descend = [&](Eigen::VectorXd& x) {
    ws.cost.set_collision_weight(s.collision_weight);
    ws.cost.set_feasibility_weight(s.feasibility_weight);
    if (s.time_budget_s > 0) options.time_budget_s = std::max(1e-6, s.time_budget_s - seconds_since(start_time));
    for (int attempt = 0; attempt < 2; ++attempt) {
      const auto optimize_start = Clock::now();
      const LbfgsOutcome out = ws.lbfgs.minimize(objective, x, options);
      c.stop = out.stop;
      c.iterations += out.iterations;
      c.evaluations += out.evaluations;
      ws.cost.unpack(x, Q);
      c.trajectory = UniformBspline(Q, dt);
      const auto validate_start = Clock::now();
      c.optimization_time_s += std::chrono::duration<double>(validate_start - optimize_start).count();
      c.status = validate(c.trajectory, request, hit, ws.robot);
      c.validation_time_s += seconds_since(validate_start);
      const double remaining = s.time_budget_s - seconds_since(start_time);
      if (attempt > 0 || (s.time_budget_s > 0 && remaining <= 0)) break;
      if (c.status == PlanStatus::Collision && collision_restart) {
        ws.cost.set_collision_weight(2.0 * s.collision_weight);  // EGO-style restart, once
      } else if (c.status == PlanStatus::SelfCollision && ws.cost.self_collision_weight() == 0.0) {
        ws.cost.set_self_collision_weight(s.collision_weight);  // the arm's own field, from now on
      } else if (c.status == PlanStatus::LimitViolation && feasibility_restart_factor > 1.0) {
        ws.cost.set_feasibility_weight(feasibility_restart_factor * s.feasibility_weight);
      } else {
        break;
      }
      if (s.time_budget_s > 0) options.time_budget_s = remaining;
    }
  };
  // The rescue of a collision starts from a path sampled around the obstacles: the guesses below
  // have been tried once already, and longer descents from them mostly end in the same minimum.
  bool sampled_ok = false;
  if (rescue && s.sampled_guess && c.status == PlanStatus::Collision) {
    if (const auto sampled = sampled_knots(request, hit, ws.obstacles, K, ws.robot)) {
      // (not blended toward the plain spline: the limits are the optimizer's to meet, near it it collides)
      Eigen::VectorXd x_sampled = ws.cost.pack(fit_bspline(*sampled, request.start, goal, dt), hit.qdd_goal);
      descend(x_sampled);
      sampled_ok = c.status == PlanStatus::Ok;
      if (sampled_ok) x = std::move(x_sampled);
    }
  }
  if (!sampled_ok) descend(x);
  const Eigen::VectorXd* reported = &x;
  Eigen::VectorXd x_first;
  const PlanStatus first_status = c.status;
  UniformBspline first_trajectory;
  const LbfgsStop first_stop = c.stop;
  // Local-minimum escapes, in order: the first guess plus a smooth bump that raises the arm at
  // mid-time, then the other of the plain and the approach-held guess.
  const std::pair<bool, bool> guesses[] = {{s.lifted_guess, false}, {s.approach_guess, true}};
  for (const auto& [enabled, other] : guesses) {
    const bool budget_left = s.time_budget_s <= 0 || seconds_since(start_time) < s.time_budget_s;
    if (c.status == PlanStatus::Ok || !enabled || !budget_left ||
        (first_status != PlanStatus::Collision && first_status != PlanStatus::LimitViolation &&
         first_status != PlanStatus::SelfCollision)) {
      continue;
    }
    if (x_first.size() == 0) {
      x_first = x;
      first_trajectory = c.trajectory;
    }
    // the other of the plain and the approach-held guess, or the lifted first guess
    const ControlPoints guess = !other          ? guess_points(lifted_knots(first_knots, hit))
                                : approach_first ? plain
                                                 : guess_points(approach_knots(knots, hit, ws.robot));
    x = ws.cost.pack(guess, hit.qdd_goal);
    descend(x);
  }
  if (c.status != PlanStatus::Ok && x_first.size() != 0) {  // report the first guess's result
    c.status = first_status;                                 // (with the work of all)
    c.trajectory = std::move(first_trajectory);
    c.stop = first_stop;
    reported = &x_first;
  }
  Eigen::VectorXd g;  // the cost terms of the reported spline (at the last weights used)
  ws.cost.evaluate(*reported, g);
  c.cost = ws.cost.breakdown();
  c.arrival_time = request.t_now + hit.duration;
  c.solve_time_s = seconds_since(start_time) + c.stage_check_time_s + earlier_work_s;
}

void Planner::rescue(const PlanRequest& request, std::vector<Candidate>& candidates, PlannerWorkspace& ws) const {
  if (settings_.rescue_max_iterations == 0 || settings_.rescue_candidates == 0) return;
  std::vector<std::size_t> failed;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const PlanStatus status = candidates[k].status;
    if (status == PlanStatus::Ok) return;  // a valid one: nothing to rescue
    if (status == PlanStatus::Collision || status == PlanStatus::SelfCollision ||
        status == PlanStatus::LimitViolation) {
      failed.push_back(k);
    }
  }
  std::sort(failed.begin(), failed.end(), [&](std::size_t a, std::size_t b) {
    const double ta = candidates[a].arrival_time, tb = candidates[b].arrival_time;
    return ta < tb || (ta == tb && a < b);
  });
  // In order of arrival, until the rest cannot win against a rescued one (as in the lazy pass).
  double earliest_ok = INFINITY;
  std::vector<std::pair<std::size_t, double>> valid;  // (k, arrival) of the rescued ones
  const auto cannot_win = [&](std::size_t k, double arrival) {
    if (arrival > earliest_ok + 0.05) return true;
    for (const auto& [w, arrival_w] : valid)
      if (w < k && arrival_w <= arrival) return true;
    return false;
  };
  if (failed.size() > static_cast<std::size_t>(settings_.rescue_candidates)) failed.resize(settings_.rescue_candidates);
  for (const std::size_t k : failed) {
    Candidate& c = candidates[k];
    if (cannot_win(k, c.arrival_time)) continue;
    optimize(request, c, ws, true);
    if (c.status != PlanStatus::Ok) continue;
    earliest_ok = std::min(earliest_ok, c.arrival_time);
    valid.emplace_back(k, c.arrival_time);
  }
}

std::unique_ptr<PlannerWorkspace> Planner::take_workspace() const {
  {
    const std::lock_guard<std::mutex> lock(pool_mutex_);
    if (!pool_.empty()) {
      std::unique_ptr<PlannerWorkspace> ws = std::move(pool_.back());
      pool_.pop_back();
      return ws;
    }
  }
  return std::make_unique<PlannerWorkspace>(robot_, settings_);
}

void Planner::give_workspace(std::unique_ptr<PlannerWorkspace> ws) const {
  const std::lock_guard<std::mutex> lock(pool_mutex_);
  pool_.push_back(std::move(ws));
}

PlanResult Planner::plan(const PlanRequest& given) const {
  validate_request(given);
  const auto start_time = Clock::now();
  std::unique_ptr<PlannerWorkspace> own = take_workspace();  // the calling thread's
  // A start inside an obstacle's clearance (by the sphere model) keeps a collision cost there that the
  // optimizer cannot remove (the start is fixed): for this plan no sphere may come closer to such an
  // obstacle than at the start, instead (validation is unchanged).
  const std::optional<PlanRequest> offset = offset_start_clearance(given, own->collision);
  const PlanRequest& request = offset ? *offset : given;
  PlanResult result;
  const std::size_t n = request.pregrasps.size();
  result.candidates.resize(n);
  if (in_collision(request.start.q, request.t_now, request.obstacles, 0.0, own->robot) ||
      self_touching(request.start.q, own->robot)) {
    for (std::size_t k = 0; k < n; ++k) {
      result.candidates[k].pregrasp_index = k;
      result.candidates[k].status = PlanStatus::StartInCollision;
    }
    give_workspace(std::move(own));
    result.wall_time_s = seconds_since(start_time);
    return result;
  }
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(settings_.threads), n);
  // Runs job(k, workspace) for k = 0..count-1 on the workers (the calling thread is one of them);
  // the workspaces come from the pool and go back to it.
  const auto parallel = [&](std::size_t count, const auto& job) {
    std::atomic<std::size_t> next{0};
    const auto work = [&](PlannerWorkspace& ws) {
      for (std::size_t k = next++; k < count; k = next++) job(k, ws);
    };
    std::vector<std::thread> pool;
    for (std::size_t w = 1; w < std::min(workers, count); ++w) {
      pool.emplace_back([&] {
        std::unique_ptr<PlannerWorkspace> ws = take_workspace();
        work(*ws);
        give_workspace(std::move(ws));
      });
    }
    work(*own);
    for (auto& thread : pool) thread.join();
  };
  if (settings_.plan_all) {
    parallel(n, [&](std::size_t k, PlannerWorkspace& ws) { result.candidates[k] = plan_one(request, k, ws); });
  } else {
    // The coarse meeting times first; a candidate's fine pass runs only when it is about to be optimized.
    parallel(n, [&](std::size_t k, PlannerWorkspace& ws) {
      result.candidates[k] = intersect(request, k, ws, false);
    });
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < n; ++k)
      if (result.candidates[k].intersection.found) order.push_back(k);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const double ta = result.candidates[a].arrival_time, tb = result.candidates[b].arrival_time;
      return ta < tb || (ta == tb && a < b);
    });
    // Candidate k, arriving at or after `arrival`, cannot win once a valid candidate is known that
    // arrives more than 0.05 s before it, or a valid w < k that arrives no later (if w misses the
    // 0.05 s window of the earliest valid arrival, so does k). Before its fine pass, k's arrival is
    // known to within the fine pass's range. Both conditions only grow stronger as results come in.
    std::mutex mutex;
    double earliest_ok = INFINITY;
    std::vector<std::pair<std::size_t, double>> valid;  // (k, arrival) of the valid candidates so far
    const auto cannot_win = [&](std::size_t k, double arrival) {
      if (arrival > earliest_ok + 0.05) return true;
      for (const auto& [w, arrival_w] : valid)
        if (w < k && arrival_w <= arrival) return true;
      return false;
    };
    const double coarse_slack = fine_steps(settings_) * settings_.intersection_step_s + 1e-9;
    std::vector<std::size_t> blocked;  // candidates whose first meeting's grasp stages are blocked
    // Optimizes candidate k and, when it is valid, records it for cannot_win.
    const auto optimize_candidate = [&](std::size_t k, Candidate& c, PlannerWorkspace& ws) {
      optimize(request, c, ws);
      if (c.status != PlanStatus::Ok) return;
      const std::lock_guard<std::mutex> lock(mutex);
      earliest_ok = std::min(earliest_ok, c.arrival_time);
      valid.emplace_back(k, c.arrival_time);
    };
    parallel(order.size(), [&](std::size_t position, PlannerWorkspace& ws) {
      const std::size_t k = order[position];
      Candidate& c = result.candidates[k];
      {
        const std::lock_guard<std::mutex> lock(mutex);
        if (cannot_win(k, c.arrival_time - (c.intersection.refined ? 0.0 : coarse_slack))) return;
      }
      refine(request, c, ws);
      {
        const std::lock_guard<std::mutex> lock(mutex);
        if (cannot_win(k, c.arrival_time)) return;
      }
      if (stages_blocked(request, c, ws)) {
        const std::lock_guard<std::mutex> lock(mutex);
        blocked.push_back(k);
        return;
      }
      optimize_candidate(k, c, ws);
    });
    // Then later meetings of the blocked ones (PlannerSettings::stage_retries), in order of arrival,
    // for those that can still win: a request that has a valid first meeting pays little for them.
    std::sort(blocked.begin(), blocked.end(), [&](std::size_t a, std::size_t b) {
      const double ta = result.candidates[a].arrival_time, tb = result.candidates[b].arrival_time;
      return ta < tb || (ta == tb && a < b);
    });
    parallel(blocked.size(), [&](std::size_t position, PlannerWorkspace& ws) {
      const std::size_t k = blocked[position];
      Candidate& c = result.candidates[k];
      const auto can_win = [&](const Candidate& moved) {
        const std::lock_guard<std::mutex> lock(mutex);
        return !cannot_win(k, moved.arrival_time);
      };
      if (meet_later(request, c, ws, can_win)) optimize_candidate(k, c, ws);
    });
  }
  rescue(request, result.candidates, *own);
  // The earliest valid arrival; within 0.05 s the earlier pregrasp in the request (lower f) wins.
  double earliest = INFINITY;
  for (const auto& c : result.candidates)
    if (c.status == PlanStatus::Ok) earliest = std::min(earliest, c.arrival_time);
  for (std::size_t k = 0; k < n; ++k) {
    if (result.candidates[k].status == PlanStatus::Ok && result.candidates[k].arrival_time <= earliest + 0.05) {
      result.best = static_cast<int>(k);
      break;
    }
  }
  give_workspace(std::move(own));
  result.wall_time_s = seconds_since(start_time);
  return result;
}

}  // namespace seqspa
