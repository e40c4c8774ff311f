#pragma once
// One trial of rrf-trial on the engine (engine_types.hpp) over the rig --bus names: the in-process
// twin or the twin over a virtual CAN bus on the engine's simulated clock (as fast as the machine
// allows), or drives on a SocketCAN interface in real time. It is the same engine configuration
// (engineConfigFor), the same sequence (runTrialSequence) and the same figures (TrialMetricsSink) as
// every other trial; with a workspace it is recorded through a SampleHub and a TrialRecorder exactly
// as a trial the GUI records, so `rrf-trial compare` later prints the same RMSE.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine_types.hpp"
#include "rig/rig_factory.hpp"
#include "trial/recorder.hpp"
#include "trial/sim_trial.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_metadata.hpp"

namespace rrf::cli {

struct EngineTrialSpec {
  SimTrialConfig trial;  // controller, mode, joints (references, gains), twin, duration, rate, seed
  TrialContext context;  // operator, footwear, notes, tags, profile; the rest is filled in here
  // The rig (--bus): the in-process twin (default), the twin over a virtual CAN bus with two simulated
  // CiA 402 drives, or drives on a SocketCAN interface (then the engine runs in real time: the drives
  // live in other processes or are real). can_log: a candump -L traffic log (CAN rigs).
  hw::RigKind rig = hw::RigKind::Twin;
  std::string iface = "can0";
  std::string can_log;
  std::string drive_config;  // the per-drive configuration file (hw::RigSpec::drive_config_path)
  // How long a CAN rig may take to bring its drives up before the trial is refused: about 50 SDO
  // transfers per drive, each up to a few hundred ms on a slow drive.
  double bring_up_timeout_s = 20.0;
  hw::MasterTimeouts master_timeouts{};  // --sdo-timeout-ms, --sdo-retries, --boot-timeout-ms, --nmt-retries
};

struct EngineTrialOutcome {
  TrialId id;
  SimTrialResult result;  // metrics, per-joint figures, the trip
  RecorderStatus recorder;
  std::uint64_t samples = 0;
  std::uint64_t events = 0;
  std::string rig_description;
  std::uint64_t can_frames_logged = 0;   // --can-log: frames written
  std::uint64_t can_frames_dropped = 0;  // --can-log: frames the logger's queue could not take
  double bring_up_s = 0.0;               // CAN rigs: time until the drives were ready
  std::string bring_up_log;              // CAN rigs: every drive's bring-up, a step per line
  std::vector<std::string> eds_report;   // --drive-config with EDS files: each drive against its EDS
};

// Stands between the hub and the recorder (a durability run: the cycle figures and the choice of the
// cycles whose raw samples are kept, footwear/durability_recorder.hpp).
class RecordingFilter {
 public:
  virtual ~RecordingFilter() = default;
  // Called once the trial is begun in the workspace (recorder null without one): the sink the hub feeds
  // instead of the recorder.
  virtual SampleSink& attach(TrialRecorder* recorder, TrialId trial) = 0;
  // After the engine stopped and the hub was pumped for the last time, before the recorder finishes.
  virtual void finish() = 0;
  // Asked between chunks of running cycles: true ends the trial there.
  virtual bool shouldStop() { return false; }
};

// Throws std::invalid_argument for a configuration the engine refuses, TrialStoreError when the
// workspace refuses the trial, hw::RigSetupError when the rig cannot be built or its drives do not come
// up (with every drive's reason); a write failure during the trial stops it and is reported in
// outcome.recorder (state Failed, error). store may be null: the trial is run and measured, not saved.
EngineTrialOutcome runEngineTrial(const EngineTrialSpec& spec, TrialStore* store, RecordingFilter* filter = nullptr);

}  // namespace rrf::cli
