// The calib.* control commands over the session and the store (see calibration_service.hpp and
// docs/protocol.md §9).
#include "calibration_service.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>
#include <utility>

#include "fieldtrack/drivers/host_clock.hpp"
#include "fieldtrack/protocol/json_fields.hpp"
#include "fieldtrack/protocol/problem_json.hpp"
#include "fieldtrack/transforms/angles.hpp"
#include "session_json.hpp"

namespace fieldtrack::daemon {

namespace {

using control::ErrorCode;
using Json = nlohmann::json;

ErrorCode error_code(SessionErrorCode code) {
  switch (code) {
    case SessionErrorCode::wrong_state:
      return ErrorCode::wrong_state;
    case SessionErrorCode::busy:
      return ErrorCode::busy;
    case SessionErrorCode::bad_input:
      return ErrorCode::bad_args;
    case SessionErrorCode::not_solvable:
    case SessionErrorCode::install_failed:
      break;
  }
  return ErrorCode::failed;
}

void fail(const std::shared_ptr<ControlReply>& reply, const SessionError& error) {
  reply->fail(error_code(error.code), error.reason);
}

std::string who(const ControlReply& reply) {
  const auto& p = reply.peer();
  return "uid " + std::to_string(p.uid) + " pid " + std::to_string(p.pid);
}

std::optional<std::chrono::milliseconds> read_timeout(const Json& args) {
  const Json* seconds = json::optional(args, "seconds");
  if (seconds == nullptr || seconds->is_null()) return std::nullopt;
  const double s = json::expect_number(*seconds, "args.seconds");
  if (s < 0.001 || s > 3600.0)
    throw json::FieldError("args.seconds: expected 0.001..3600, got " + seconds->dump());
  return std::chrono::milliseconds(std::llround(s * 1000.0));
}

std::string optional_string(const Json& args, std::string_view key) {
  const Json* value = json::optional(args, key);
  if (value == nullptr || value->is_null()) return {};
  return json::expect_string(*value, json::join("args", key));
}

bool optional_bool(const Json& args, std::string_view key) {
  const Json* value = json::optional(args, key);
  return value != nullptr && json::expect_bool(*value, json::join("args", key));
}

Json commit_json(const StoredCalibration& stored) {
  Json out = station_summary_json(stored.record.solution);
  out["id"] = stored.record.id;
  out["created"] = format_utc(stored.record.created);
  out["file"] = stored.file.string();
  out["note"] = stored.record.note;
  if (!stored.record.rollback_of.empty()) out["rollback_of"] = stored.record.rollback_of;
  return out;
}

UnixTime wall_now() {
  return std::chrono::time_point_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now());
}

}  // namespace

CalibrationService::CalibrationService(const SessionConfig& config, const std::filesystem::path& state_dir,
                                       Install install)
    : session_(config), store_(state_dir), install_(std::move(install)) {
  LatestCalibration latest = store_.latest();
  for (const auto& rejected : latest.rejected) spdlog::warn("calibration store: {}", rejected.reason);
  if (latest.calibration) {
    make_live(std::move(*latest.calibration), "loaded");
  } else {
    load_problem_ = latest.rejected.empty() ? "no calibration committed yet in " + store_.directory().string()
                                            : "no valid calibration: " + latest.rejected.front().reason;
    spdlog::warn("running uncalibrated: {}", load_problem_);
    install_(nullptr);
  }
}

