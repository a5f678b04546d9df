// Everything a world file (`assets/worlds/<name>/world.yaml`) says, validated: meshes and where they go,
// spawn and its noise, camera, vehicle, episode limits, reward, lighting. Defaults are the paper's.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dcuprl {

class Config;

struct MeshEntry {
  std::string name;
  std::string file;     // relative to the world folder, assimp-loadable (OBJ, glTF, ...)
  std::string texture;  // optional override of the material's texture, relative to the world folder
  bool obstacle = false;
  Eigen::Vector3d position{0, 0, 0};
  double yaw_rad = 0.0;
  double scale = 1.0;
};

struct SpawnSpec {
  Eigen::Vector3d position{3.6, -2.6, 2.0};
  double yaw_rad = 0.0;
  double position_noise_m = 0.2;    // radius of the uniform disc
  double yaw_noise_rad = M_PI;      // uniform in +-this
  double min_clearance_m = 0.92;    // spawns are redrawn until clear
};

struct CameraSpec {
  int width = 160, height = 128;
  double hfov_deg = 90.0;
  double far_m = 100.0;
};

struct VehicleSpec {
  double altitude_m = 2.0;
  double max_linear_m_s = 0.22;
  double max_yaw_rate_rad_s = 0.25;
  double dt_s = 0.2;
  double substep_m = 0.01;          // crash checks at least this often along the path
  double actuation_noise = 0.05;    // sigma, normalised action units
  Eigen::Vector3d collision_box_m{0.47, 0.47, 0.09};  // airframe; reward.crash_clearance_m must enclose it
};

struct RewardSpec {
  std::string kind = "paper";       // paper | coverage | speed (step reward x forward speed / speed_target)
  double step_reward = 0.01;
  double crash_reward = -1.0;
  double crash_clearance_m = 0.62;  // the paper's c_o
  double coverage_reward = 0.0;     // per new cell (kind: coverage)
  double coverage_cell_m = 0.5;
  // kind speed: the pace at which the full alive reward is paid; no more above it (0: the vehicle's maximum).
  double speed_target_m_s = 0.0;
  // Any kind: a period ending nearer than near_clearance_m to an obstacle costs near_penalty times how far
  // into that band it is (0 at near_clearance_m, the whole of it at crash_clearance_m): a warning before the
  // crash. 0: off (the paper's).
  double near_clearance_m = 0.0;
  double near_penalty = 0.0;
};

struct RenderSpec {
  double ambient = 0.35;
  Eigen::Vector3d light_dir{0.45, 0.3, 0.84};  // towards the light
  Eigen::Vector3d sky_horizon{0.80, 0.86, 0.93};
  Eigen::Vector3d sky_zenith{0.35, 0.55, 0.85};
};

struct WorldSpec {
  std::string name;
  std::string folder;  // where relative paths start; empty for procedural worlds
  std::string source;  // the world file, or "procedural:<seed>"
  std::vector<MeshEntry> meshes;
  SpawnSpec spawn;
  CameraSpec camera;
  VehicleSpec vehicle;
  RewardSpec reward;
  RenderSpec render;
  int max_steps = 1000;
};

// A crash is an obstacle closer than reward.crash_clearance_m to the vehicle's centre: the airframe's box
// must fit inside that sphere, or it would touch an obstacle before the crash is noticed. InputError naming
// `where` (the world file) and both keys otherwise; checked after a profile's reward edit.
void check_crash_clearance_encloses_airframe(const WorldSpec& spec, const std::string& where);

// Reads and validates; unknown keys are errors naming the file and the key path.
WorldSpec parse_world_spec(const Config& world_file, const std::string& folder);
// Applies defaults and validation to sections other than meshes (shared with procedural worlds).
void read_world_settings(const Config& config, WorldSpec& spec);
// The reward block under `section` ("reward" in a world file, "rl.reward" in a profile): the keys present
// replace the values in `reward`, the others stay.
void read_reward_spec(const Config& config, const std::string& section, RewardSpec& reward);
// Changes a world's reward before the world is built (World::load).
using RewardEdit = std::function<void(RewardSpec&)>;
// A profile's task: its rl.reward keys over each world's reward block (rl_train and evaluate), checked now;
// an empty function when the profile has none.
RewardEdit profile_reward_edit(const Config& profile);

}  // namespace dcuprl
