// The guided calibration session of fieldtrackd (interfaces.md §3, `calib start|sight|solve|commit|
// abort|check`) as pure logic: a state machine over commands, encoder samples and explicit `now`
// instants. No sockets, no JSON, no logging, no clock reads: the daemon core feeds it every driver
// sample and a periodic poll, the control socket turns its plain structs into replies, and the
// store persists what commit hands out. docs/calibration-session.md has the full story.
//
// States and commands (a sight in progress is a sub-state of any state, at most one at a time):
//
//   command         | idle            | collecting          | solved              | sight in progress
//   ----------------+-----------------+---------------------+---------------------+------------------
//   start           | -> collecting   | wrong_state         | wrong_state         | busy
//   begin_sight     | wrong_state     | starts a sight      | starts a sight      | busy
//   (sight done)    |                 | stays collecting    | -> collecting       |
//   cancel_sight    | wrong_state     | wrong_state         | wrong_state         | ok, no sighting
//   solve           | wrong_state     | -> solved, or error | re-solves           | busy
//   commit          | wrong_state     | wrong_state         | -> idle (installed) | busy
//   abort           | no-op           | -> idle             | -> idle             | cancels, -> idle
//   begin_check     | starts a check  | starts a check      | starts a check      | busy
//   on_sample, poll, progress, status: any state, never an error.
//
// "solved" means the last solve is fresh: a sighting recorded after it returns the session to
// collecting, so commit always installs the solution of exactly the sightings it holds.
//
// Error policy (style.md): the constructor throws std::invalid_argument for an invalid config;
// every command returns a SessionResult and never throws.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "fieldtrack/calib/problem.hpp"
#include "fieldtrack/calib/result.hpp"
#include "fieldtrack/calib/sighting_sigma.hpp"
#include "fieldtrack/session/session_types.hpp"
#include "fieldtrack/transforms/encoder_history.hpp"
#include "fieldtrack/transforms/result.hpp"

namespace fieldtrack::daemon {

/// \brief The `calibration` section of the daemon config.
struct SessionConfig {
  /// Stationarity: over the last stationary_time, the means of its four equal blocks span at most
  /// this much on both axes (azimuth in encoder units, not scaled by cos elevation). Block means
  /// rather than single samples, so that encoder noise (20″ 1σ) does not count as motion.
  double stationary_tolerance_arcsec = 10.0;
  std::chrono::milliseconds stationary_time{1000};
  /// Samples averaged after the turntable has settled.
  int average_samples = 200;
  /// A sight that has not finished this long after it began fails (overridable per sight).
  std::chrono::seconds sight_timeout{60};
  /// A sight fails when no encoder sample arrives for this long.
  std::chrono::milliseconds sample_gap_timeout{2000};
  /// The sighting σ (calib::SightingSigma, docs/config.md): σ² = aim² + encoder²/N + q²/12 for the N
  /// readings averaged, q the driver's count (CalibrationSession::set_encoder_quantum). 1σ of centring
  /// a mark in the camera, per axis (`calibration.aim_sigma_arcsec`).
  double aim_sigma_arcsec = 15.0;
  /// 1σ of the random noise of one encoder reading, per axis (`device.encoder_sigma_arcsec`).
  double encoder_sigma_arcsec = 20.0;
  /// `auto` (docs/solve.md, "Choosing the model"): level, or tilt where the sightings show the
  /// turntable is not level; below 4 distinct points always level.
  calib::Model model = calib::Model::automatic;

