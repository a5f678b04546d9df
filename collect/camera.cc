#include "collect/camera.h"

#include <cmath>

namespace dcuprl {

PinholeCamera PinholeCamera::from_spec(const CameraSpec& spec) {
  PinholeCamera cam;
  cam.width = spec.width;
  cam.height = spec.height;
  cam.fx = cam.fy = (spec.width / 2.0) / std::tan(spec.hfov_deg * M_PI / 360.0);
  cam.cx = spec.width / 2.0;
  cam.cy = spec.height / 2.0;
  cam.far_m = spec.far_m;
  return cam;
}

}  // namespace dcuprl
