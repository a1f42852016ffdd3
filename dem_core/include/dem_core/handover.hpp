#pragma once
// Column layout of the hand-over blocks of parallel runs (one row per particle), named
// in one place: the core packs and unpacks them, Python reads the same names from
// dem_core._core.BLOCK_COLUMNS.
#include <Eigen/Core>

namespace dem::handover {

using Index = Eigen::Index;
// motion: what ghosts need every step
constexpr Index x = 0, v = 3, omega = 6, motion_cols = 9;
// ghost: motion plus what the contact law reads
constexpr Index radius = 9, density = 10, material = 11, ghost_cols = 12;
// migrant: ghost plus the last step's forces
constexpr Index force = 12, torque = 15, migrant_cols = 18;
// migrant with gas forces on: plus the gas state held at the particle
constexpr Index gas_velocity = 18, pressure_gradient = 21, gas_force = 24, fraction = 27,
                scale = 28, gas_migrant_cols = 29;

}  // namespace dem::handover
