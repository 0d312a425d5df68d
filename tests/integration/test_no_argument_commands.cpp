// The commands that take no arguments (status, calib.solve, calib.abort, calib.show) refuse any, as
// the commands with arguments refuse an unknown one: a misspelt or imagined option such as
// `calib.abort {"force": true}` is answered bad_args naming the field, and the command does not run.
#include "fixture.hpp"

namespace fieldtrack::integration {
namespace {

TEST_F(FieldtrackdTest, CommandsWithoutArgumentsRefuseAnyArgument) {
  start_simulator(20.0);
  start_daemon();
  control_->result("calib.start", {{"points", points_json(marks())}});
  for (const std::string cmd : {"status", "calib.solve", "calib.abort", "calib.show"}) {
    Json reply = control_->request(cmd, {{"verbose", true}});
    EXPECT_EQ(reply["ok"], false) << cmd << ": " << reply.dump().substr(0, 200);
    EXPECT_EQ(reply["error"]["code"], "bad_args") << cmd;
    EXPECT_EQ(reply["error"]["message"], "args.verbose: unknown field") << cmd;
  }
  // calib.abort {"verbose": true} did not end the session; an empty args object is still fine.
  EXPECT_EQ(control_->result("status", Json::object())["session"]["state"], "collecting");
  EXPECT_EQ(control_->result("status")["control"]["errors"]["bad_args"], 4);
  stop_daemon();
}

}  // namespace
}  // namespace fieldtrack::integration