// The commands without arguments refuse any (bad_args), as those with arguments refuse unknown ones:
// a misspelt or imagined option (`calib.abort {"force": true}`) is reported, never silently ignored.
void CalibrationService::register_commands(ControlCommandTable& table) {
  table.add("calib.start",
            [this](const Json& args, const std::shared_ptr<ControlReply>& r) { start(args, r); });
  table.add("calib.sight", [this](const Json& args, const std::shared_ptr<ControlReply>& r) {
    sight(args, r, SightKind::sighting);
  });
  table.add("calib.check", [this](const Json& args, const std::shared_ptr<ControlReply>& r) {
    sight(args, r, SightKind::check);
  });
  table.add("calib.solve", [this](const Json& args, const std::shared_ptr<ControlReply>& r) {
    json::reject_unknown(args, "args", {});
    solve(r);
  });
  table.add("calib.commit",
            [this](const Json& args, const std::shared_ptr<ControlReply>& r) { commit(args, r); });
  table.add("calib.abort", [this](const Json& args, const std::shared_ptr<ControlReply>& r) {
    json::reject_unknown(args, "args", {});
    abort(r);
  });
  table.add("calib.show", [this](const Json& args, const std::shared_ptr<ControlReply>& r) {
    json::reject_unknown(args, "args", {});
    show(r);
  });
  table.add("calib.rollback",
            [this](const Json& args, const std::shared_ptr<ControlReply>& r) { rollback(args, r); });
}

void CalibrationService::start(const Json& args, const std::shared_ptr<ControlReply>& reply) {
  json::reject_unknown(args, "args", {"points"});
  auto points = read_control_points(json::require(args, "args", "points"), "args.points");
  const std::size_t count = points.size();
  auto advice = session_.start(std::move(points));
  if (!advice) return fail(reply, advice.error());
  spdlog::info("calibration session started with {} control points by {}", count, who(*reply));
  reply->finish({{"points", count}, {"advice", advice_json(advice.value())}});
}

void CalibrationService::sight(const Json& args, const std::shared_ptr<ControlReply>& reply, SightKind kind) {
  json::reject_unknown(args, "args", {"point", "seconds"});
  const std::string point = json::expect_string(json::require(args, "args", "point"), "args.point");
  const auto timeout = read_timeout(args);
  const UnixTime now = drivers::host_now();
  if (quantum_source_) session_.set_encoder_quantum(quantum_source_());
  SessionResult<SightProgress> started = [&]() -> SessionResult<SightProgress> {
    if (kind == SightKind::sighting) return session_.begin_sight(point, timeout, now);
    const auto live = live_calibration();
    if (!live) {
      SessionError error;
      error.code = SessionErrorCode::wrong_state;
      error.reason = "no live calibration to check against; commit one first";
      return error;
    }
    return session_.begin_check(point, *live, timeout, now);
  }();
  if (!started) return fail(reply, started.error());
  sight_reply_ = reply;
  spdlog::info("{} of {} started by {}", to_string(kind), point, who(*reply));
  reply->progress(progress_json(started.value()));
}

void CalibrationService::on_sample(const transforms::TimedAngles& sample) {
  if (auto outcome = session_.on_sample(sample)) finish_sight(*outcome);
}

void CalibrationService::poll(UnixTime now) {
  if (auto outcome = session_.poll(now)) return finish_sight(*outcome);
  if (!sight_reply_) return;
  if (sight_reply_->peer_gone()) {
    spdlog::info("sight cancelled: the client that started it went away");
    session_.cancel_sight();
    sight_reply_.reset();
    return;
  }
  if (auto progress = session_.progress()) sight_reply_->progress(progress_json(*progress));
}

void CalibrationService::finish_sight(const SightOutcome& outcome) {
  // The reply is taken first: finishing it may run code that starts the next sight.
  const std::shared_ptr<ControlReply> reply = std::exchange(sight_reply_, nullptr);
  if (const auto* recorded = std::get_if<SightingRecorded>(&outcome)) {
    spdlog::info("sighting {} of {} recorded: az {:.5f}° el {:.5f}° (spread {:.1f}″/{:.1f}″, {} samples); {}",
                 recorded->sighting_index, recorded->point_id,
                 transforms::rad_to_deg(recorded->averaged.angles.azimuth_rad),
                 transforms::rad_to_deg(recorded->averaged.angles.elevation_rad),
                 recorded->averaged.azimuth_spread_arcsec, recorded->averaged.elevation_spread_arcsec,
                 recorded->averaged.sample_count, recorded->advice.summary);
    if (reply) reply->finish(sighting_recorded_json(*recorded));
  } else if (const auto* check = std::get_if<CheckCompleted>(&outcome)) {
    const std::string id = live_ ? live_->record.id : std::string();
    spdlog::info("check of {} against {}: residual az {:.1f}″ el {:.1f}″, {:.2f}σ{}", check->point_id, id,
                 check->check.azimuth_residual_arcsec, check->check.elevation_residual_arcsec,
                 check->check.normalized, check->check.within_3_sigma ? "" : " — OUTSIDE 3σ");
    if (reply) reply->finish(check_json(*check, id));
  } else {
    const auto& failed = std::get<SightFailed>(outcome);
    spdlog::warn("{} of {} failed: {}", to_string(failed.kind), failed.point_id, failed.reason);
    if (reply) reply->fail(ErrorCode::failed, failed.reason);
  }
}

