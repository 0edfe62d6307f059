// The world as MuJoCo draws it, shared by juggler-view (a GLFW window) and juggler-render (OSMesa): the
// simulator's model (sim/model) posed from a ViewState, the overlays added to MuJoCo's abstract scene, and a
// renderer that draws scene and 2-D panel (key list, status, limit margins) into whatever GL context is
// current.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim/model/sim_model.hpp"
#include "tools/view/overlays.hpp"
#include "tools/view/view_state.hpp"

namespace juggler::view {

//! Looks of the world.
enum class Look {
  kPlain,   //!< the simulator's colours on a dark background
  kPeople,  //!< light background, shadows, a softer floor: for videos shown to people
};

//! The simulator's model, posed from messages (no physics is stepped).
class SceneModel {
 public:
  //! `max_balls`: balls of the model; balls of a higher id are not drawn.
  SceneModel(const RobotDescription& robot, int max_balls, Look look = Look::kPlain);

  //! Arm joints, finger gap and the drawn balls (ViewState::drawn_balls) into qpos, then the kinematics.
  //! Balls the state does not name are put out of sight.
  void apply(const ViewState& s);
  //! MuJoCo's abstract scene of the posed model seen by `cam`, with `prims` added after the model's geoms.
  //! Returns how many primitives did not fit.
  int update(mjvScene* scn, mjvCamera* cam, const mjvOption* opt, const std::vector<Primitive>& prims);

  mjModel* model() { return model_.get(); }
  mjData* data() { return data_.get(); }
  const sim::ModelIndex& index() const { return index_; }
  int max_balls() const { return max_balls_; }
  double floor_z() const { return floor_z_; }

 private:
  sim::ModelPtr model_;
  sim::DataPtr data_;
  sim::ModelIndex index_;
  int max_balls_;
  double floor_z_;
};

//! Adds `prims` to `scn` as decor geoms; returns how many did not fit.
int add_primitives(mjvScene* scn, const std::vector<Primitive>& prims);

//! A free camera on the arm's workspace (the renderer's default framing).
void default_camera(mjvCamera* cam);
//! The free camera that keeps `points` in view from the camera's azimuth and elevation, for a viewport of
//! `aspect` (width / height) and a vertical field of view `fovy_deg`, with `margin` (share of the view) free
//! around them.
void fit_camera(mjvCamera* cam, const std::vector<Eigen::Vector3d>& points, double aspect, double fovy_deg,
                double margin = 0.1);

//! The camera a scene is drawn from (mjr_render's mono view: the average of the two eyes), after
//! mjv_updateScene.
mjvGLCamera view_camera(const mjvScene& scn);
//! The pixel (column, row from the top) at which world point `p` appears in a viewport of width x height
//! drawn from `cam` (view_camera); false behind the camera.
bool project_to_pixel(const mjvGLCamera& cam, int width, int height, const Eigen::Vector3d& p, double* col,
                      double* row);

//! The 2-D panel over the scene.
struct Hud {
  std::string help_keys, help_what;        //!< top left (empty: none)
  std::string status_keys, status_values;  //!< bottom left
  bool show_margins = false;               //!< joint limit margins, bottom right
  std::array<JointMargins, kNumJoints> margins{};
};

//! Draws scenes and panels into the GL context current at construction (one per context).
class Renderer {
 public:
  //! `offscreen`: draw into MuJoCo's offscreen buffer (OSMesa), else into the window's.
  Renderer(const mjModel* m, bool offscreen);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  //! The posed world from `cam` with `prims`, then `hud`, into `viewport`.
  void draw(const mjrRect& viewport, SceneModel& scene, mjvCamera& cam, const std::vector<Primitive>& prims,
            const Hud& hud);
  //! A BGR image (top row first) drawn into `where` (scaled to fit, aspect kept).
  void draw_image(const cv::Mat& bgr, const mjrRect& where);
  //! The pixels of `viewport` as BGR, top row first.
  cv::Mat read(const mjrRect& viewport);

  mjvScene& scene() { return *scene_; }
  mjvOption& option() { return option_; }
  mjrContext& context() { return *context_; }

 private:
  std::unique_ptr<mjvScene> scene_;
  std::unique_ptr<mjrContext> context_;
  mjvOption option_;
};

}  // namespace juggler::view
