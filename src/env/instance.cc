#include "env/instance.h"

#include <cstdio>
#include <optional>
#include <string>

#include "common/error.h"
#include "common/log.h"
#include "env/feeder_loads.h"
#include "env/hourly_cache.h"
#include "session/session.h"

namespace gridrl::env {
namespace {

void check_settings(const EnvConfig& config, const data::LoadData* data) {
  std::string why;
  if (!config.IsValid(&why)) throw Error("environment settings: " + why);
  if (data == nullptr || data->rows <= 0) throw Error("environment: no load data");
  if (hours_in_set(config.hours, data->rows, data->minutes_per_row).empty()) {
    char rows[64];
    std::snprintf(rows, sizeof rows, "%d rows of %g min", data->rows, data->minutes_per_row);
    throw Error("environment: the load data " + data->source + " have " + rows +
                ", too few for a " + hour_set_name(config.hours) +
                " set (test days, or test hours of data shorter than 5 days, are every " +
                std::to_string(kTestDayPeriod) + "th; use --hours all)");
  }
}

// The pass through the data's rows in order (hourly_controls.h) on a copy of the feeder of
// its own, from the script's solved state; null when no control can move anything.
std::shared_ptr<const HourlyControls> settle_rows(const FeederSpec& feeder,
                                                  const data::LoadData& data,
                                                  const EnvConfig& config) {
  session::Session session;
  session::load_feeder(&session, feeder);
  session.ensure_solved();
  model::Circuit& circuit = session.circuit();
  const ControlledElements controlled = controlled_elements(circuit);
  if (controlled.transformers.empty() && controlled.capacitors.empty()) return nullptr;
  powerflow::PowerFlow& pf = session.powerflow();
  const FeederLoads loads = bind_feeder_loads(circuit, pf, data);
  const powerflow::SolveOptions options = solve_options_for(config);
  const std::string cache = hourly_cache_directory();
  // The key hashes every value of the data (165 MB on 8500-Node): only when there is a cache.
  const std::string key =
      cache.empty() ? "" : hourly_pass_key(session.interpreter().input_digest(), data, options);
  const ControlState shape = capture_control_state(circuit, controlled);
  std::optional<HourlyControls> pass =
      read_cached_pass(cache, key, shape.taps.size(), shape.capacitor_steps.size(), data.rows);
  if (pass) {
    log::info("regulator pass: " + std::to_string(data.rows) + " rows read from the cache in " +
              cache + " (GRIDRL_CACHE=off recomputes)");
  } else {
    pass = settle_hours_in_order(
        &pf, &circuit, controlled, data.rows, [&](int row) { loads.set_row(&pf, row); }, options);
    write_cached_pass(cache, key, *pass);
  }
  if (!pass->states.empty()) log_state_sharing(*pass);
  return std::make_shared<const HourlyControls>(std::move(*pass));
}

}  // namespace

powerflow::SolveOptions solve_options_for(const EnvConfig& config) {
  powerflow::SolveOptions options;
  options.tolerance = config.tolerance_pu;
  options.max_iterations = config.max_iterations;
  return options;
}

std::shared_ptr<const Instance> make_instance(const FeederSpec& feeder,
                                              std::shared_ptr<const data::LoadData> data,
                                              const EnvConfig& config) {
  check_settings(config, data.get());
  auto instance = std::make_shared<Instance>();
  instance->feeder = feeder;
  instance->config = config;
  instance->data = std::move(data);
  if (config.settle_regulators) instance->hourly = settle_rows(feeder, *instance->data, config);
  return instance;
}

std::shared_ptr<const Instance> with_config(const Instance& base, const EnvConfig& config) {
  const EnvConfig& b = base.config;
  const bool same_rows = config.settle_regulators == b.settle_regulators &&
                         config.tolerance_pu == b.tolerance_pu &&
                         config.max_iterations == b.max_iterations;
  if (!same_rows) return make_instance(base.feeder, base.data, config);
  check_settings(config, base.data.get());
  auto instance = std::make_shared<Instance>(base);
  instance->config = config;
  return instance;
}

}  // namespace gridrl::env
