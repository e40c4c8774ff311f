#pragma once
// Gait profiles from CSV files: the project's native columns or any file's columns through a mapping,
// validated against the rig's joint limits before anything may run it. The format, the mapping keys and
// every error are described in docs/profiles.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "common/joint.hpp"
#include "common/units.hpp"
#include "reference/gait_profile.hpp"

namespace rrf {

enum class AngleUnit { Degrees, Radians };

// Which columns of a file to use. With no column named, the native format is detected from the header
// (time_s or pct_gait_cycle; ankle_deg/ankle_rad, mtp_deg/mtp_rad; contact); stride and period still apply.
struct ColumnMapping {
  std::string time_column;       // time in s; or
  std::string pct_cycle_column;  // % of the gait cycle, 0..100 (then stride_period_s is required)
  double stride_period_s = 0.0;  // % files: duration of one cycle
  std::string ankle_column;      // at least one joint column
  std::string mtp_column;
  std::string contact_column;           // optional: 0/1 or true/false
  AngleUnit unit = AngleUnit::Degrees;  // of mapped joint columns (native ones carry it in their name)
  double period_s = 0.0;                // time files: the cycle length; 0 = derived from the samples

  bool namesColumns() const noexcept;
};

// Parses a CLI-style spec, e.g. "time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg" or
// "pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms". Keys: time, pct, stride (s), period (s),
// ankle, mtp, contact, unit=deg|rad. Blanks around keys and values and zero-width spaces are ignored.
// Throws std::invalid_argument naming the offending key.
ColumnMapping parseColumnMapping(std::string_view spec);
// The spec that parses back to the same mapping (for trial records and messages).
std::string formatColumnMapping(const ColumnMapping& mapping);

struct ProfileLimits {
  JointLimits ankle = defaultJointLimits(Joint::Ankle);
  JointLimits mtp = defaultJointLimits(Joint::Mtp);
  const JointLimits& of(Joint j) const noexcept { return j == Joint::Ankle ? ankle : mtp; }
};

// Why a file was refused, and where: what() reads "walk.csv:12: column 3 'ankle_deg': 'abc' is not a
// number". line and column are 1-based, 0 where they do not apply (then they are left out of what()).
class ProfileError : public std::runtime_error {
 public:
  ProfileError(std::string file, std::size_t line, std::size_t column, std::string column_name, std::string detail);
  ProfileError(std::string file, std::size_t line, std::string detail)
      : ProfileError(std::move(file), line, 0, {}, std::move(detail)) {}

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  std::size_t column() const noexcept { return column_; }
  const std::string& columnName() const noexcept { return column_name_; }
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
  std::string column_name_;
  std::string detail_;
};

inline constexpr std::uintmax_t kMaxProfileFileBytes = 64u * 1024u * 1024u;
inline constexpr std::size_t kMaxProfileDataRows = 1'000'000;
inline constexpr std::size_t kMinProfilePoints = 8;                   // per cycle, after dropping a closing row
inline constexpr double kProfileClosingToleranceRad = degToRad(1.0);  // a closing row vs the first row
// Sanity bounds on one gait cycle (stride=, period= or the period derived from a time file) and on the time
// step between two rows (for a % file, at its stride); values outside are refused naming the row and value.
inline constexpr double kMinProfilePeriodS = 0.05;
inline constexpr double kMaxProfilePeriodS = 60.0;
inline constexpr double kMinProfileTimeStepS = 1e-6;  // the longest step is kMaxProfilePeriodS
// Steps within this fraction of their mean count as evenly spaced (times printed with few decimals: 1/30 s
// steps as 0.0333 and 0.0334); only then may a time file's last row close the cycle without period=.
inline constexpr double kProfileUniformStepTolerance = 0.01;
// Only this much of the start of a file is checked for being text (UTF-8, no NUL or control bytes).
inline constexpr std::size_t kProfileTextCheckBytes = 1024;

// The bytes of a profile file, after the checks every load makes (it exists, is a regular file, is at most
// kMaxProfileFileBytes). Throws ProfileError naming the path (the file name for the size).
std::string readProfileFile(const std::filesystem::path& path);

// Whether a file's time axis is time in s or % of the gait cycle, from its header and the mapping alone
// (no data row is read): a caller that offers a stride can tell whether it applies before loading.
// Throws ProfileError as the loader would for the text, the mapping or the header.
enum class ProfileTimeAxis { Seconds, PctOfCycle };
ProfileTimeAxis profileTimeAxis(std::string_view text, const std::string& source_name, const ColumnMapping& mapping);

// Reads and validates a profile file. Errors name the file by its file name. Throws ProfileError.
GaitProfile loadGaitProfileCsv(const std::filesystem::path& path, const ColumnMapping& mapping,
                               const ProfileLimits& limits = {});
// The same from text already in memory; source_name stands for the file in errors and in the profile.
GaitProfile parseGaitProfileCsv(std::string_view text, std::string source_name, const ColumnMapping& mapping,
                                const ProfileLimits& limits = {});

}  // namespace rrf