void CalibrationService::solve(const std::shared_ptr<ControlReply>& reply) {
  auto solution = session_.solve();
  if (!solution) return fail(reply, solution.error());
  reply->finish(Json(solution_json(solution.value())));
}

void CalibrationService::commit(const Json& args, const std::shared_ptr<ControlReply>& reply) {
  json::reject_unknown(args, "args", {"note", "force"});
  const std::string note = optional_string(args, "note");
  const bool force = optional_bool(args, "force");
  std::optional<StoredCalibration> stored;
  const auto install = [&](const CommitCandidate& candidate) -> std::optional<std::string> {
    CalibrationRecord record;
    record.created = wall_now();
    record.note = note;
    record.problem = candidate.problem;
    record.solution = candidate.solution;
    auto committed = store_.commit(std::move(record));
    if (!committed) return committed.error().reason;
    stored = std::move(committed).value();
    return std::nullopt;
  };
  auto committed = session_.commit(drivers::host_now(), install, force);
  if (!committed) return fail(reply, committed.error());
  make_live(std::move(*stored), "committed by " + who(*reply));
  reply->finish(commit_json(*live_));
}

void CalibrationService::abort(const std::shared_ptr<ControlReply>& reply) {
  const Aborted aborted = session_.abort();
  if (sight_reply_) std::exchange(sight_reply_, nullptr)->fail(ErrorCode::failed, "cancelled by calib abort");
  if (aborted.ended_session || aborted.cancelled_sight)
    spdlog::info("calibration session aborted by {}", who(*reply));
  reply->finish({{"ended_session", aborted.ended_session}, {"cancelled_sight", aborted.cancelled_sight}});
}

void CalibrationService::show(const std::shared_ptr<ControlReply>& reply) {
  Json out;
  if (live_) {
    const CalibrationRecord& r = live_->record;
    const Eigen::MatrixXd& c = r.solution.covariance;
    Json live;
    live["id"] = r.id;
    live["created"] = format_utc(r.created);
    live["note"] = r.note;
    live["rollback_of"] = r.rollback_of;
    live["age_s"] = seconds(wall_now() - r.created);
    live["problem"] = problem_json(r.problem);
    live["solution"] = solution_json(r.solution);
    live["covariance_xy_m2"] = {{c(calib::kX, calib::kX), c(calib::kX, calib::kY)},
                                {c(calib::kY, calib::kX), c(calib::kY, calib::kY)}};
    out["live"] = std::move(live);
  } else {
    out["live"] = nullptr;
  }
  const SessionStatus status = session_.status();
  if (status.state == SessionState::idle) {
    out["session"] = nullptr;
  } else {
    calib::Problem problem;
    problem.control_points = status.control_points;
    problem.sightings = status.sightings;
    const auto problem_out = problem_json(problem);
    Json session;
    session["state"] = to_string(status.state);
    session["points"] = problem_out["control_points"];
    session["sightings"] = problem_out["sightings"];
    session["advice"] = status.advice ? Json(advice_json(*status.advice)) : Json(nullptr);
    session["solution"] = status.solution ? Json(solution_json(*status.solution)) : Json(nullptr);
    session["sight"] = status.sight ? Json(progress_json(*status.sight)) : Json(nullptr);
    out["session"] = std::move(session);
  }
  Json history = Json::array();
  for (const auto& entry : store_.history())
    history.push_back(Json(history_entry_json(entry, live_ && entry.valid && entry.seq == live_->seq)));
  out["history"] = std::move(history);
  reply->finish(out);
}

