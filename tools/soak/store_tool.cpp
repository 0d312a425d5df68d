// fieldtrack-soak-store: the calibration store driven directly, for the power-cut simulation
// (power_cut.py, docs/soak.md). It runs the daemon's own CalibrationStore code, so the system calls
// strace records from `commit` are those of a daemon's commit, and `load` reads a directory exactly
// as the daemon does at start (stale temp files removed, newest valid record, rejected files named).
//   seed STATE_DIR COUNT PROBLEM.json...  solve each problem, commit COUNT records cycling through them
//   commit STATE_DIR                      one full commit (calib.rollback's: a copy of the record
//                                         before the live one), prints {"id","seq"}
//   load STATE_DIR...                     one JSON line per directory: {"dir","id","seq","rejected"}
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fieldtrack/calib/solve.hpp"
#include "fieldtrack/protocol/solve_json.hpp"
#include "fieldtrack/service/calibration_store.hpp"
#include "program_options.hpp"

namespace {

namespace po = fieldtrack::program_options;
using Json = nlohmann::json;
using fieldtrack::daemon::CalibrationStore;

int seed(const std::string& state_dir, int count, const std::vector<std::string>& problems) {
  std::vector<fieldtrack::daemon::CalibrationRecord> records;
  for (const auto& file : problems) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) throw std::runtime_error("cannot read " + file);
    auto problem = fieldtrack::daemon::parse_problem(text.str());
    if (!problem) throw std::runtime_error(file + ": " + problem.error().reason);
    auto solution = fieldtrack::calib::solve(problem.value());
    if (!solution) throw std::runtime_error(file + ": " + solution.error().reason);
    fieldtrack::daemon::CalibrationRecord record;
    record.note = "seeded from " + file;
    record.problem = problem.value();
    record.solution = solution.value();
    records.push_back(std::move(record));
  }
  CalibrationStore store(state_dir);
  for (int i = 0; i < count; ++i) {
    const auto committed = store.commit(records[static_cast<std::size_t>(i) % records.size()]);
    if (!committed) throw std::runtime_error(committed.error().reason);
  }
  return 0;
}

int commit(const std::string& state_dir) {
  CalibrationStore store(state_dir);
  const auto committed = store.rollback("power-cut simulation");
  if (!committed) throw std::runtime_error(committed.error().reason);
  std::printf("%s\n",
              Json{{"id", committed.value().record.id}, {"seq", committed.value().seq}}.dump().c_str());
  return 0;
}

int load(const std::vector<std::string>& dirs) {
  for (const auto& dir : dirs) {
    Json out = {{"dir", dir}, {"id", nullptr}, {"seq", nullptr}, {"rejected", Json::array()}};
    try {
      CalibrationStore store(dir);
      const auto latest = store.latest();
      if (latest.calibration) {
        out["id"] = latest.calibration->record.id;
        out["seq"] = latest.calibration->seq;
      }
      for (const auto& rejected : latest.rejected) out["rejected"].push_back(rejected.reason);
    } catch (const std::exception& e) {
      out["rejected"].push_back(std::string("cannot open the store: ") + e.what());
    }
    std::printf("%s\n", out.dump(-1, ' ', false, Json::error_handler_t::replace).c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  po::CommandLine line("fieldtrack-soak-store",
                       "The calibration store of fieldtrackd, driven directly for the power-cut\n"
                       "simulation (tools/soak/power_cut.py, docs/soak.md).",
                       "exit status: 0 done, 1 the store failed, 2 usage");
  CLI::App& app = line.app();
  std::string state_dir;
  int count = 1;
  std::vector<std::string> files;
  CLI::App& seed_verb = line.add_verb(app, "seed", "commit COUNT records solved from the PROBLEM files",
                                      "Solves each problem and commits COUNT records, cycling through them.");
  seed_verb.add_option("state_dir", state_dir, "the store's state directory")->required();
  seed_verb.add_option("count", count, "records to commit")->required()->check(po::number_in(1, 1e6, true));
  seed_verb.add_option("problems", files, "problem files (docs/solve.md)")->required();
  CLI::App& commit_verb =
      line.add_verb(app, "commit", "one commit: a copy of the record before the live one",
                    "One full commit, as calib.rollback makes it; prints its id and seq.");
  commit_verb.add_option("state_dir", state_dir, "the store's state directory")->required();
  CLI::App& load_verb =
      line.add_verb(app, "load", "read each store as the daemon does at start",
                    "Prints one JSON line per state directory: the live record, the rejected files.");
  load_verb.add_option("state_dirs", files, "state directories")->required();
  if (auto status = line.parse(argc, argv)) return *status;
  try {
    if (seed_verb) return seed(state_dir, count, files);
    if (commit_verb) return commit(state_dir);
    return load(files);
  } catch (const std::exception& e) {
    return po::report_error("fieldtrack-soak-store", 1, e.what());
  }
}
