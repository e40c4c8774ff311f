#pragma once
// The twin's parameter file (JSON, resources/twin/default-twin.json): every key carries its unit,
// e.g. "inertia_kgm2". A file may set only some keys (the rest keep the calibrated defaults); an
// unknown key, a non-number or an implausible value is an error naming the key, never silently ignored.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "twin/twin_params.hpp"

namespace rrf {

class TwinParamsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

RigTwinParams loadTwinParamsFile(const std::filesystem::path& path);
RigTwinParams parseTwinParams(std::string_view json_text, const std::string& source_name);
std::string twinParamsToJson(const RigTwinParams& p);

// The field a file key names ("ccm.kappa_eta_Nm"), or nullptr; every key of the file, in file order.
double* twinParamField(AxisTwinParams& p, std::string_view key) noexcept;
std::vector<std::string> twinParamKeys();

// Why the parameters cannot describe a physical axis, or nothing.
std::optional<std::string> validate(const AxisTwinParams& p);

}  // namespace rrf
