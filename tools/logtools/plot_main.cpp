// juggler-plot: PNG figures of a logged run: per joint desired vs actual position and velocity and their
// differences (like the seed's figure 7), torques against the profile's limits, ball heights with catches,
// releases and drops marked, and the IIWA_STATUS loop period histograms.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "daemon/common/robot_description.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/logtools/figure.hpp"
#include "tools/logtools/metadata.hpp"
#include "tools/logtools/run_data.hpp"

namespace fs = std::filesystem;
using namespace juggler::plot;

namespace {

//! Marks catch / release / drop events as vertical lines on an axes.
void mark_events(Axes& ax, const juggler::tools::RunData& run) {
  for (const auto& e : run.events) {
    if (e.type == "CATCH") ax.vline({e.t_s, color::kGreen, "catch", true});
    if (e.type == "RELEASE") ax.vline({e.t_s, color::kPurple, "release", true});
    if (e.type == "DROP") ax.vline({e.t_s, color::kRed, "drop", false});
  }
}

std::vector<double> diff(const std::vector<double>& a, const std::vector<double>& b, double scale) {
  std::vector<double> d(std::min(a.size(), b.size()));
  for (size_t i = 0; i < d.size(); ++i) d[i] = scale * (a[i] - b[i]);
  return d;
}

Bars histogram(const std::vector<double>& v, double lo, double hi, int bins, const cv::Scalar& c,
               std::string label) {
  Bars b;
  b.color = c;
  b.label = std::move(label);
  b.counts.assign(static_cast<size_t>(bins), 0.0);
  for (int i = 0; i <= bins; ++i) b.edges.push_back(lo + (hi - lo) * i / bins);
  for (double x : v) {
    const int k = static_cast<int>((x - lo) / (hi - lo) * bins);
    b.counts[static_cast<size_t>(std::clamp(k, 0, bins - 1))] += 1;
  }
  return b;
}

std::vector<double> deltas_ms(const std::vector<double>& t_s) {
  std::vector<double> d;
  for (size_t i = 1; i < t_s.size(); ++i) d.push_back(1e3 * (t_s[i] - t_s[i - 1]));
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-plot: PNG figures of a logged run into DIR: joints.png (desired vs actual position and "
      "velocity,\n"
      "and differences, per joint), torques.png (against the profile's limits), balls.png (heights with "
      "catch,\n"
      "release, drop), loop_period.png (IIWA_STATUS period histograms)."};
  std::string log_path, out_dir = ".", robot = "iiwa7", profile = "manufacturer", msgs_dir;
  app.add_option("LOG", log_path, "lcm-logger file")->required();
  app.add_option("--out", out_dir, "output directory (created)");
  app.add_option("--robot", robot, "robot for the torque limits (iiwa7, iiwa14 or a YAML path)");
  app.add_option("--profile", profile, "limit profile (manufacturer or seed)");
  app.add_option("--msgs-dir", msgs_dir, "directory of .lcm type definitions");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto description = juggler::load_robot(robot, profile);
    const auto reg = juggler::tools::registry_for_log(log_path, msgs_dir);
    std::cerr << "juggler-plot: reading " << log_path << "\n";
    const auto run = juggler::tools::load_run(log_path, reg);
    if (!run.damage.empty())
      std::cerr << "juggler-plot: WARNING: damaged log: " << run.damage << "; plotting the readable part\n";
    if (run.t_s.empty() && run.balls.empty()) {
      if (!run.damage.empty()) return 3;  // damaged, and nothing plottable is left
      throw std::runtime_error("log " + log_path + " has no IIWA_STATUS and no BALL_TRUTH to plot");
    }
    fs::create_directories(out_dir);
    std::vector<std::string> written;

    if (!run.t_s.empty()) {
      Figure joints(7, 4, 1800, 2000,
                    "Desired vs actual per joint (IIWA_STATUS): " + fs::path(log_path).filename().string());
      for (int j = 0; j < 7; ++j) {
        const std::string jn = "joint " + std::to_string(j + 1);
        const auto qd_des = juggler::tools::derivative(run.t_s, run.q_cmd[j]);
        Axes& p = joints.at(j, 0);
        p.title = jn + " position";
        p.ylabel = "rad";
        p.add({run.t_s, run.q_cmd[j], color::kOrange, "desired", 2, false});
        p.add({run.t_s, run.q[j], color::kBlue, "actual", 1, false});
        Axes& pe = joints.at(j, 1);
        pe.title = jn + " position actual - desired";
        pe.ylabel = "mrad";
        pe.add({run.t_s, diff(run.q[j], run.q_cmd[j], 1e3), color::kPurple, "", 1, false});
        Axes& v = joints.at(j, 2);
        v.title = jn + " velocity";
        v.ylabel = "rad/s";
        v.add({run.t_s, qd_des, color::kOrange, "desired (d/dt commanded)", 2, false});
        v.add({run.t_s, run.qd[j], color::kBlue, "actual (estimated)", 1, false});
        Axes& ve = joints.at(j, 3);
        ve.title = jn + " velocity actual - desired";
        ve.ylabel = "rad/s";
        ve.add({run.t_s, diff(run.qd[j], qd_des, 1.0), color::kPurple, "", 1, false});
        if (j == 6)
          for (int c = 0; c < 4; ++c) joints.at(j, c).xlabel = "robot time [s]";
      }
      joints.save((fs::path(out_dir) / "joints.png").string());
      written.push_back("joints.png");

      Figure torques(
          4, 2, 1600, 1400,
          "Joint torques against the " + description.profile.name + " limits (" + description.model + ")");
      for (int j = 0; j < 7; ++j) {
        Axes& a = torques.at(j / 2, j % 2);
        const double lim = description.profile.torque_nm[j];
        a.title = "joint " + std::to_string(j + 1) + " torque (limit " +
                  std::to_string(static_cast<int>(lim)) + " Nm)";
        a.ylabel = "Nm";
        a.xlabel = j >= 5 ? "robot time [s]" : "";
        a.add({run.t_s, run.tau_cmd[j], color::kOrange, "commanded", 1, false});
        a.add({run.t_s, run.tau_meas[j], color::kBlue, "measured", 1, false});
        a.hline({lim, color::kRed, "limit", true});
        a.hline({-lim, color::kRed, "", true});
      }
      // Last panel: the worst use of the limit per joint over the run.
      Axes& u = torques.at(3, 1);
      u.title = "peak |measured torque| / limit per joint";
      u.xlabel = "joint";
      Bars use;
      use.color = color::kBlue;
      use.gap = 0.2;
      for (int j = 0; j < 7; ++j) {
        double peak = 0;
        for (double t : run.tau_meas[j]) peak = std::max(peak, std::abs(t));
        use.edges.push_back(j + 0.6);
        use.counts.push_back(peak / description.profile.torque_nm[j]);
      }
      use.edges.push_back(7.6);
      u.bars(use);
      u.hline({1.0, color::kRed, "limit", true});
      u.set_xlim(0.5, 7.5);
      torques.save((fs::path(out_dir) / "torques.png").string());
      written.push_back("torques.png");

      Figure period(1, 2, 1600, 600, "IIWA_STATUS loop period");
      const auto du = deltas_ms(run.t_s), dw = deltas_ms(run.arrival_s);
      auto hi_of = [](std::vector<double> v) {
        if (v.empty()) return 2.0;
        std::sort(v.begin(), v.end());
        return std::max(
            1e-3,
            1.2 * v[std::min(v.size() - 1, static_cast<size_t>(0.999 * static_cast<double>(v.size())))]);
      };
      auto max_of = [](const std::vector<double>& v) {
        return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
      };
      Axes& h1 = period.at(0, 0);
      h1.title = "robot clock: utime deltas (max " + std::to_string(max_of(du)).substr(0, 6) + " ms)";
      h1.xlabel = "period [ms]";
      h1.ylabel = "count";
      h1.bars(histogram(du, 0, hi_of(du), 59, color::kBlue, "utime"));
      Axes& h2 = period.at(0, 1);
      h2.title =
          "wall clock: arrival deltas at the logger (max " + std::to_string(max_of(dw)).substr(0, 6) + " ms)";
      h2.xlabel = "period [ms] (99.9th percentile x 1.2 shown; longer ones in the last bin)";
      h2.ylabel = "count";
      h2.bars(histogram(dw, 0, hi_of(dw), 59, color::kOrange, "arrival"));
      period.save((fs::path(out_dir) / "loop_period.png").string());
      written.push_back("loop_period.png");
    }

    if (!run.balls.empty()) {
      int catches = 0, drops = 0;
      for (const auto& e : run.events) catches += e.type == "CATCH", drops += e.type == "DROP";
      Figure balls(1, 1, 1600, 600,
                   "Ball heights (BALL_TRUTH): " + std::to_string(catches) + " catches, " +
                       std::to_string(drops) + " drops");
      Axes& a = balls.at(0, 0);
      a.xlabel = "robot time [s]";
      a.ylabel = "height of the ball centre [m]";
      const cv::Scalar palette[] = {color::kBlue, color::kOrange, color::kBlack, color::kGray,
                                    cv::Scalar(0, 160, 160)};
      int k = 0;
      for (const auto& [id, s] : run.balls)
        a.add({s.t_s, s.z_m, palette[k++ % 5], "ball " + std::to_string(id), 2, false});
      mark_events(a, run);
      balls.save((fs::path(out_dir) / "balls.png").string());
      written.push_back("balls.png");
    }
    for (const auto& w : written) std::cout << (fs::path(out_dir) / w).string() << "\n";
    if (!run.damage.empty()) return 3;
  } catch (const juggler::lcmtypes::LogUnreadable& e) {
    std::cerr << "juggler-plot: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "juggler-plot: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
