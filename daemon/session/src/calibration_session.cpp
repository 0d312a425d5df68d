// The guided calibration session's state machine: command checks per state, the sight in progress
// (stationarity.hpp), and the fresh-solve rule of commit. The advice after each sighting
// (session_advice.hpp) and the drift check's maths (drift_check.hpp) live apart; control points are
// checked by calib's own rules. docs/calibration-session.md explains each rule.
#include "fieldtrack/session/calibration_session.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "drift_check.hpp"
#include "fieldtrack/calib/checks.hpp"
#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "session_advice.hpp"
#include "stationarity.hpp"

namespace fieldtrack::daemon {
namespace {

using std::chrono::milliseconds;
using transforms::rad_to_arcsec;

constexpr milliseconds kMaxTimeout = std::chrono::hours(1);

SessionError error(SessionErrorCode code, std::string reason) {
  return {code, std::move(reason), std::nullopt};
}

template <typename Duration>
long long count_ms(Duration d) {
  return static_cast<long long>(std::chrono::duration_cast<milliseconds>(d).count());
}

// (min, max]: for a tolerance, where any positive value means something.
std::optional<std::string> check_above(const char* key, double value, double min, double max) {
  if (std::isfinite(value) && value > min && value <= max) return std::nullopt;
  return fmt::format("calibration.{}: expected > {:g} and <= {:g}, got {:g}", key, min, max, value);
}

std::optional<std::string> check_range(const char* key, double value, double min, double max) {
  if (std::isfinite(value) && value >= min && value <= max) return std::nullopt;
  return fmt::format("calibration.{}: expected {:g}..{:g}, got {:g}", key, min, max, value);
}

// Bounds and value in the duration's own unit, which the key names (stationary_time_ms, ...).
template <typename Duration>
std::optional<std::string> check_range(const char* key, Duration value, Duration min, Duration max) {
  if (value >= min && value <= max) return std::nullopt;
  return fmt::format("calibration.{}: expected {}..{}, got {}", key, static_cast<long long>(min.count()),
                     static_cast<long long>(max.count()), static_cast<long long>(value.count()));
}

// A session needs two points to start; each point must pass calib's own checks.
std::optional<std::string> validate_points(const std::vector<calib::ControlPoint>& points) {
  if (points.size() < 2) return fmt::format("control_points: need at least 2 points, got {}", points.size());
  if (auto e = calib::check_control_points(points)) return e->reason;
  return std::nullopt;
}

const calib::ControlPoint* find_point(const std::vector<calib::ControlPoint>& points, std::string_view id) {
  for (const calib::ControlPoint& p : points) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

std::string list_ids(const std::vector<calib::ControlPoint>& points) {
  std::string out;
  for (const calib::ControlPoint& p : points) out += (out.empty() ? "" : ", ") + p.id;
  return out;
}

}  // namespace

std::optional<std::string> SessionConfig::validate() const {
  using std::chrono::seconds;
  if (auto e = check_above("stationary_tolerance_arcsec", stationary_tolerance_arcsec, 0.0, 3600.0)) return e;
  if (auto e = check_range("stationary_time_ms", stationary_time, milliseconds(100), milliseconds(60000))) {
    return e;
  }
  if (average_samples < 1 || average_samples > 100000) {
    return fmt::format("calibration.average_samples: expected 1..100000, got {}", average_samples);
  }
  if (auto e = check_range("sight_timeout_s", sight_timeout, seconds(1), seconds(3600))) return e;
  if (sight_timeout <= stationary_time) {
    return fmt::format("calibration.sight_timeout_s: must exceed stationary_time_ms ({} ms), got {} s",
                       count_ms(stationary_time), static_cast<long long>(sight_timeout.count()));
  }
  if (auto e =
          check_range("sample_gap_timeout_ms", sample_gap_timeout, milliseconds(100), milliseconds(60000))) {
    return e;
  }
  if (auto e = check_range("aim_sigma_arcsec", aim_sigma_arcsec, 0.0, 3600.0)) return e;
  if (!(std::isfinite(encoder_sigma_arcsec) && encoder_sigma_arcsec >= 0.0 &&
        encoder_sigma_arcsec <= 3600.0)) {
    return fmt::format("device.encoder_sigma_arcsec: expected 0..3600, got {:g}", encoder_sigma_arcsec);
  }
  if (!(aim_sigma_arcsec > 0.0 || encoder_sigma_arcsec > 0.0)) {
    return std::string(
        "calibration.aim_sigma_arcsec and device.encoder_sigma_arcsec: both 0; a sighting needs a σ > 0");
  }
  if (model != calib::Model::level && model != calib::Model::tilt && model != calib::Model::automatic) {
    return fmt::format("calibration.model: expected \"level\", \"tilt\" or \"auto\", got {}",
                       static_cast<int>(model));
  }
  return std::nullopt;
}

struct CalibrationSession::Impl {
  struct Check {
    LiveCalibration live;
    detail::DriftTarget target;
  };
  struct Sight {
    SightKind kind = SightKind::sighting;
    std::string point_id;
    detail::SightTracker tracker;
    std::optional<Check> check;
  };

