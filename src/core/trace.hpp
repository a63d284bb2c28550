#pragma once
/// \file
/// A recorded or prescribed shoulder-angle trace (the replay file format's content).
#include <array>
#include <string>
#include <vector>

#include "src/core/arm.hpp"

namespace exo {

/// Columns of an angle trace, all the same length. Immutable once built: the console
/// owns it and the control loop only reads it.
struct Trace {
  std::string source;                               ///< file it came from
  std::vector<double> t_s;                          ///< strictly increasing, s
  std::array<std::vector<double>, kArmCount> theta_deg;      ///< empty if the arm is absent
  std::array<std::vector<double>, kArmCount> theta_dot_dps;  ///< empty unless given in the file
  /// Elbow flexion per arm, deg (0 = straight); empty: straight. Task library only.
  std::array<std::vector<double>, kArmCount> elbow_deg;
  /// Load each arm carries, kg, held from one sample to the next (no interpolation);
  /// empty: the simulator keeps the load it has. Task library only.
  std::array<std::vector<double>, kArmCount> load_kg;
  /// Trunk inclination, deg (Flexos simulator: bending); empty: the trunk keeps its
  /// trajectory. Task library only.
  std::vector<double> trunk_deg;
  /// Mark labels found in an NDJSON recording, with the time of each.
  std::vector<std::pair<double, std::string>> marks;

  bool has(Arm arm) const { return !theta_deg[static_cast<size_t>(index(arm))].empty(); }
  size_t size() const { return t_s.size(); }
};

}  // namespace exo
