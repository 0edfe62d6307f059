// juggler-render: renders a logged run through MuJoCo offscreen (OSMesa) to an MP4 and a contact-sheet PNG,
// with time and catch count drawn on every frame. The arm follows IIWA_STATUS (measured), the fingers
// SCHUNK_WSG_STATUS, the balls BALL_TRUTH; the model is the simulator's MJCF (sim/model).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <juggler/ball_truth_t.hpp>
#include <juggler/iiwa_status_t.hpp>
#include <juggler/schunk_wsg_status_t.hpp>
#include <juggler/sim_event_t.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "daemon/common/gripper_driver.hpp"
#include "sim/model/sim_model.hpp"
#include "tools/lcmtypes/lcm_decode.hpp"
#include "tools/lcmtypes/log_reader.hpp"
#include "tools/render/offscreen.hpp"

namespace fs = std::filesystem;

namespace {

//! Samples of one quantity over the robot clock, read with sample-and-hold.
template <typename T>
struct Track {
  std::vector<int64_t> utime;
  std::vector<T> value;
  //! Newest sample at or before `u` (the first one before the track starts); nullptr when empty.
  const T* at(int64_t u) const {
    if (utime.empty()) return nullptr;
    auto it = std::upper_bound(utime.begin(), utime.end(), u);
    return &value[it == utime.begin() ? 0 : static_cast<size_t>(it - utime.begin() - 1)];
  }
};

struct Run {
  Track<std::array<double, 7>> q;
  Track<double> opening_mm;
  Track<juggler::ball_truth_t> balls;
  std::vector<std::pair<int64_t, int8_t>> events;  // (utime, type)
  int max_ball = 0;
  std::string damage;
};

Run read_run(const std::string& path) {
  Run run;
  juggler::lcmtypes::LogReader reader(path);
  while (const auto* ev = reader.next()) {
    if (ev->datalen < 8) continue;
    const int64_t fp = juggler::lcmtypes::read_fingerprint(ev->data, static_cast<size_t>(ev->datalen));
    if (fp == juggler::iiwa_status_t::getHash() && ev->channel == "IIWA_STATUS") {
      juggler::iiwa_status_t s;
      if (s.decode(ev->data, 0, ev->datalen) < 0 || s.num_joints != 7) continue;
      std::array<double, 7> q;
      std::copy(s.joint_position_measured.begin(), s.joint_position_measured.end(), q.begin());
      run.q.utime.push_back(s.utime);
      run.q.value.push_back(q);
    } else if (fp == juggler::schunk_wsg_status_t::getHash() && ev->channel == "SCHUNK_WSG_STATUS") {
      juggler::schunk_wsg_status_t w;
      if (w.decode(ev->data, 0, ev->datalen) < 0) continue;
      run.opening_mm.utime.push_back(w.utime);
      run.opening_mm.value.push_back(w.actual_position_mm);
    } else if (fp == juggler::ball_truth_t::getHash() && ev->channel == "BALL_TRUTH") {
      juggler::ball_truth_t b;
      if (b.decode(ev->data, 0, ev->datalen) < 0) continue;
      for (int id : b.id) run.max_ball = std::max(run.max_ball, id);
      run.balls.utime.push_back(b.utime);
      run.balls.value.push_back(std::move(b));
    } else if (fp == juggler::sim_event_t::getHash() && ev->channel == "SIM_EVENT") {
      juggler::sim_event_t e;
      if (e.decode(ev->data, 0, ev->datalen) < 0) continue;
      run.events.emplace_back(e.utime, e.type);
    }
  }
  run.damage = reader.damage_description();
  return run;
}

// The controller's --config in a run folder's commands.json (what the cell's gripper section says), "" when
// there is none (a log outside a run folder, or the sim cell's default).
std::string controller_config_of_run(const fs::path& dir) {
  std::ifstream in(dir / "commands.json");
  if (!in) return "";
  try {
    const auto cmds = nlohmann::json::parse(in);
    if (!cmds.contains("controller")) return "";
    const auto argv = cmds["controller"].get<std::vector<std::string>>();
    for (std::size_t i = 0; i + 1 < argv.size(); ++i)
      if (argv[i] == "--config") return argv[i + 1];
  } catch (const std::exception& e) {
    std::cerr << "juggler-render: " << (dir / "commands.json").string() << " unreadable (" << e.what()
              << ")\n";
  }
  return "";
}

int count_events(const Run& run, int8_t type, int64_t until) {
  int n = 0;
  for (const auto& [u, t] : run.events) n += (t == type && u <= until);
  return n;
}

void overlay(cv::Mat& img, const std::string& text) {
  cv::rectangle(img, {0, 0}, {img.cols, 30}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(img, text, {10, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-render: render a logged run through MuJoCo offscreen (OSMesa) to an MP4 and a contact-sheet "
      "PNG\n"
      "(FILE.mp4 and FILE.png), with time and catch count on every frame."};
  std::string log_path, out = "run.mp4", robot = "iiwa7";
  double fps = 30, speed = 1.0;
  int width = 640, height = 480;
  app.add_option("LOG", log_path, "lcm-logger file")->required();
  app.add_option("--out", out, "video file (.mp4); the contact sheet goes beside it as .png");
  app.add_option("--robot", robot, "robot description (iiwa7, iiwa14 or a YAML path)");
  app.add_option("--fps", fps, "frames per second of video")->check(CLI::Range(1.0, 120.0));
  app.add_option("--speed", speed, "robot seconds per video second")->check(CLI::PositiveNumber);
  app.add_option("--width", width, "frame width [px] (<= 640)")->check(CLI::Range(64, 640));
  app.add_option("--height", height, "frame height [px] (<= 480)")->check(CLI::Range(48, 480));
  std::string cell_config;
  app.add_option(
      "--cell-config", cell_config,
      "the cell file whose gripper section says how SCHUNK_WSG_STATUS reports the opening (default: the "
      "controller's --config in commands.json beside the log, else finger gap)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (cell_config.empty()) cell_config = controller_config_of_run(fs::path(log_path).parent_path());
    juggler::GripperDriverConfig wsg;  // finger gap unless the cell's driver reports base separation
    if (!cell_config.empty())
      wsg = juggler::load_gripper_driver_config(juggler::ConfigNode::load_file(cell_config)["gripper"]);
    Run run = read_run(log_path);
    for (double& mm : run.opening_mm.value) mm = wsg.to_gap_mm(mm);
    if (!run.damage.empty())
      std::cerr << "juggler-render: WARNING: " << run.damage << "; rendering the readable part\n";
    if (run.q.utime.empty()) throw std::runtime_error("log " + log_path + " has no IIWA_STATUS to render");
    const auto description = juggler::load_robot(robot, "manufacturer");
    juggler::sim::ModelOptions options;
    options.balls.count = run.max_ball + 1;
    const auto model = juggler::sim::build_model(description, options);
    const auto index = juggler::sim::index_model(model.get(), options.balls.count);
    juggler::sim::DataPtr data(mj_makeData(model.get()));
    juggler::render::OffscreenRenderer renderer(model.get(), width, height);
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FREE;
    cam.lookat[0] = 0.25, cam.lookat[1] = 0.0, cam.lookat[2] = 0.8;
    cam.distance = 2.3;
    cam.azimuth = 150;
    cam.elevation = -10;

    const int64_t t0 = run.q.utime.front(), t1 = run.q.utime.back();
    const int frames = std::max(1, static_cast<int>(1e-6 * static_cast<double>(t1 - t0) / speed * fps) + 1);
    if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path());
    cv::VideoWriter video(out, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(width, height));
    if (!video.isOpened())
      throw std::runtime_error("cannot open video " + out + " for writing (FFmpeg mp4v)");
    std::vector<cv::Mat> sheet;
    const int sheet_n = 12;
    for (int f = 0; f < frames; ++f) {
      const int64_t u = t0 + static_cast<int64_t>(static_cast<double>(f) / fps * speed * 1e6);
      const auto* q = run.q.at(u);
      for (int j = 0; j < 7; ++j) data->qpos[index.arm_qpos[j]] = (*q)[j];
      if (const double* w = run.opening_mm.at(u))
        for (int k = 0; k < 2; ++k) data->qpos[index.finger_qpos[k]] = 0.5e-3 * *w;
      if (const auto* b = run.balls.at(u))
        for (int i = 0; i < b->num_balls; ++i) {
          const int id = b->id[i];
          if (id < 0 || id >= options.balls.count) continue;
          double* p = data->qpos + index.ball_qpos[static_cast<size_t>(id)];
          p[0] = b->position[i][0], p[1] = b->position[i][1], p[2] = b->position[i][2];
          p[3] = 1, p[4] = p[5] = p[6] = 0;
        }
      mj_forward(model.get(), data.get());
      cv::Mat img = renderer.render(model.get(), data.get(), cam);
      char text[160];
      std::snprintf(text, sizeof text, "t = %6.2f s   catches %d   drops %d",
                    1e-6 * static_cast<double>(u - t0),
                    count_events(run, juggler::sim_event_t::TYPE_CATCH, u),
                    count_events(run, juggler::sim_event_t::TYPE_DROP, u));
      overlay(img, text);
      video.write(img);
      if (frames <= sheet_n || f % std::max(1, frames / sheet_n) == 0)
        if (static_cast<int>(sheet.size()) < sheet_n) sheet.push_back(img.clone());
      if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\rjuggler-render: frame %d/%d", f + 1, frames);
    }
    video.release();
    if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    // Contact sheet: 4 x 3 tiles of half size.
    const int tw = width / 2, th = height / 2;
    cv::Mat contact(3 * th, 4 * tw, CV_8UC3, cv::Scalar(255, 255, 255));
    for (size_t i = 0; i < sheet.size(); ++i) {
      cv::Mat tile;
      cv::resize(sheet[i], tile, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
      tile.copyTo(contact(cv::Rect(static_cast<int>(i % 4) * tw, static_cast<int>(i / 4) * th, tw, th)));
    }
    const std::string png = fs::path(out).replace_extension(".png").string();
    if (!cv::imwrite(png, contact)) throw std::runtime_error("cannot write " + png);
    std::cout << out << "\n" << png << "\n";
    std::cerr << "juggler-render: " << frames << " frames at " << fps << " fps, " << width << "x" << height
              << "\n";
    if (!run.damage.empty()) return 3;
  } catch (const std::exception& e) {
    std::cerr << "juggler-render: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
