// juggler-view: a live MuJoCo window (GLFW) of the arm, the gripper and the balls as the bus or a log says
// they are, with overlays (planned hand path, predicted flights and catch point, catch / drop markers, joint
// limit margins) and, with --cameras, the three cameras' images as perception sees them. It only listens.
#include <GLFW/glfw3.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "daemon/common/config.hpp"
#include "daemon/common/lcm_url.hpp"
#include "tools/view/camera_panel.hpp"
#include "tools/view/controls.hpp"
#include "tools/view/log_player.hpp"
#include "tools/view/scene.hpp"

namespace fs = std::filesystem;
using namespace juggler;
using namespace juggler::view;

namespace {

// The bus, raw: every message of every channel into the feed.
struct BusListener {
  StateFeed* feed = nullptr;
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    feed->take(channel, rbuf->data, rbuf->data_size);
  }
};

// The window's camera, mouse and keys.
struct Ui {
  const mjModel* model = nullptr;
  const mjvScene* scn = nullptr;
  mjvCamera cam{};
  Controls c;
  bool left = false, right = false, middle = false;
  double last_x = 0, last_y = 0;
};

static_assert(GLFW_KEY_SPACE == keys::kSpace && GLFW_KEY_MINUS == keys::kMinus &&
                  GLFW_KEY_EQUAL == keys::kEqual && GLFW_KEY_ESCAPE == keys::kEscape &&
                  GLFW_KEY_BACKSPACE == keys::kBackspace && GLFW_KEY_RIGHT == keys::kRight &&
                  GLFW_KEY_DOWN == keys::kDown && GLFW_KEY_UP == keys::kUp && GLFW_KEY_HOME == keys::kHome &&
                  GLFW_KEY_KP_SUBTRACT == keys::kKpSubtract && GLFW_KEY_KP_ADD == keys::kKpAdd &&
                  GLFW_KEY_A == 'A' && GLFW_KEY_Z == 'Z',
              "view::keys are GLFW's key codes");

Ui* ui_of(GLFWwindow* w) { return static_cast<Ui*>(glfwGetWindowUserPointer(w)); }

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action == GLFW_RELEASE) return;
  Ui& ui = *ui_of(w);
  press_key(ui.c, key, action == GLFW_REPEAT);
  if (ui.c.quit) glfwSetWindowShouldClose(w, GLFW_TRUE);
}

void on_button(GLFWwindow* w, int, int, int) {
  Ui& ui = *ui_of(w);
  ui.left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  ui.right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
  ui.middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
  glfwGetCursorPos(w, &ui.last_x, &ui.last_y);
}

// Left drag orbits, right drag pans, middle drag zooms (shift: the horizontal variants), as MuJoCo's viewer.
void on_cursor(GLFWwindow* w, double x, double y) {
  Ui& ui = *ui_of(w);
  const double dx = x - ui.last_x, dy = y - ui.last_y;
  ui.last_x = x, ui.last_y = y;
  int width = 0, height = 0;
  glfwGetWindowSize(w, &width, &height);
  const bool shift =
      glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  const int action = drag_action(ui.left, ui.right, ui.middle, shift);
  if (action == mjMOUSE_NONE || height <= 0) return;
  mjv_moveCamera(ui.model, action, dx / height, dy / height, ui.scn, &ui.cam);
}

void on_scroll(GLFWwindow* w, double, double dy) {
  Ui& ui = *ui_of(w);
  mjv_moveCamera(ui.model, mjMOUSE_ZOOM, 0, -0.05 * dy, ui.scn, &ui.cam);
}

// The URL in a run folder's file (lcm_url, lab_lcm_url), "" when there is none.
std::string url_in(const fs::path& dir, const char* file) {
  std::ifstream in(dir / file);
  std::string url;
  std::getline(in, url);
  return url;
}

