#pragma once
// Plant settings for tests of the open-water dynamics and of the controllers that start at
// zeta = 0, as the paper's scenarios do: there zeta = 0 is a start depth in open water, not the
// sea surface, so the free surface (sim/free_surface.hpp) is off. Tests of the surface itself
// are tests/sim/free_surface_test.cpp.
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc::test {

inline PlantSettings open_water(PlantSettings settings = {}) {
  settings.free_surface = false;
  return settings;
}

}  // namespace uuvmpc::test
