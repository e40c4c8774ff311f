#include "engine/rig_io.hpp"

namespace rrf {

const char* rigLifecycleName(RigLifecycle s) noexcept {
  switch (s) {
    case RigLifecycle::Unconfigured:
      return "unconfigured";
    case RigLifecycle::Inactive:
      return "inactive";
    case RigLifecycle::Active:
      return "active";
  }
  return "?";
}

std::optional<std::string> RigIo::configure() {
  if (lifecycleState() == RigLifecycle::Active) return std::string("configure: the rig is active: deactivate it first");
  if (auto why = onConfigure()) {
    // Whatever it was before, a bring-up that failed leaves nothing configured.
    lifecycle_.store(RigLifecycle::Unconfigured, std::memory_order_release);
    return "configure: " + *why;
  }
  lifecycle_.store(RigLifecycle::Inactive, std::memory_order_release);
  return std::nullopt;
}

std::optional<std::string> RigIo::activate() {
  const RigLifecycle s = lifecycleState();
  if (s == RigLifecycle::Active) return std::nullopt;
  if (s != RigLifecycle::Inactive)
    return std::string("activate: the rig is ") + rigLifecycleName(s) + ", not configured";
  if (auto why = onActivate()) return "activate: " + *why;
  lifecycle_.store(RigLifecycle::Active, std::memory_order_release);
  return std::nullopt;
}

std::optional<std::string> RigIo::deactivate() {
  if (lifecycleState() != RigLifecycle::Active) return std::nullopt;
  // Inactive even when powering down failed: the engine no longer arms it (its cycle may still run).
  auto why = onDeactivate();
  lifecycle_.store(RigLifecycle::Inactive, std::memory_order_release);
  if (why) return "deactivate: " + *why;
  return std::nullopt;
}

}  // namespace rrf
