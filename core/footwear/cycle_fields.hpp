#pragma once
// One descriptor per per-joint cycle figure (JointCycleMetrics): its stored and exported name, its SI
// unit, what people read, and the member it lives in. The workspace's columns, the CSV export, the
// report's tables and the workbench's trend plots all walk this one list.
#include <array>

#include "footwear/cycle_metrics.hpp"

namespace rrf {

struct CycleField {
  const char* name;   // column and CSV name, with its unit: "bending_stiffness_Nm_per_rad"
  const char* unit;   // SI: "N m/rad"
  const char* label;  // for people: "bending stiffness"
  double JointCycleMetrics::*member;
};

inline constexpr std::array<CycleField, 14> kCycleFields{{
    {"angle_max_rad", "rad", "peak angle", &JointCycleMetrics::angle_max_rad},
    {"angle_min_rad", "rad", "lowest angle", &JointCycleMetrics::angle_min_rad},
    {"torque_max_Nm", "N m", "peak torque", &JointCycleMetrics::torque_max_Nm},
    {"torque_min_Nm", "N m", "lowest torque", &JointCycleMetrics::torque_min_Nm},
    {"contact_duration_s", "s", "contact duration", &JointCycleMetrics::contact_duration_s},
    {"swing_angle_rmse_rad", "rad", "swing angle RMSE", &JointCycleMetrics::swing_angle_rmse_rad},
    {"contact_angle_rmse_rad", "rad", "contact angle RMSE", &JointCycleMetrics::contact_angle_rmse_rad},
    {"contact_torque_rmse_Nm", "N m", "contact torque RMSE", &JointCycleMetrics::contact_torque_rmse_Nm},
    {"swing_command_rms_Nm", "N m", "swing command RMS", &JointCycleMetrics::swing_command_rms_Nm},
    {"contact_command_rms_Nm", "N m", "contact command RMS", &JointCycleMetrics::contact_command_rms_Nm},
    {"energy_loop_J", "J", "energy dissipated", &JointCycleMetrics::energy_loop_J},
    {"bending_stiffness_Nm_per_rad", "N m/rad", "bending stiffness", &JointCycleMetrics::bending_stiffness_Nm_per_rad},
    {"stiffness_fit_r2", "1", "stiffness fit r^2", &JointCycleMetrics::stiffness_fit_r2},
    {"dynamic_stiffness_Nm_per_rad", "N m/rad", "dynamic stiffness", &JointCycleMetrics::dynamic_stiffness_Nm_per_rad},
}};

}  // namespace rrf
