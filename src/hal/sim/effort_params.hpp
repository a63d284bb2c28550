#pragma once
/// \file
/// The profile keys the simulated subject's effort needs: the arm model (`arm.*`),
/// the anthropometry (`subject.mass_kg`, `subject.height_m`) and, for the H-PULSE
/// simulator, the spring's live peak torques. A key is bound once per ParamTable,
/// and the Flexos device already binds the arm model for its gravity compensation
/// (the H-PULSE device binds the spring): the simulator then follows that binding's
/// target — it reads the value, never the device — so a live `set` reaches both;
/// when nobody bound a key yet, the simulator binds it itself (owner as given).
#include <array>
#include <cstddef>

#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/status.hpp"
#include "src/model/arm_model.hpp"

namespace exo {

/// Keys bound elsewhere whose values a simulator copies into its own config.
class ParamFollower {
 public:
  static constexpr size_t kCapacity = 16;
  /// Forgets what it followed. Not real-time.
  void clear() noexcept { count_ = 0; }
  /// When `table` binds `key`, follows its target into *dest; otherwise binds the key
  /// to *dest itself. *dest must stay where it is while followed. Not real-time
  /// (aborts beyond kCapacity followed keys: a programming error).
  void bind_or_follow(ParamTable* table, const char* key, const char* unit, bool live, double* dest, int owner);
  /// Copies every followed value into its destination; whether any changed.
  /// Real-time safe.
  bool refresh() const noexcept;

 private:
  struct Link {
    const double* source = nullptr;
    double* dest = nullptr;
  };
  std::array<Link, kCapacity> links_{};
  size_t count_ = 0;
};

/// The effort model's inputs from the profile.
struct EffortParams {
  ArmModelConfig arm;      ///< `arm.*`
  Anthropometry subject;   ///< `subject.mass_kg`, `subject.height_m`

  /// `arm.*` (validated) and the anthropometry (positive); messages start with the
  /// profile's source and name the key. Not real-time.
  static Result<EffortParams> from_profile(const Profile& profile);
  /// Binds or follows every key (all live) with targets inside *this. Not real-time.
  void bind_or_follow(ParamTable* table, ParamFollower* follower, int owner);
};

}  // namespace exo
