#include "collect/world_spec.h"

#include <cmath>

#include "core/config.h"
#include "core/error.h"

namespace dcuprl {
namespace {

Eigen::Vector3d vec3(const Config& c, const std::string& key, const Eigen::Vector3d& fallback) {
  std::vector<double> v = c.get<std::vector<double>>(key, {fallback.x(), fallback.y(), fallback.z()});
  if (v.size() != 3) throw InputError(c.origin() + ": " + key + ": expected a list of 3 numbers");
  return {v[0], v[1], v[2]};
}

// Each component in the stated range: require_in_range's error (file, key[i], range, value).
void require_range(const Config& c, const std::string& key, const Eigen::Vector3d& v, double lo, double hi, bool lo_open = false) {
  for (int i = 0; i < 3; ++i) require_in_range(c.origin(), key + "[" + std::to_string(i) + "]", v[i], lo, hi, lo_open);
}

}  // namespace

void read_reward_spec(const Config& c, const std::string& section, RewardSpec& r) {
  const std::string p = section + ".";
  r.kind = c.get<std::string>(p + "kind", r.kind);
  if (r.kind != "paper" && r.kind != "coverage" && r.kind != "speed") {
    throw InputError(c.origin() + ": " + p + "kind: expected paper, coverage or speed, found '" + r.kind + "'");
  }
  r.step_reward = c.get_in_range<double>(p + "step", r.step_reward, -1e3, 1e3);
  r.crash_reward = c.get_in_range<double>(p + "crash", r.crash_reward, -1e6, 1e6);
  r.crash_clearance_m = c.get_in_range<double>(p + "crash_clearance_m", r.crash_clearance_m, 0, 100, true);
  r.coverage_reward = c.get_in_range<double>(p + "coverage_per_cell", r.coverage_reward, -1e3, 1e3);
  r.coverage_cell_m = c.get_in_range<double>(p + "coverage_cell_m", r.coverage_cell_m, 0, 1e3, true);
  r.speed_target_m_s = c.get_in_range<double>(p + "speed_target_m_s", r.speed_target_m_s, 0, 1e3);
  r.near_clearance_m = c.get_in_range<double>(p + "near_clearance_m", r.near_clearance_m, 0, 100);
  r.near_penalty = c.get_in_range<double>(p + "near_penalty", r.near_penalty, 0, 1e3);
  if (r.near_clearance_m > 0 && r.near_clearance_m <= r.crash_clearance_m) {
    throw InputError(c.origin_of(p + "near_clearance_m") + ": " + p + "near_clearance_m: must be 0 (off) or above " + p +
                     "crash_clearance_m (" + std::to_string(r.crash_clearance_m) + "), found " + std::to_string(r.near_clearance_m));
  }
}

void check_crash_clearance_encloses_airframe(const WorldSpec& spec, const std::string& where) {
  const double airframe_radius = 0.5 * spec.vehicle.collision_box_m.norm();
  if (spec.reward.crash_clearance_m < airframe_radius) {
    throw InputError(where + ": reward.crash_clearance_m " + std::to_string(spec.reward.crash_clearance_m) +
                     " is inside the airframe (vehicle.collision_box_m: half-diagonal " + std::to_string(airframe_radius) +
                     " m); the crash must be noticed before it touches");
  }
}

RewardEdit profile_reward_edit(const Config& profile) {
  if (!profile.has("rl.reward")) return {};
  RewardSpec probe;
  read_reward_spec(profile, "rl.reward", probe);  // bad values fail before any world is loaded
  return [profile](RewardSpec& r) { read_reward_spec(profile, "rl.reward", r); };
}

void read_world_settings(const Config& c, WorldSpec& spec) {
  SpawnSpec& s = spec.spawn;
  s.position = vec3(c, "spawn.position", s.position);
  s.yaw_rad = c.get_in_range<double>("spawn.yaw_rad", s.yaw_rad, -2 * M_PI, 2 * M_PI);
  s.position_noise_m = c.get_in_range<double>("spawn.position_noise_m", s.position_noise_m, 0, 100);
  s.yaw_noise_rad = c.get_in_range<double>("spawn.yaw_noise_rad", s.yaw_noise_rad, 0, M_PI + 1e-6);
  s.min_clearance_m = c.get_in_range<double>("spawn.min_clearance_m", s.min_clearance_m, 0, 100);
  require_range(c, "spawn.position", s.position, -1e4, 1e4);

  CameraSpec& cam = spec.camera;
  cam.width = c.get_in_range<int>("camera.width", cam.width, 8, 4096);
  cam.height = c.get_in_range<int>("camera.height", cam.height, 1, 4096);
  cam.hfov_deg = c.get_in_range<double>("camera.hfov_deg", cam.hfov_deg, 1, 179, true);
  cam.far_m = c.get_in_range<double>("camera.far_m", cam.far_m, 0, 1e5, true);
  if (cam.width <= 0 || cam.height <= 0 || cam.width % 8 != 0) {
    throw InputError(c.origin() + ": camera.width/height: must be positive, width a multiple of 8");
  }

  VehicleSpec& v = spec.vehicle;
  v.altitude_m = c.get_in_range<double>("vehicle.altitude_m", v.altitude_m, -1e4, 1e4);
  v.max_linear_m_s = c.get_in_range<double>("vehicle.max_linear_m_s", v.max_linear_m_s, 0, 100, true);
  v.max_yaw_rate_rad_s = c.get_in_range<double>("vehicle.max_yaw_rate_rad_s", v.max_yaw_rate_rad_s, 0, 10, true);
  v.dt_s = c.get_in_range<double>("vehicle.dt_s", v.dt_s, 0, 10, true);
  v.substep_m = c.get_in_range<double>("vehicle.substep_m", v.substep_m, 0, 1, true);
  v.actuation_noise = c.get_in_range<double>("vehicle.actuation_noise", v.actuation_noise, 0, 10);
  v.collision_box_m = vec3(c, "vehicle.collision_box_m", v.collision_box_m);
  require_range(c, "vehicle.collision_box_m", v.collision_box_m, 0, 100, true);

  read_reward_spec(c, "reward", spec.reward);

  RenderSpec& rs = spec.render;
  rs.ambient = c.get_in_range<double>("render.ambient", rs.ambient, 0, 1);
  const Eigen::Vector3d light = vec3(c, "render.light_dir", rs.light_dir);
  require_range(c, "render.light_dir", light, -1e6, 1e6);
  if (!(light.norm() > 1e-9)) throw InputError(c.origin() + ": render.light_dir: must not be the zero vector");
  rs.light_dir = light.normalized();
  rs.sky_horizon = vec3(c, "render.sky_horizon", rs.sky_horizon);
  rs.sky_zenith = vec3(c, "render.sky_zenith", rs.sky_zenith);
  require_range(c, "render.sky_horizon", rs.sky_horizon, 0, 1);
  require_range(c, "render.sky_zenith", rs.sky_zenith, 0, 1);

  spec.max_steps = c.get_in_range<int>("episode.max_steps", spec.max_steps, 1, 1e8);
}

WorldSpec parse_world_spec(const Config& c, const std::string& folder) {
  WorldSpec spec;
  spec.folder = folder;
  spec.source = c.origin();
  const std::string format = c.require<std::string>("format");
  if (format != "dcuprl.world") throw InputError(c.origin() + ": format: expected dcuprl.world, found " + format);
  const int version = c.require<int>("version");
  if (version != 1) throw InputError(c.origin() + ": version: expected 1, found " + std::to_string(version));
  spec.name = c.require<std::string>("name");
  const size_t n = c.list_size("meshes");
  if (n == 0) throw InputError(c.origin() + ": meshes: a world needs at least one mesh");
  for (size_t i = 0; i < n; ++i) {
    const std::string p = "meshes[" + std::to_string(i) + "].";
    MeshEntry m;
    m.file = c.require<std::string>(p + "file");
    m.name = c.get<std::string>(p + "name", m.file);
    m.texture = c.get<std::string>(p + "texture", "");
    m.obstacle = c.get<bool>(p + "obstacle", false);
    m.position = vec3(c, p + "position", m.position);
    m.yaw_rad = c.get_in_range<double>(p + "yaw_deg", 0.0, -3600, 3600) * M_PI / 180.0;
    m.scale = c.get_in_range<double>(p + "scale", 1.0, 0, 1e4, true);
    require_range(c, p + "position", m.position, -1e4, 1e4);
    spec.meshes.push_back(m);
  }
  read_world_settings(c, spec);
  c.check_all_keys_known();
  return spec;
}

}  // namespace dcuprl