// The GL camera of the shot beside it (PATH.json), so that a test can project world points into it.
void write_camera_json(const std::string& png, const mjvGLCamera& c, int width, int height,
                       const ViewState& s) {
  nlohmann::json j;
  j["width"] = width;
  j["height"] = height;
  j["pos"] = {c.pos[0], c.pos[1], c.pos[2]};
  j["forward"] = {c.forward[0], c.forward[1], c.forward[2]};
  j["up"] = {c.up[0], c.up[1], c.up[2]};
  j["frustum"] = {{"center", c.frustum_center},
                  {"bottom", c.frustum_bottom},
                  {"top", c.frustum_top},
                  {"near", c.frustum_near},
                  {"far", c.frustum_far}};
  j["utime"] = s.utime;
  j["q"] = std::vector<double>(s.q.data(), s.q.data() + kNumJoints);
  nlohmann::json balls = nlohmann::json::array();
  for (const auto& b : s.drawn_balls().balls)
    balls.push_back({{"id", b.id}, {"p", {b.p.x(), b.p.y(), b.p.z()}}});
  j["balls"] = balls;
  std::ofstream(fs::path(png).replace_extension(".json")) << j.dump(2) << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "juggler-view: the arm, gripper and balls live from the bus (a running simulator, a replay) or from a "
      "log it plays itself, with overlays. It never publishes.\n"
      "Keys: space pause, right arrow step, up/down speed, backspace start over (a log), C cameras, P F M E "
      "L "
      "H overlays, Q quit. Mouse: left orbit, right pan, middle or wheel zoom (shift: horizontal)."};
  std::string source, url, lab_url, camera_url, robot = "iiwa7", cell_config, screenshot, perception_config;
  int max_balls = 6, width = 1280, height = 800;
  double at_s = 0, speed = 1;
  bool cameras = false;
  app.add_option(
      "SOURCE", source,
      "an lcm-logger file to play, or a run folder (its lcm_url: the run's bus live); none: the bus "
      "of --lcm-url");
  app.add_option("--lcm-url", url, "robot bus (default: $LCM_DEFAULT_URL, else LCM's default)");
  app.add_option(
      "--lab-lcm-url", lab_url,
      "lab bus, for BALL_TRUTH and SIM_EVENT (default: $JUGGLER_LAB_LCM_URL; none: the robot bus)");
  app.add_option(
      "--camera-lcm-url", camera_url,
      "the cameras' port, for --cameras live (default: $JUGGLER_CAMERA_LCM_URL; none: the robot bus)");
  app.add_option("--robot", robot, "robot description (iiwa7, iiwa14 or a YAML path)");
  app.add_option(
      "--cell-config", cell_config,
      "the cell file whose gripper section says how SCHUNK_WSG_STATUS reports the opening (default: "
      "the controller's --config of the run folder, else finger gap)");
  app.add_option("--max-balls", max_balls, "balls the world can show (ids 0..N-1)")->check(CLI::Range(1, 20));
  app.add_option("--width", width, "window width [px]")->check(CLI::Range(320, 4096));
  app.add_option("--height", height, "window height [px]")->check(CLI::Range(240, 4096));
  app.add_option("--speed", speed, "log playback speed (robot seconds per second)")
      ->check(CLI::Range(PlaybackClock::kMinSpeed, PlaybackClock::kMaxSpeed));
  app.add_flag("--cameras", cameras,
               "show the cameras' colour, depth and label images with perception's view");
  app.add_option("--perception-config", perception_config,
                 "camera rig and perception settings (default: configs/perception.yaml)");
  app.add_option("--screenshot", screenshot,
                 "write the window at --at to this PNG (and the view camera to its .json), then exit");
  app.add_option("--at", at_s,
                 "with --screenshot: robot seconds after the log's first IIWA_STATUS; live: wall seconds")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  try {
    const RobotDescription desc = load_robot(robot, "manufacturer");
    std::string log_path;
    fs::path run_dir;
    if (!source.empty() && fs::is_directory(source)) {
      run_dir = source;
      if (url.empty()) url = url_in(run_dir, "lcm_url");
      if (lab_url.empty()) lab_url = url_in(run_dir, "lab_lcm_url");
      if (camera_url.empty()) camera_url = url_in(run_dir, "camera_lcm_url");
      if (url.empty())
        throw std::runtime_error(source + " is a folder but holds no lcm_url (not a run folder?)");
    } else if (!source.empty()) {
      log_path = source;
      run_dir = fs::path(source).parent_path();
    }
    if (lab_url.empty())
      if (const char* e = std::getenv("JUGGLER_LAB_LCM_URL")) lab_url = e;
    if (camera_url.empty())
      if (const char* e = std::getenv("JUGGLER_CAMERA_LCM_URL")) camera_url = e;
    GripperDriverConfig wsg;
    if (!cell_config.empty())
      wsg = load_gripper_driver_config(ConfigNode::load_file(cell_config)["gripper"]);
    else if (!run_dir.empty())
      wsg = gripper_driver_of_run(run_dir.string());
    std::vector<perception::CameraModel> cams;
    // the camera panel's rig and pipeline; the feed decodes CAMERA_<name> frames against its cameras
    std::optional<CameraPanel> panel;
    if (cameras)
      panel.emplace(CameraPanel::from_file(perception_config.empty() ? config_dir() + "/perception.yaml"
                                                                     : perception_config));
    if (panel) {
      panel->set_robot(desc);
      cams = panel->cameras();
    }
    StateFeed feed(wsg, cams);

    std::unique_ptr<LogPlayer> player;
    std::unique_ptr<lcm::LCM> bus, lab, cams_bus;
    BusListener listener{&feed};
    if (!log_path.empty()) {
      player = std::make_unique<LogPlayer>(log_path, feed);
      if (player->first_utime() < 0)
        throw std::runtime_error("log " + log_path + " has no IIWA_STATUS to show");
    } else {
      const std::string robot_url = lcm_url::with_receive_buffer(url, 8 << 20);
      bus = std::make_unique<lcm::LCM>(robot_url);
      if (!bus->good())
        throw std::runtime_error("LCM is not good on '" + robot_url + "' (a multicast route?)");
      bus->subscribe(".*", &BusListener::on_message, &listener);
      if (!lab_url.empty() && lab_url != url) {
        lab = std::make_unique<lcm::LCM>(lab_url);
        if (!lab->good()) throw std::runtime_error("LCM is not good on the lab bus '" + lab_url + "'");
        lab->subscribe(".*", &BusListener::on_message, &listener);
      }
      if (cameras && !camera_url.empty() && camera_url != url && camera_url != lab_url) {
        const std::string u = lcm_url::with_receive_buffer(camera_url, 8 << 20);
        cams_bus = std::make_unique<lcm::LCM>(u);
        if (!cams_bus->good()) throw std::runtime_error("LCM is not good on the camera port '" + u + "'");
        cams_bus->subscribe("CAMERA_.*", &BusListener::on_message, &listener);
      }
      std::cerr << "juggler-view: listening on " << robot_url << (lab ? " and " + lab_url : std::string())
                << (cams_bus ? " and " + camera_url : std::string()) << "\n";
    }

    if (!glfwInit()) throw std::runtime_error("GLFW: cannot initialise (no display? try xvfb-run -a)");
    glfwWindowHint(GLFW_SAMPLES, 4);
    GLFWwindow* window = glfwCreateWindow(width, height, "juggler-view", nullptr, nullptr);
    if (!window) {
      glfwTerminate();
      throw std::runtime_error("GLFW: cannot open a window with an OpenGL context");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);

    SceneModel scene(desc, max_balls);
    Renderer renderer(scene.model(), false);
    OverlayParams params;
    params.floor_z = scene.floor_z();
    OverlayBuilder overlays(desc, params);

    Ui ui;
    ui.model = scene.model();
    ui.scn = &renderer.scene();
    default_camera(&ui.cam);
    ui.c.clock.speed = speed;
    ui.c.cameras = cameras;
    glfwSetWindowUserPointer(window, &ui);
    glfwSetKeyCallback(window, on_key);
    glfwSetMouseButtonCallback(window, on_button);
    glfwSetCursorPosCallback(window, on_cursor);
    glfwSetScrollCallback(window, on_scroll);

    const auto start = std::chrono::steady_clock::now();
    auto last = start;
    const bool shot = !screenshot.empty();
    if (shot && player) ui.c.clock.paused = true, ui.c.clock.t_s = at_s;  // straight to the instant
    int frames_at_instant = 0;
    while (!glfwWindowShouldClose(window)) {
      const auto now = std::chrono::steady_clock::now();
      const double wall_dt = std::chrono::duration<double>(now - last).count();
      last = now;
      if (player) {
        if (ui.c.restart) ui.c.clock.t_s = 0, ui.c.restart = false;
        ui.c.clock.tick(wall_dt);
        const double end_s = 1e-6 * static_cast<double>(player->last_utime() - player->first_utime());
        ui.c.clock.t_s = std::clamp(ui.c.clock.t_s, 0.0, end_s);
        player->advance_to(player->first_utime() +
                           static_cast<std::int64_t>(std::llround(ui.c.clock.t_s * 1e6)));
      } else {
        while (bus->handleTimeout(0) > 0) {
        }
        if (lab)
          while (lab->handleTimeout(0) > 0) {
          }
        if (cams_bus)
          while (cams_bus->handleTimeout(0) > 0) {
          }
      }
      const ViewState& s = feed.state();
      scene.apply(s);

      int fw = 0, fh = 0;
      glfwGetFramebufferSize(window, &fw, &fh);
      mjrRect world{0, 0, fw, fh};
      const bool show_cameras = ui.c.cameras && panel;
      if (show_cameras) world.width = fw / 2;  // the cameras take the right half
      Hud hud;
      std::vector<std::pair<std::string, std::string>> extra;
      if (panel) extra.emplace_back("C", std::string("cameras") + (ui.c.cameras ? "  [on]" : "  [off]"));
      if (player)
        extra.insert(extra.begin(),
                     {{"Space", "pause"}, {"Right", "step"}, {"Up/Down", "speed"}, {"Bksp", "start over"}});
      if (ui.c.on.help) key_help(ui.c.on, extra, &hud.help_keys, &hud.help_what);
      status_text(s, player ? ui.c.clock.t_s : 1e-6 * static_cast<double>(std::max<std::int64_t>(0, s.utime)),
                  player ? &ui.c.clock : nullptr, &hud.status_keys, &hud.status_values);
      hud.show_margins = ui.c.on.margins && s.has_arm;
      hud.margins = joint_margins(s, desc);
      renderer.draw(world, scene, ui.cam, overlays.build(s, ui.c.on), hud);
      if (show_cameras) {
        mjr_rectangle({fw / 2, 0, fw - fw / 2, fh}, 0.08f, 0.08f, 0.08f, 1);
        renderer.draw_image(panel->compose(s), {fw / 2, 0, fw - fw / 2, fh});
      }

      if (shot) {
        const bool due = player ? true : std::chrono::duration<double>(now - start).count() >= at_s;
        if (due && ++frames_at_instant >= 3) {
          const cv::Mat img = renderer.read({0, 0, fw, fh});
          if (fs::path(screenshot).has_parent_path())
            fs::create_directories(fs::path(screenshot).parent_path());
          if (!cv::imwrite(screenshot, img)) throw std::runtime_error("cannot write " + screenshot);
          write_camera_json(screenshot, view_camera(renderer.scene()), world.width, world.height, s);
          std::cout << screenshot << "\n";
          glfwSetWindowShouldClose(window, GLFW_TRUE);
        }
      }
      glfwSwapBuffers(window);
      glfwPollEvents();
    }
    glfwDestroyWindow(window);
    glfwTerminate();
  } catch (const std::exception& e) {
    std::cerr << "juggler-view: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
