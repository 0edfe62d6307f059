// juggler-bench-perception [--json]: a three-ball run rendered in-process by the simulator's cameras,
// without and with the default depth noise: position / velocity RMS error against the ground truth,
// latency per set of three frames, identity swaps, and the render cost per camera.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tools/perception_bench/ballistic_run.hpp"

using namespace juggler;

int main(int argc, char** argv) {
  CLI::App app{"juggler-bench-perception: perception accuracy and latency on a rendered three-ball run"};
  bool json = false;
  std::string config = juggler::config_dir() + "/perception.yaml";
  int volleys = 4;
  unsigned seed = 1;
  int render_frames = 60;
  app.add_flag("--json", json, "print one JSON object on stdout");
  app.add_option("--config", config, "cameras + perception config")->check(CLI::ExistingFile);
  app.add_option("--volleys", volleys, "volleys of three balls (1 s each)")->check(CLI::Range(1, 100));
  app.add_option("--seed", seed, "throw randomisation seed");
  app.add_option("--render-frames", render_frames, "frames per render-cost figure")
      ->check(CLI::Range(1, 10000));
  CLI11_PARSE(app, argc, argv);
  try {
    const ConfigNode root = ConfigNode::load_file(config);
    const sim::CameraRigConfig rig = sim::load_camera_rig_config(root["cameras"]);
    const perception::PerceptionConfig pc = perception::load_perception_config(root);
    nlohmann::json out;
    out["config"] = config;
    out["cameras"] = rig.cameras.size();
    out["resolution"] = std::to_string(rig.cameras[0].width) + "x" + std::to_string(rig.cameras[0].height);
    out["rate_hz"] = rig.rate_hz;
    out["depth_format"] = rig.depth_format == sim::DepthFormat::kUint16Mm ? "uint16_mm" : "float32_m";
    if (!json)
      std::printf("%-8s %9s %9s %9s %9s %8s %5s %7s %7s %7s %7s %7s %9s %9s\n", "noise", "pos_rms", "pos_max",
                  "det_rms", "vel_rms", "missed", "swaps", "lat_p50", "lat_p99", "lat_max", "cpu_p50",
                  "cpu_p99", "render/c", "post/c");
    for (bool noise : {false, true}) {
      perception::RunOptions opt;
      opt.noise = noise;
      opt.volleys = volleys;
      opt.seed = seed;
      const auto r = perception::run_ballistic(rig, pc, opt);
      const char* name = noise ? "default" : "none";
      out["runs"][name] = {{"frame_sets", r.frame_sets},
                           {"samples", r.samples},
                           {"missed", r.missed},
                           {"position_rms_mm", r.position_rms_m * 1e3},
                           {"position_max_mm", r.position_max_m * 1e3},
                           {"detection_rms_mm", r.detection_rms_m * 1e3},
                           {"velocity_rms_mps", r.velocity_rms_mps},
                           {"identity_swaps", r.identity_swaps},
                           {"latency_ms_p50", r.latency_p50_ms},
                           {"latency_ms_p99", r.latency_p99_ms},
                           {"latency_ms_max", r.latency_max_ms},
                           {"latency_cpu_ms_p50", r.cpu_p50_ms},
                           {"latency_cpu_ms_p99", r.cpu_p99_ms},
                           {"render_ms_per_camera", r.render_ms_per_camera},
                           {"post_ms_per_camera", r.post_ms_per_camera},
                           {"target_position_rms_mm", noise ? 5.0 : 2.0},
                           {"target_latency_ms", 3.0}};
      if (!json)
        std::printf(
            "%-8s %6.2f mm %6.2f mm %6.2f mm %5.3f m/s %4d/%-4d %4d %5.2fms %5.2fms %5.2fms %5.2fms %5.2fms "
            "%6.2f ms %6.2f ms\n",
            name, r.position_rms_m * 1e3, r.position_max_m * 1e3, r.detection_rms_m * 1e3, r.velocity_rms_mps,
            r.missed, r.samples, r.identity_swaps, r.latency_p50_ms, r.latency_p99_ms, r.latency_max_ms,
            r.cpu_p50_ms, r.cpu_p99_ms, r.render_ms_per_camera, r.post_ms_per_camera);
    }
    if (!json)
      std::printf("\nrender cost per camera at %dx%d (mean of %d frames):\n", rig.cameras[0].width,
                  rig.cameras[0].height, render_frames);
    for (bool rgb : {false, true})
      for (bool noise : {false, true}) {
        const auto c = perception::measure_render_cost(rig, rgb, noise, render_frames);
        const std::string key =
            std::string(rgb ? "depth_label_rgb" : "depth_label") + (noise ? "_noise" : "");
        out["render_cost_ms_per_camera"][key] = {
            {"render", c.render_ms}, {"post", c.post_ms}, {"total", c.render_ms + c.post_ms}};
        if (!json)
          std::printf("  %-22s render %5.2f ms + post %5.2f ms = %5.2f ms\n", key.c_str(), c.render_ms,
                      c.post_ms, c.render_ms + c.post_ms);
      }
    if (json)
      std::cout << out.dump() << std::endl;
    else
      std::printf(
          "targets: pos_rms <= 2 mm (no noise), <= 5 mm (default noise); latency <= 3 ms per set; 0 swaps\n");
  } catch (const std::exception& e) {
    std::cerr << "juggler-bench-perception: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
