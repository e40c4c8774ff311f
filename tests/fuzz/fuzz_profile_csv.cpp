// libFuzzer: arbitrary text into the gait-profile CSV reader (RFC 4180 quoting, separator detection,
// column mapping, the time axis), under three mappings: % of cycle with a stride, a mapped Fukuchi-style
// export with contact flags, and a time column. A malformed file must end in a ProfileError (with its
// file:line:column), never in a crash, a hang or another exception.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "reference/profile_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  static const rrf::ColumnMapping mappings[] = {
      rrf::parseColumnMapping("stride=1"),
      rrf::parseColumnMapping("pct=pct,stride=0.8,ankle=R_ankle_deg,contact=contact_R"),
      rrf::parseColumnMapping("time=t,ankle=a,mtp=m"),
  };
  for (const rrf::ColumnMapping& m : mappings) {
    try {
      (void)rrf::profileTimeAxis(text, "fuzz.csv", m);
    } catch (const rrf::ProfileError&) {
    }
    try {
      (void)rrf::parseGaitProfileCsv(text, "fuzz.csv", m);
    } catch (const rrf::ProfileError&) {
    }
  }
  return 0;
}
