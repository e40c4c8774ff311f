#pragma once
// What a trial was set up with, in the four respects a comparison must not mix up unknowingly: the
// profile, the gains, the rig and the controller. Read from the stored record (TrialMeta and its
// config_json, trial_metadata.hpp), so it works on every stored trial, old ones included (what a record
// lacks reads as empty and compares equal to another record that lacks it).
//
// Each respect has a key, compared exactly, and a text for people:
//   profile     key: the profile's content hash (its name when the record has no hash);
//               text: the name, with the hash's first 8 hex digits
//   gains       key: the SI gains of the laws that drive (per enabled joint: PID or adaptive, plus the
//               torque law in torque and hybrid mode), every digit; the adaptive law's variant and
//               dead zone among them (a record without them counts as "projection", no dead zone), and
//               the friction feed-forward's gain and model when it was on (a record without it: off);
//               text: the gain set's name when the record names one (config_json "extra": {"gain_set":
//               "..."}), else those gains in the paper's units, 4 significant digits, with the
//               adaptive law's variant and "friction comp. g=..." when it was on
//   rig         key: the drive identity on a rig, the twin's parameters on the twin (the twin's seed is
//               noise, not a different rig); text: the drive identity, or "digital twin" with the
//               parameters' hash
//   controller  key and text: the controller, the mode and each enabled joint's law (with "+ friction
//               compensation" in the key when it was on)
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "trial/store/trial_store.hpp"

namespace rrf {

enum class SetupAspect : std::uint8_t { Profile, Gains, Rig, Controller };
inline constexpr std::array<SetupAspect, 4> kAllSetupAspects{SetupAspect::Profile, SetupAspect::Gains, SetupAspect::Rig,
                                                             SetupAspect::Controller};
const char* setupAspectName(SetupAspect a) noexcept;  // "profile" | "gains" | "rig" | "controller"

struct SetupValue {
  std::string key;
  std::string text;
};

struct TrialSetup {
  std::array<SetupValue, kAllSetupAspects.size()> values;
  const SetupValue& operator[](SetupAspect a) const noexcept { return values[static_cast<std::size_t>(a)]; }
  SetupValue& operator[](SetupAspect a) noexcept { return values[static_cast<std::size_t>(a)]; }
};

TrialSetup trialSetup(const TrialMeta& meta);

// The respects in which the setups are not all equal, in kAllSetupAspects order (none for 0 or 1).
std::vector<SetupAspect> setupDifferences(const std::vector<const TrialSetup*>& setups);
// "profile, gains" (empty for none).
std::string setupAspectList(const std::vector<SetupAspect>& aspects);

}  // namespace rrf
