// juggler-bench-planner: re-planning after random release perturbations (velocity sigma 2 %, position
// sigma 5 mm). Prints solve-time median / p99, the share solved, and the 1 kHz limit check of every
// accepted plan (violations must be zero). --json: one JSON object on stdout.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "daemon/common/stats.hpp"
#include "daemon/planner/feasibility.hpp"
#include "daemon/planner/planner_config.hpp"

using namespace juggler;
using namespace juggler::planner;

namespace {
using juggler::stats::percentile;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-bench-planner: re-planning after perturbed releases"};
  std::string robot = "iiwa7", profile = "manufacturer", config = default_planner_config(), contact;
  int trials = 1000, balls = 0;
  unsigned seed = 1;
  double apex = 0, dwell = 0, sigma_v = 0.02, sigma_p = 0.005;
  bool json = false;
  app.add_option("--robot", robot, "iiwa7 | iiwa14");
  app.add_option("--profile", profile, "manufacturer | seed");
  std::string gripper = "wsg50";
  app.add_option("--gripper", gripper, "gripper profile: wsg50 | seed | ideal");
  app.add_option("--config", config, "planner configuration");
  app.add_option("--contact", contact, "windows | instant (default: the configuration's)");
  app.add_option("--trials", trials, "perturbed releases");
  app.add_option("--balls", balls, "pattern balls (default: the configuration's)");
  app.add_option("--apex", apex,
                 "[m] pattern apex (default: the configuration's, or 80 % of the envelope if infeasible)");
  app.add_option("--dwell", dwell, "[s] pattern dwell");
  app.add_option("--sigma-v", sigma_v, "relative velocity noise (per axis, share of the speed)");
  app.add_option("--sigma-p", sigma_p, "[m] position noise per axis");
  app.add_option("--seed", seed, "random seed");
  app.add_flag("--json", json, "one JSON object on stdout");
  CLI11_PARSE(app, argc, argv);
  try {
    PlannerConfig cfg;
    load_planner_config(config, &cfg, nullptr, profile);
    apply_contact_flag(&cfg, contact);
    const auto desc = load_robot(robot, profile, gripper);
    Planner pl(desc, cfg);
    PatternSpec spec = cfg.pattern;
    if (balls > 0) spec.balls = balls;
    if (apex > 0) spec.apex_m = apex;
    if (dwell > 0) spec.dwell_s = dwell;
    std::string err = pl.set_pattern(spec);
    std::string note;
    if (!err.empty() && dwell <= 0) {  // as the planner process: the feasible dwell with the most room
      const auto ch = choose_dwell(pl, spec, 0.02);
      if (ch.ok) {
        spec = ch.spec;
        err.clear();
        note = "configured dwell infeasible; dwell " + std::to_string(spec.dwell_s).substr(0, 5) +
               " s chosen for room";
      }
    }
    if (!err.empty() && apex <= 0) {
      // the configured pattern is beyond this robot/profile: take 80 % of the envelope's apex
      EnvelopeOptions eo;
      eo.apex_step_m = 0.05;
      auto e = search_pattern(pl, spec.balls, eo);
      if (!e.exists)
        throw std::runtime_error("no feasible " + std::to_string(spec.balls) + "-ball pattern: " + err);
      double D = e.dwell_s;
      spec.apex_m = std::max(0.05, 0.8 * e.apex_m);
      if (!feasible_apex(pl, spec.balls, spec.apex_m, eo, &D)) spec.apex_m = e.apex_m;
      spec.dwell_s = D;
      err = pl.set_pattern(spec);
      note = "configured pattern infeasible here; using 80 % of the envelope";
    }
    if (!err.empty()) throw std::runtime_error("pattern infeasible: " + err);
    // as the planner process: the throws aim at the middle of what the re-plans absorb
    if (pl.centre_aim(cfg.aim_centre_max_m, 0.02).empty() && pl.aim_offset().norm() > 0)
      note += (note.empty() ? "" : "; ") + std::string("aim point ") +
              std::to_string(1e3 * pl.aim_offset().x()).substr(0, 5) + " " +
              std::to_string(1e3 * pl.aim_offset().y()).substr(0, 5) + " mm from the catch point";
    const Nominal& n = pl.nominal();
    // the plan in force: the nominal tail from a release at t = 0
    const Plan current = n.tail;
    const double tr = 0.0;
    const double t_throw = tr + n.empty_s - n.flight_s;  // release of the ball caught next
    const double t_catch_nom = tr + n.empty_s;
    const double t_meas = std::max(tr, t_throw) + 0.5 * n.w_release_s + 0.01;
    const double t_splice = t_meas + 0.01;
    std::mt19937 rng(seed);
    std::normal_distribution<double> nd(0, 1);
    LimitChecker& checker = pl.checker();
    std::vector<double> times, solved_times;
    int solved = 0, nlopt = 0, violations = 0, plans_with_violations = 0;
    double min_floor = INFINITY, max_track = 0, max_splice = 0, max_catch_err = 0, min_margin_v = 1,
           min_margin_a = 1, min_margin_t = 1;
    std::string first_violation;
    std::map<std::string, int> reasons;
    for (int k = 0; k < trials; ++k) {
      BallFlight ball{n.p_throw, n.ballistic.v_throw, t_throw};
      const double sp = n.ballistic.v_throw.norm();
      for (int i = 0; i < 3; ++i) {
        ball.p0(i) += sigma_p * nd(rng);
        ball.v0(i) += sigma_v * sp * nd(rng);
      }
      // the planner sees the state measured after the release, predicted forward
      const BallFlight measured{ball.position(t_meas), ball.velocity(t_meas), t_meas};
      ReplanRequest rq;
      rq.t_splice_s = t_splice;
      rq.state = current.sample(t_splice, 2);
      rq.ball = measured;
      rq.t_catch_nominal_s = t_catch_nom;
      rq.t_release_s = t_catch_nom + spec.dwell_s;
      // as the planner process: the ball just thrown kept clear of (one ball: this one, leaving from the
      // grasp point with its perturbed velocity; several: the next one, on the nominal flight)
      rq.has_released = true;
      rq.released =
          t_throw == tr ? BallFlight{n.p_throw, ball.v0, tr} : BallFlight{n.p_throw, n.ballistic.v_throw, tr};
      rq.t_released_s = tr;
      const auto r = pl.replan(rq);
      times.push_back(r.solve_ms);
      if (!r.ok) {
        std::string key = r.why.substr(0, r.why.find(" ("));
        ++reasons[key];
        continue;
      }
      ++solved;
      solved_times.push_back(r.solve_ms);
      nlopt += r.used_nlopt;
      const auto rep = checker.check(r.plan);
      violations += rep.violations;
      if (!rep.ok()) {
        ++plans_with_violations;
        if (first_violation.empty()) first_violation = rep.first_violation;
      }
      max_track = std::max(max_track, rep.max_tracking_error_m);
      min_floor = std::min(min_floor, rep.min_floor_clearance_m);
      min_margin_v = std::min(min_margin_v, rep.margin_velocity);
      min_margin_a = std::min(min_margin_a, rep.margin_acceleration);
      min_margin_t = std::min(min_margin_t, rep.margin_torque);
      const auto a = current.sample(t_splice, 2), b = r.plan.sample(t_splice, 2);
      max_splice = std::max({max_splice, (a.q - b.q).cwiseAbs().maxCoeff(),
                             (a.qd - b.qd).cwiseAbs().maxCoeff(), (a.qdd - b.qdd).cwiseAbs().maxCoeff()});
      const auto qc = r.plan.sample(r.t_catch_s, 0).q;
      max_catch_err = std::max(max_catch_err, (pl.arm().position(qc) - ball.position(r.t_catch_s)).norm());
    }
    const double p50 = percentile(times, 0.5), p99 = percentile(times, 0.99), pmax = percentile(times, 1.0);
    nlohmann::json out{
        {"robot", desc.name},
        {"profile", profile},
        {"contact", cfg.contact == ContactModel::Instant ? "instant" : "windows"},
        {"pattern",
         {{"balls", spec.balls}, {"apex_m", spec.apex_m}, {"dwell_s", spec.dwell_s}, {"beat_s", n.beat_s}}},
        {"note", note},
        {"trials", trials},
        {"solved", solved},
        {"solved_share", trials ? double(solved) / trials : 0.0},
        {"solve_ms_p50", p50},
        {"solve_ms_p99", p99},
        {"solve_ms_max", pmax},
        {"solved_ms_p50", percentile(solved_times, 0.5)},
        {"solved_ms_p99", percentile(solved_times, 0.99)},
        {"target_ms_p50", 1.0},
        {"target_ms_p99", 5.0},
        {"nlopt_share", solved ? double(nlopt) / solved : 0.0},
        {"check_rate_hz", 1000},
        {"violations", violations},
        {"plans_with_violations", plans_with_violations},
        {"first_violation", first_violation},
        {"max_tracking_error_m", max_track},
        {"min_floor_clearance_m", min_floor},
        {"max_splice_jump", max_splice},
        {"max_catch_error_m", max_catch_err},
        {"min_margin_velocity", min_margin_v},
        {"min_margin_acceleration", min_margin_a},
        {"min_margin_torque", min_margin_t},
        {"unsolved_reasons", reasons}};
    if (json) {
      std::cout << out.dump() << std::endl;
    } else {
      std::printf(
          "re-planning bench: %s %s, contact %s, %d ball(s) apex %.2f m dwell %.3f s beat %.3f s %s\n",
          desc.name.c_str(), profile.c_str(), out["contact"].get<std::string>().c_str(), spec.balls,
          spec.apex_m, spec.dwell_s, n.beat_s, note.c_str());
      std::printf("%-34s %s\n", "metric", "value");
      std::printf("%-34s %d\n", "trials", trials);
      std::printf("%-34s %.1f %%\n", "solved", 100.0 * solved / std::max(1, trials));
      std::printf("%-34s %.3f (target <= 1)\n", "solve ms median", p50);
      std::printf("%-34s %.3f (target <= 5)\n", "solve ms p99", p99);
      std::printf("%-34s %.3f\n", "solve ms max", pmax);
      std::printf("%-34s %.3f / %.3f\n", "solved plans only: median / p99", percentile(solved_times, 0.5),
                  percentile(solved_times, 0.99));
      std::printf("%-34s %.1f %% (%s)\n", "plans whose hull limits needed repair",
                  100.0 * nlopt / std::max(1, solved),
                  cfg.traj.solver == HullSolver::Slsqp ? "NLopt SLSQP" : "QP");
      std::printf("%-34s %d (in %d plans) %s\n", "1 kHz limit violations", violations, plans_with_violations,
                  first_violation.c_str());
      std::printf("%-34s %.2e m\n", "max grasp-ball tracking error", max_track);
      if (cfg.floor_clearance_m < 0)
        std::printf("%-34s %.3f m (not enforced: margins.floor_clearance_m)\n",
                    "min floor clearance of the arm", min_floor);
      else
        std::printf("%-34s %.3f m (enforced: >= %.3f m)\n", "min floor clearance of the arm", min_floor,
                    cfg.floor_clearance_m);
      std::printf("%-34s %.2e\n", "max jump at the splice", max_splice);
      std::printf("%-34s %.2e m\n", "max catch-point error", max_catch_err);
      std::printf("%-34s v %.3f  a %.3f  tau %.3f\n", "min margins (1 - |x|/limit)", min_margin_v,
                  min_margin_a, min_margin_t);
      for (const auto& [why, count] : reasons) std::printf("  unsolved %4d: %s\n", count, why.c_str());
    }
    return violations == 0 ? 0 : 2;
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "juggler-bench-planner: %s\n", ex.what());
    return 1;
  }
}
