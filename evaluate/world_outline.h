// The obstacles of a world as seen from above: every obstacle mesh cut by the horizontal plane at the
// flight altitude, as line segments (what a top-down trajectory map draws).
#pragma once
#include <array>
#include <vector>

namespace dcuprl {

class World;

std::vector<std::array<double, 4>> obstacle_outline(const World& world, double z);

}  // namespace dcuprl
