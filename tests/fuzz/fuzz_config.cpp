// fieldtrackd's config file text (docs/config.md) through the reader and every component's
// validate(), as load_config runs them. Invariants: the only refusal is a ConfigError whose message
// starts "config: " and names something; anything else thrown is a finding; and a config that is
// accepted passes each component's validate() again, with an absolute state directory.
#include <string>

#include "config.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldtrack::daemon;
  DaemonConfig config;
  try {
    config = parse_config(fieldtrack::fuzz::as_text({data, size}));
  } catch (const ConfigError& e) {
    const std::string_view what = e.what();
    FUZZ_CHECK(what.rfind("config: ", 0) == 0 && what.size() > std::string_view("config: ").size());
    return 0;
  }
  FUZZ_CHECK(!config.device.validate());
  FUZZ_CHECK(!config.pose.validate());
  FUZZ_CHECK(!config.publish.validate());
  FUZZ_CHECK(!config.live.validate());
  FUZZ_CHECK(!config.control.validate());
  FUZZ_CHECK(!config.calibration.validate());
  FUZZ_CHECK(!config.log.validate());
  FUZZ_CHECK(config.state_dir.is_absolute());
  return 0;
}
