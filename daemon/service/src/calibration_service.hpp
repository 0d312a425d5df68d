// The calibration side of fieldtrackd: the guided session, the store and the live calibration, and
// the control commands over them (docs/protocol.md §9.2–9.8). It turns the session's plain results
// into replies, keeps the one sight in progress tied to the request that started it (progress
// events while it runs, the result when it ends, cancelled if the client goes away), persists every
// commit before installing it, and hands the live calibration to the live path through a callback.
//
// Threading: everything runs on the daemon's io_context thread, like the session it wraps.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "control_server.hpp"
#include "fieldtrack/service/calibration_store.hpp"
#include "fieldtrack/session/calibration_session.hpp"
#include "live_path.hpp"

namespace fieldtrack::daemon {

class CalibrationService {
 public:
  /// Receives every new live calibration (nullptr: uncalibrated).
  using Install = std::function<void(std::shared_ptr<const LiveStation>)>;

  /// \brief Opens the store (throws std::runtime_error if the state directory is unusable) and
  /// installs its newest valid calibration, or none.
  CalibrationService(const SessionConfig& config, const std::filesystem::path& state_dir, Install install);

  /// \brief Registers calib.start, .sight, .solve, .commit, .abort, .show, .check, .rollback.
  void register_commands(ControlCommandTable& table);

  /// \brief Every driver sample, in time order.
  void on_sample(const transforms::TimedAngles& sample);
  /// \brief About every 100 ms: timeouts, progress events, clients that went away.
  void poll(UnixTime now);

  /// \brief Where the encoder's count comes from (the driver's capabilities; 0 while unknown): asked
  /// at the start of every sight and check, whose σ it enters (calib::SightingSigma).
  void set_encoder_quantum_source(std::function<double()> source) { quantum_source_ = std::move(source); }

  /// \brief Applies a new session config (SIGHUP). Only while no session or sight is active.
  /// \return empty when applied, else why not.
  std::string reconfigure(const SessionConfig& config);

  /// \brief The `calibration`, `calibration_problem`, `session` and `store` members of status.
  void add_status(nlohmann::json& status) const;

  const std::optional<StoredCalibration>& live() const { return live_; }
  const CalibrationStore& store() const { return store_; }

 private:
  void start(const nlohmann::json& args, const std::shared_ptr<ControlReply>& reply);
  void sight(const nlohmann::json& args, const std::shared_ptr<ControlReply>& reply, SightKind kind);
  void solve(const std::shared_ptr<ControlReply>& reply);
  void commit(const nlohmann::json& args, const std::shared_ptr<ControlReply>& reply);
  void abort(const std::shared_ptr<ControlReply>& reply);
  void show(const std::shared_ptr<ControlReply>& reply);
  void rollback(const nlohmann::json& args, const std::shared_ptr<ControlReply>& reply);

  void finish_sight(const SightOutcome& outcome);
  void make_live(StoredCalibration stored, std::string_view how);
  std::optional<LiveCalibration> live_calibration() const;

  CalibrationSession session_;
  CalibrationStore store_;
  Install install_;
  std::optional<StoredCalibration> live_;
  std::string load_problem_;                   ///< why the daemon runs uncalibrated at start, if it does
  std::shared_ptr<ControlReply> sight_reply_;  ///< the request of the sight or check in progress
  std::function<double()> quantum_source_;
};

}  // namespace fieldtrack::daemon
