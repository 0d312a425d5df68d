// The live path: a camera-frame POSE becomes a field-frame TRACK, using the encoder angles
// interpolated at the frame's exposure time and the live calibration (docs/geometry.md, "The live
// chain"). Pure logic on the io_context thread: the history is fed by the driver's samples, the
// calibration is swapped whole between two conversions, so a track uses the old or the new one,
// never a mix.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/protocol/messages.hpp"
#include "fieldtrack/transforms/chain.hpp"
#include "fieldtrack/transforms/chain_jacobian.hpp"
#include "fieldtrack/transforms/encoder_history.hpp"
#include "fieldtrack/transforms/track_covariance.hpp"
#include "sample_uncertainty.hpp"

namespace fieldtrack::daemon {

using StationCovariance = Eigen::Matrix<double, transforms::kStationParams, transforms::kStationParams>;

/// The calibration the live path converts with: immutable once published.
struct LiveStation {
  std::string id;
  transforms::StationPose station;
  /// The solution's covariance in the order of transforms::kStationParams; zero rows and columns
  /// for the parameters the model did not solve (the tilt terms of a level solution).
  StationCovariance covariance = StationCovariance::Zero();
};

/// \brief The live form of a solved calibration.
std::shared_ptr<const LiveStation> make_live_station(std::string id, const calib::Solution& solution);

/// Which encoder angles a POSE is converted with.
enum class TimeAlignment {
  interpolate,  ///< the angles at the POSE's t_ns (the point of the daemon)
  latest,       ///< the newest sample whatever t_ns says: lags a moving turntable by the vision latency;
                ///< for a vision system whose t_ns cannot be trusted, and to measure what alignment buys
};

/// \brief The error model's defaults (docs/config.md): 90 °/s² of angular acceleration, a vision
/// system good to 30 µrad across and 0.1 % of range along its axis. The encoder's noise is the
/// device's (device.encoder_sigma_arcsec, filled in with the config) and its count the driver's.
transforms::TrackErrorModel default_track_errors();

struct LivePathConfig {
  transforms::HistoryLimits limits;  // extrapolation bound, gap length
  TimeAlignment alignment = TimeAlignment::interpolate;
  std::size_t history_capacity = 8192;
  transforms::RigidTransform T_E_C = transforms::default_T_E_C();
  /// A TRACK whose angles may be off by more than this, its samples' time uncertainty times the
  /// turntable's angular rate at t_ns, is `time_uncertain` (live.max_time_error_deg).
  double max_time_error_deg = 0.005;
  /// So is one whose samples' time uncertainty alone exceeds this, whatever the rate
  /// (live.max_time_uncertainty_ms).
  std::chrono::nanoseconds max_time_uncertainty{std::chrono::milliseconds(2)};
  /// The errors behind each TRACK's covariance that the calibration does not carry (the encoder's
  /// count comes from the driver: LivePath::set_encoder_quantum).
  transforms::TrackErrorModel errors = default_track_errors();
  /// A POSE newer than the newest sample waits up to this long for the next one, so that it is
  /// interpolated (live.max_wait_ms; 0: never waits). The daemon does the waiting (pose_wait.hpp).
  std::chrono::nanoseconds max_wait{0};

  /// \brief nullopt when valid, else `<key>: expected RANGE, got VALUE`, named by the config keys
  /// (`live.max_gap_ms`, `camera.lever_arm_m[2]`) that fill this struct.
  std::optional<std::string> validate() const;
};

struct LivePathCounters {
  std::uint64_t samples = 0;
  std::uint64_t samples_out_of_order = 0;
  std::uint64_t time_scale_changes = 0;  // wall-clock steps after which the history started again
  std::uint64_t tracks = 0;
  std::uint64_t tracks_by_status[6] = {};  // indexed by TrackStatus
};

class LivePath {
 public:
  explicit LivePath(const LivePathConfig& config);

  /// \brief Adds an encoder sample (docs/geometry.md angles at its host time). Out-of-order samples are
  /// counted and ignored.
  void on_sample(const transforms::TimedAngles& sample);
  /// \brief How far the time stamps of the samples added from now on may be off (the driver's
  /// per-sample figure: the clock mapping's uncertainty, or half a polled reply's time bracket);
  /// nullopt: the driver cannot say, and only the alignment itself is judged.
  void set_time_uncertainty(std::optional<std::chrono::nanoseconds> uncertainty);
  /// \brief The host's UNIX time scale was stepped (host_clock.hpp): the samples kept are in the
  /// old one and are forgotten, so that the new ones are not refused as out of order (a step back)
  /// or bridged to the old ones (a step ahead). Counted.
  void time_scale_changed();

  /// \brief The encoder's count in radians (the driver's resolution, the larger of the two axes); 0
  /// while unknown.
  void set_encoder_quantum(double quantum_rad);

  /// \brief Replaces the live calibration (nullptr: uncalibrated).
  void set_calibration(std::shared_ptr<const LiveStation> calibration);
  const std::shared_ptr<const LiveStation>& calibration() const { return calibration_; }

  /// \brief The TRACK for one POSE (seq left 0: the publisher numbers per destination). Always
  /// produces a track; `status` says when it is not to be trusted, worst first: no_encoder,
  /// stale_encoder (newest sample too old, frame before the history, or in a gap where the device
  /// was away), uncalibrated (position then in the turntable base frame R), time_uncertain (the
  /// angles' time may be off by more than the config's bounds allow), extrapolated, ok.
  TrackMessage convert(const PoseMessage& pose);

  const transforms::EncoderHistory& history() const { return history_; }
  const LivePathCounters& counters() const { return counters_; }

 private:
  LivePathConfig config_;
  transforms::EncoderHistory history_;
  SampleUncertainty uncertainty_;                 // per sample, beside history_
  std::chrono::nanoseconds next_uncertainty_{0};  // for the samples to come
  std::shared_ptr<const LiveStation> calibration_;
  transforms::FieldChain chain_;                                      // station of calibration_, cached T_G_R
  StationCovariance station_covariance_ = StationCovariance::Zero();  // of calibration_
  transforms::TrackErrorModel errors_;                                // config's, with the driver's count
  LivePathCounters counters_;
};

}  // namespace fieldtrack::daemon