  SessionConfig config;
  SessionState state = SessionState::idle;
  std::vector<calib::ControlPoint> points;
  std::vector<calib::Sighting> sightings;
  std::vector<AveragedAngles> averaged;
  std::optional<Advice> advice;
  std::optional<calib::Solution> solution;
  std::optional<Sight> sight;
  double quantum_rad = 0.0;  ///< the encoder's count, as the driver last reported it

  calib::SightingSigma sighting_sigma() const {
    return {transforms::arcsec_to_rad(config.aim_sigma_arcsec),
            transforms::arcsec_to_rad(config.encoder_sigma_arcsec), quantum_rad};
  }

  // Each sighting carries its own σ (its N, the count when it was taken); the problem's σ is what a
  // sighting of config().average_samples readings would have now, for the advice before any sighting.
  calib::Problem problem() const {
    calib::Problem p;
    p.control_points = points;
    p.sightings = sightings;
    p.sigma_rad = sighting_sigma().of_average(config.average_samples);
    p.model = config.model;
    return p;
  }

  std::optional<SessionError> busy(const char* command) const {
    if (!sight) return std::nullopt;
    return error(SessionErrorCode::busy,
                 fmt::format("{}: busy: a {} of {} is in progress (cancel it or wait)", command,
                             sight->kind == SightKind::check ? "check" : "sight", sight->point_id.c_str()));
  }

  std::optional<SessionError> needs_session(const char* command) const {
    if (state != SessionState::idle) return std::nullopt;
    return error(
        SessionErrorCode::wrong_state,
        fmt::format("{}: wrong state: no calibration session (start one with calib start --points FILE)",
                    command));
  }

  SessionResult<detail::SightSettings> settings(std::optional<milliseconds> timeout) const {
    const milliseconds t = timeout.value_or(std::chrono::duration_cast<milliseconds>(config.sight_timeout));
    if (t < milliseconds(1) || t > kMaxTimeout) {
      return error(SessionErrorCode::bad_input,
                   fmt::format("timeout: expected 1..{} ms, got {} ms", count_ms(kMaxTimeout), count_ms(t)));
    }
    detail::SightSettings s;
    s.tolerance_rad = transforms::arcsec_to_rad(config.stationary_tolerance_arcsec);
    s.stationary_time = config.stationary_time;
    s.average_samples = config.average_samples;
    s.timeout = t;
    s.gap_timeout = config.sample_gap_timeout;
    return s;
  }

  SightProgress progress_of(const Sight& s) const {
    const detail::SightTracker& t = s.tracker;
    SightProgress p;
    p.kind = s.kind;
    p.point_id = s.point_id;
    p.phase = t.phase();
    p.stationary_for = std::chrono::duration_cast<milliseconds>(t.stationary_for());
    p.stationary_required = config.stationary_time;
    p.samples_averaged = t.samples_averaged();
    p.samples_required = config.average_samples;
    if (const double az = t.azimuth_motion_rad(), el = t.elevation_motion_rad(); std::isfinite(az + el)) {
      p.azimuth_motion_arcsec = rad_to_arcsec(az);
      p.elevation_motion_arcsec = rad_to_arcsec(el);
    }
    p.restarts = t.restarts();
    p.elapsed = std::chrono::duration_cast<milliseconds>(t.elapsed());
    p.timeout = std::chrono::duration_cast<milliseconds>(t.settings().timeout);
    return p;
  }

  std::optional<SightOutcome> finish_if_done(detail::SightStatus status);
  SightingRecorded record(const std::string& point_id, const AveragedAngles& a);

