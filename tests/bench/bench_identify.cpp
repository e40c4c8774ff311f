// The fit of a 60 s excitation trial at 1 kHz (the ankle, a 0.2-3 Hz chirp of 15 deg, on a twin with
// 30 % more CCM friction than the calibrated prior, no drift), on one core (FitOptions::threads = 1),
// default options but for the iteration limit. Prints the seconds, the solver's iterations and how far the two friction estimates
// the fit is judged by landed from the truth.
#include <benchmark/benchmark.h>

#include <cmath>

#include "identify/ccm_identification.hpp"
#include "twin_records.hpp"

namespace {

void BM_FitSixtySecondExcitation(benchmark::State& state) {
  rrf::AxisTwinParams truth = rrf::test::withoutDrift(rrf::defaultAnkleTwin());
  truth.ccm.kappa_eta_Nm *= 1.3;
  truth.ccm.nu_c_Nm_s_per_rad *= 1.3;
  const rrf::AxisRecord rec = rrf::test::chirpOnTwin(truth, 60.0, 21);
  const rrf::AxisTwinParams prior = rrf::test::withoutDrift(rrf::defaultAnkleTwin());
  rrf::FitOptions o;
  o.max_iterations = static_cast<int>(state.range(0));
  rrf::JointFit fit;
  for (auto _ : state) fit = rrf::fitJoint(rrf::Joint::Ankle, {rec}, prior, o);
  state.counters["fit_s"] = fit.seconds;
  state.counters["iterations"] = fit.iterations;
  state.counters["kappa_eta_err_pct"] =
      100.0 * std::abs(fit.identified.ccm.kappa_eta_Nm - truth.ccm.kappa_eta_Nm) / truth.ccm.kappa_eta_Nm;
  state.counters["nu_c_err_pct"] =
      100.0 * std::abs(fit.identified.ccm.nu_c_Nm_s_per_rad - truth.ccm.nu_c_Nm_s_per_rad) / truth.ccm.nu_c_Nm_s_per_rad;
  state.counters["nrmse_joint_pct"] = 100.0 * fit.records.front().joint_angle.nrmse;
}
// The argument: the solver's iteration limit (40, the default; 20, half of it).
BENCHMARK(BM_FitSixtySecondExcitation)->Arg(40)->Arg(20)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