  /// \return the first invalid key with its range, e.g. "calibration.average_samples: expected
  ///         1..100000, got 0"; nullopt when valid.
  std::optional<std::string> validate() const;
};

enum class SessionState {
  idle,        ///< no session; checks are possible
  collecting,  ///< started; sightings are being taken (or were added since the last solve)
  solved,      ///< the last solve covers every sighting; commit is possible
};

enum class SessionErrorCode {
  wrong_state,     ///< the command is not allowed in this state (see the table above)
  busy,            ///< a sight or check is in progress
  bad_input,       ///< invalid points, unknown point id, invalid timeout or live calibration
  not_solvable,    ///< calib::solve refused; calib_code and reason say why
  install_failed,  ///< commit's install callback failed; the session stays solved
};

struct SessionError {
  SessionErrorCode code = SessionErrorCode::wrong_state;
  std::string reason;                          ///< one line a person can act on
  std::optional<calib::ErrorCode> calib_code;  ///< set for not_solvable
};

/// \brief A value or a SessionError.
template <typename T>
using SessionResult = fieldtrack::Result<T, SessionError>;

/// \brief The value of a command that has nothing else to report.
struct Done {};

/// \brief A session sight finished: the sighting is recorded, with the advice that follows.
struct SightingRecorded {
  std::string point_id;
  AveragedAngles averaged;
  int sighting_index = 0;  ///< index of the sighting in the session's problem
  Advice advice;
};

/// \brief A check finished.
struct CheckCompleted {
  std::string point_id;
  AveragedAngles averaged;
  CheckResult check;
};

/// \brief A sight or check that gave up; nothing was recorded.
struct SightFailed {
  SightKind kind = SightKind::sighting;
  std::string point_id;
  SightFailureCode code = SightFailureCode::timeout;
  std::string reason;  ///< e.g. "turntable not stationary within 60 s: azimuth moved 35.2″ ..."
};

/// \brief How a sight ended; on_sample and poll return it exactly once per sight.
using SightOutcome = std::variant<SightingRecorded, CheckCompleted, SightFailed>;

/// \brief What commit hands to the daemon core: persist it, then swap it into the live path.
struct CommitCandidate {
  calib::Problem problem;                 ///< control points, every sighting with its σ, and model
  calib::Solution solution;               ///< calib::solve(problem), fresh
  std::vector<AveragedAngles> sightings;  ///< per sighting of problem, how it was averaged
  UnixTime committed_at{};
};

/// \brief Persists and installs a candidate (the daemon core's store.commit + live swap).
/// \return nullopt when done, else why not (the session then stays solved).
using InstallCalibration = std::function<std::optional<std::string>(const CommitCandidate&)>;

/// \brief What abort ended.
struct Aborted {
  bool ended_session = false;    ///< a session was active
  bool cancelled_sight = false;  ///< a sight or check was in progress
};

/// \brief A snapshot for `calib show` and `status`.
struct SessionStatus {
  SessionState state = SessionState::idle;
  std::optional<SightProgress> sight;
  std::vector<calib::ControlPoint> control_points;
  std::vector<calib::Sighting> sightings;
  std::vector<AveragedAngles> averaged;     ///< per sighting
  std::optional<Advice> advice;             ///< after start and after each sighting
  std::optional<calib::Solution> solution;  ///< the last solve (fresh iff state == solved)
};

class CalibrationSession {
 public:
  /// \throw std::invalid_argument with SessionConfig::validate()'s reason.
  explicit CalibrationSession(SessionConfig config);
  ~CalibrationSession();
  CalibrationSession(CalibrationSession&&) noexcept;
  CalibrationSession& operator=(CalibrationSession&&) noexcept;
  CalibrationSession(const CalibrationSession&) = delete;
  CalibrationSession& operator=(const CalibrationSession&) = delete;

  SessionState state() const;
  bool sight_in_progress() const;
  const SessionConfig& config() const;

  /// \brief The encoder's count (Capabilities::azimuth/elevation_resolution_rad, the larger), 0 while
  /// the driver does not know it. It enters the σ of the sightings and checks taken from now on.
  void set_encoder_quantum(double quantum_rad);
  /// \brief The sighting σ model now: config's aim and encoder σ, the encoder quantum last set.
  calib::SightingSigma sighting_sigma() const;

  /// \brief `calib start --points FILE`: begins a session with these points (ids unique and
  /// non-empty, coordinates finite, at least 2). Does not replace an active session: abort it first.
  /// \return the first advice (which point to sight first).
  SessionResult<Advice> start(std::vector<calib::ControlPoint> points);

  /// \brief `calib sight POINT [--seconds S]`: starts sighting \p point_id. Samples latched before
  /// \p now are ignored. \p timeout overrides config().sight_timeout (1 ms .. 3600 s).
  /// \return the initial progress.
  SessionResult<SightProgress> begin_sight(std::string_view point_id,
                                           std::optional<std::chrono::milliseconds> timeout, UnixTime now);

  /// \brief `calib check POINT`: the same sight, compared with \p live; allowed without a session.
  /// \p point_id is looked up in live.control_points.
  SessionResult<SightProgress> begin_check(std::string_view point_id, const LiveCalibration& live,
                                           std::optional<std::chrono::milliseconds> timeout, UnixTime now);

  /// \brief Feed every driver sample: `on_sample({sample.host_time, sample.angles})`. Samples out of
  /// time order or with non-finite angles are ignored.
  /// \return the outcome when this sample finished the sight in progress, else nullopt.
  std::optional<SightOutcome> on_sample(const transforms::TimedAngles& sample);

  /// \brief Call periodically (e.g. every 100 ms) with the host time: detects the timeout and the
  /// absence of samples when none arrive.
  std::optional<SightOutcome> poll(UnixTime now);

  /// \brief The sight in progress, if any.
  std::optional<SightProgress> progress() const;

  /// \brief Stops the sight or check in progress; nothing is recorded and the state is unchanged.
  SessionResult<Done> cancel_sight();

  /// \brief `calib solve`: calib::solve on the session's sightings. Success moves to solved.
  SessionResult<calib::Solution> solve();

  /// \brief `calib commit`: needs a fresh solve. Calls \p install with the candidate; if it succeeds
  /// the session ends (idle) and the candidate is returned, otherwise install_failed and the session
  /// stays solved, so the operator can retry or abort without losing the sightings. A solution that
  /// is a model misfit (calib::Solution::model_misfit()) is refused with wrong_state unless \p force:
  /// the data do not support it, so it is never installed by default.
  SessionResult<CommitCandidate> commit(UnixTime now, const InstallCalibration& install, bool force = false);

  /// \brief `calib abort`: ends the session and any sight in progress; the live calibration is untouched.
  Aborted abort();

  SessionStatus status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string_view to_string(SessionState state);
std::string_view to_string(SessionErrorCode code);
std::string_view to_string(SightPhase phase);
std::string_view to_string(SightKind kind);
std::string_view to_string(SightFailureCode code);

}  // namespace fieldtrack::daemon