void CalibrationService::rollback(const Json& args, const std::shared_ptr<ControlReply>& reply) {
  json::reject_unknown(args, "args", {"id", "note"});
  const std::string id = optional_string(args, "id");
  const std::string note = optional_string(args, "note");
  const auto history = store_.history();
  std::size_t valid = 0;
  bool known = false;
  for (const auto& entry : history) {
    if (!entry.valid) continue;
    ++valid;
    known = known || entry.id == id;
  }
  if (!id.empty() && !known) {
    reply->fail(ErrorCode::bad_args, "args.id: no valid calibration \"" + id + "\" in the store");
    return;
  }
  if (id.empty() && valid < 2) {
    reply->fail(ErrorCode::wrong_state, "no earlier calibration to roll back to");
    return;
  }
  if (live_ && id == live_->record.id) {
    reply->fail(ErrorCode::wrong_state, "calibration " + id + " is live already");
    return;
  }
  auto stored = id.empty() ? store_.rollback(note) : store_.rollback_to(id, note);
  if (!stored) {
    reply->fail(ErrorCode::failed, stored.error().reason);
    return;
  }
  make_live(std::move(stored).value(), "rolled back by " + who(*reply));
  reply->finish(commit_json(*live_));
}

void CalibrationService::make_live(StoredCalibration stored, std::string_view how) {
  const auto& s = stored.record.solution;
  spdlog::info("live calibration {} ({}): station ({:.3f}, {:.3f}, {:.3f}) m, heading {:.5f}° ± {:.5f}°",
               stored.record.id, how, s.station.position_m.x(), s.station.position_m.y(),
               s.station.position_m.z(), transforms::rad_to_deg(s.station.heading_rad),
               transforms::rad_to_deg(s.sigma.heading_rad));
  live_ = std::move(stored);
  load_problem_.clear();
  install_(make_live_station(live_->record.id, live_->record.solution));
}

std::optional<LiveCalibration> CalibrationService::live_calibration() const {
  if (!live_) return std::nullopt;
  const CalibrationRecord& r = live_->record;
  // The covariance every TRACK carries, tilt terms included (a level solution's as auto left them).
  return LiveCalibration{r.solution.station, r.solution.station_covariance(), r.problem.sigma_rad,
                         r.problem.control_points};
}

std::string CalibrationService::reconfigure(const SessionConfig& config) {
  if (session_.state() != SessionState::idle || session_.sight_in_progress())
    return "a calibration session is active (calib abort or commit, then reload)";
  session_ = CalibrationSession(config);
  return {};
}

void CalibrationService::add_status(Json& status) const {
  if (live_) {
    Json c = station_summary_json(live_->record.solution);
    c["id"] = live_->record.id;
    c["created"] = format_utc(live_->record.created);
    c["age_s"] = seconds(wall_now() - live_->record.created);
    status["calibration"] = std::move(c);
  } else {
    status["calibration"] = nullptr;
  }
  status["calibration_problem"] = load_problem_;
  const auto progress = session_.progress();
  const SessionStatus s = session_.status();
  status["session"] = {{"state", to_string(s.state)},
                       {"sightings", s.sightings.size()},
                       {"sight", progress ? Json(progress_json(*progress)) : Json(nullptr)}};
  const auto& counters = store_.counters();
  status["store"] = {{"directory", store_.directory().string()},
                     {"commits", counters.commits},
                     {"rejected_files", counters.rejected_files},
                     {"pruned", counters.pruned},
                     {"stale_temp_removed", counters.stale_temp_removed},
                     {"io_errors", counters.io_errors},
                     {"last_problem", counters.last_problem}};
}

}  // namespace fieldtrack::daemon