  // Back to idle: no session, no sight; the config stays.
  void reset() {
    state = SessionState::idle;
    points.clear();
    sightings.clear();
    averaged.clear();
    advice.reset();
    solution.reset();
    sight.reset();
  }
};

std::optional<SightOutcome> CalibrationSession::Impl::finish_if_done(detail::SightStatus status) {
  if (status == detail::SightStatus::running) return std::nullopt;
  Sight done = std::move(*sight);
  sight.reset();
  if (status == detail::SightStatus::failed) {
    return SightFailed{done.kind, done.point_id, done.tracker.failure_code(), done.tracker.failure_reason()};
  }
  const AveragedAngles& a = done.tracker.result();
  if (done.kind == SightKind::check) {
    return CheckCompleted{done.point_id, a,
                          detail::drift_residual(done.check->live, done.check->target, a,
                                                 sighting_sigma().of_average(a.sample_count))};
  }
  return record(done.point_id, a);
}

SightingRecorded CalibrationSession::Impl::record(const std::string& point_id, const AveragedAngles& a) {
  sightings.push_back({point_id, a.angles, sighting_sigma().of_average(a.sample_count)});
  averaged.push_back(a);
  state = SessionState::collecting;  // a solve no longer covers every sighting
  advice = detail::make_advice(problem());
  return SightingRecorded{point_id, a, static_cast<int>(sightings.size()) - 1, *advice};
}

CalibrationSession::CalibrationSession(SessionConfig config) : impl_(std::make_unique<Impl>()) {
  if (auto e = config.validate()) throw std::invalid_argument(*e);
  impl_->config = config;
}

CalibrationSession::~CalibrationSession() = default;
CalibrationSession::CalibrationSession(CalibrationSession&&) noexcept = default;
CalibrationSession& CalibrationSession::operator=(CalibrationSession&&) noexcept = default;

SessionState CalibrationSession::state() const {
  return impl_->state;
}
bool CalibrationSession::sight_in_progress() const {
  return impl_->sight.has_value();
}
const SessionConfig& CalibrationSession::config() const {
  return impl_->config;
}
void CalibrationSession::set_encoder_quantum(double quantum_rad) {
  impl_->quantum_rad = std::isfinite(quantum_rad) && quantum_rad > 0.0 ? quantum_rad : 0.0;
}
calib::SightingSigma CalibrationSession::sighting_sigma() const {
  return impl_->sighting_sigma();
}

SessionResult<Advice> CalibrationSession::start(std::vector<calib::ControlPoint> points) {
  if (auto e = impl_->busy("start")) return *e;
  if (impl_->state != SessionState::idle) {
    return error(SessionErrorCode::wrong_state,
                 fmt::format("start: wrong state: a session is active ({} sightings); abort it first",
                             impl_->sightings.size()));
  }
  if (auto e = validate_points(points)) return error(SessionErrorCode::bad_input, *e);
  impl_->points = std::move(points);
  impl_->sightings.clear();
  impl_->averaged.clear();
  impl_->solution.reset();
  impl_->state = SessionState::collecting;
  impl_->advice = detail::make_advice(impl_->problem());
  return *impl_->advice;
}

SessionResult<SightProgress> CalibrationSession::begin_sight(std::string_view point_id,
                                                             std::optional<milliseconds> timeout,
                                                             UnixTime now) {
  if (auto e = impl_->busy("sight")) return *e;
  if (auto e = impl_->needs_session("sight")) return *e;
  if (!find_point(impl_->points, point_id)) {
    return error(SessionErrorCode::bad_input,
                 fmt::format("sight: unknown point \"{}\" (points: {})", point_id, list_ids(impl_->points)));
  }
  SessionResult<detail::SightSettings> settings = impl_->settings(timeout);
  if (!settings) return settings.error();
  impl_->sight.emplace(Impl::Sight{
      SightKind::sighting, std::string(point_id), detail::SightTracker(settings.value(), now), {}});
  return impl_->progress_of(*impl_->sight);
}

SessionResult<SightProgress> CalibrationSession::begin_check(std::string_view point_id,
                                                             const LiveCalibration& live,
                                                             std::optional<milliseconds> timeout,
                                                             UnixTime now) {
  if (auto e = impl_->busy("check")) return *e;
  const calib::ControlPoint* point = find_point(live.control_points, point_id);
  if (!point) {
    return error(SessionErrorCode::bad_input,
                 fmt::format("check: unknown point \"{}\" (points of the live calibration: {})", point_id,
                             list_ids(live.control_points)));
  }
  auto target = detail::drift_target(*point, live);
  if (!target) return error(SessionErrorCode::bad_input, target.error());
  SessionResult<detail::SightSettings> settings = impl_->settings(timeout);
  if (!settings) return settings.error();
  impl_->sight.emplace(Impl::Sight{SightKind::check, std::string(point_id),
                                   detail::SightTracker(settings.value(), now),
                                   Impl::Check{live, target.value()}});
  return impl_->progress_of(*impl_->sight);
}

std::optional<SightOutcome> CalibrationSession::on_sample(const transforms::TimedAngles& sample) {
  if (!impl_->sight) return std::nullopt;
  return impl_->finish_if_done(impl_->sight->tracker.on_sample(sample));
}

std::optional<SightOutcome> CalibrationSession::poll(UnixTime now) {
  if (!impl_->sight) return std::nullopt;
  return impl_->finish_if_done(impl_->sight->tracker.poll(now));
}

std::optional<SightProgress> CalibrationSession::progress() const {
  if (!impl_->sight) return std::nullopt;
  return impl_->progress_of(*impl_->sight);
}

SessionResult<Done> CalibrationSession::cancel_sight() {
  if (!impl_->sight) {
    return error(SessionErrorCode::wrong_state, "cancel: wrong state: no sight or check is in progress");
  }
  impl_->sight.reset();
  return Done{};
}

SessionResult<calib::Solution> CalibrationSession::solve() {
  if (auto e = impl_->busy("solve")) return *e;
  if (auto e = impl_->needs_session("solve")) return *e;
  calib::Result<calib::Solution> solved = calib::solve(impl_->problem());
  if (!solved) {
    return SessionError{SessionErrorCode::not_solvable, "solve: " + solved.error().reason,
                        solved.error().code};
  }
  impl_->solution = solved.value();
  impl_->state = SessionState::solved;
  return std::move(solved).value();
}

SessionResult<CommitCandidate> CalibrationSession::commit(UnixTime now, const InstallCalibration& install,
                                                          bool force) {
  if (auto e = impl_->busy("commit")) return *e;
  if (auto e = impl_->needs_session("commit")) return *e;
  if (impl_->state != SessionState::solved) {
    return error(SessionErrorCode::wrong_state,
                 impl_->solution
                     ? "commit: wrong state: sightings were added since the last solve; solve again"
                     : "commit: wrong state: nothing solved yet; solve first");
  }
  if (impl_->solution->model_misfit() && !force) {
    return error(SessionErrorCode::wrong_state,
                 "commit: refused: the solution is a model misfit (its first warning says why); solve "
                 "again with the model it suggests, or re-sight, or commit with force to install it anyway");
  }
  CommitCandidate candidate{impl_->problem(), *impl_->solution, impl_->averaged, now};
  if (std::optional<std::string> failed = install(candidate)) {
    return error(SessionErrorCode::install_failed, "commit: " + *failed);
  }
  impl_->reset();
  return candidate;
}

Aborted CalibrationSession::abort() {
  Aborted out{impl_->state != SessionState::idle, impl_->sight.has_value()};
  impl_->reset();
  return out;
}

SessionStatus CalibrationSession::status() const {
  SessionStatus s;
  s.state = impl_->state;
  s.sight = progress();
  s.control_points = impl_->points;
  s.sightings = impl_->sightings;
  s.averaged = impl_->averaged;
  s.advice = impl_->advice;
  s.solution = impl_->solution;
  return s;
}

std::string_view to_string(SessionState state) {
  switch (state) {
    case SessionState::idle:
      return "idle";
    case SessionState::collecting:
      return "collecting";
    case SessionState::solved:
      return "solved";
  }
  return "unknown";
}

std::string_view to_string(SessionErrorCode code) {
  switch (code) {
    case SessionErrorCode::wrong_state:
      return "wrong_state";
    case SessionErrorCode::busy:
      return "busy";
    case SessionErrorCode::bad_input:
      return "bad_input";
    case SessionErrorCode::not_solvable:
      return "not_solvable";
    case SessionErrorCode::install_failed:
      return "install_failed";
  }
  return "unknown";
}

std::string_view to_string(SightPhase phase) {
  return phase == SightPhase::settling ? "settling" : "averaging";
}

std::string_view to_string(SightKind kind) {
  return kind == SightKind::sighting ? "sighting" : "check";
}

std::string_view to_string(SightFailureCode code) {
  return code == SightFailureCode::timeout ? "timeout" : "no_samples";
}

}  // namespace fieldtrack::daemon
