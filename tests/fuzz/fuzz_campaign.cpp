// libFuzzer: a campaign file through load_campaign_file (its keys, axes, sweeps, placeholders,
// verdicts) and, when it loads, the plan and its campaign.json, as `lauv-hil campaign plan` does.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "campaign/campaign_file.h"
#include "campaign/campaign_plan.h"
#include "config/config_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string file = "/dev/shm/lauv-fuzz-campaign-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    const lauv::bridge::CampaignSpec spec = lauv::bridge::load_campaign_file(file);
    // A plan of at most a million jobs (the axes' product): larger ones are the user's choice, not a crash.
    std::size_t jobs = spec.scenarios.size() * spec.seeds.size();
    for (const auto& s : spec.sweeps) jobs *= s.values.size();
    if (jobs <= 1000000) (void)lauv::bridge::campaign_json(spec, lauv::bridge::plan_campaign(spec)).dump();
  } catch (const lauv::bridge::ConfigError&) {
  }
  return 0;
}
