// `procedural:<seed>` worlds: a walled square arena of random size with random prisms, boxes and cylinders
// (passages of at least 1.6 m) and random textures, for depth pretraining and for generalisation tests.
// The same seed gives the same world on every machine.
#pragma once
#include <cstdint>
#include <memory>

#include "collect/world.h"

namespace dcuprl {

std::shared_ptr<const World> build_procedural_world(uint64_t seed, const RewardEdit& reward_edit = {});

}  // namespace dcuprl
