// libFuzzer target: a campaign file with its base scenario, as `uuvmpc campaign` reads them, then
// the campaign.json round trip (what `campaign merge` reads back) and the scenario of the first
// run with its sampled overrides. Input: the campaign's text, a line "#%%scenario", the scenario's
// text (the campaign names it scenario = "scenario.toml"; the scenario names vehicle =
// "vehicle.toml", Jiao-long from the source tree). Accepts success and bad-input errors only
// (fuzz_common.hpp); a round trip that changes the definition is a bug, too.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "fuzz_common.hpp"
#include "uuvmpc/io/campaign_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace uuvmpc;
  fuzz::write_source_vehicle();
  const auto [campaign, scenario] =
      fuzz::split_input(std::string_view(reinterpret_cast<const char*>(data), size), "#%%scenario\n");
  (void)fuzz::write_scratch("scenario.toml", scenario);
  const std::string path = fuzz::write_scratch("campaign.toml", campaign);
  fuzz::run_guarded("campaign", [&] {
    const CampaignDefinition def = io::load_campaign(path);
    const nlohmann::json j = io::campaign_json(def, ShardSpec{});
    const CampaignDefinition back = io::campaign_from_json(j, "campaign.json");
    if (io::campaign_json(back, ShardSpec{}) != j) {
      std::fprintf(stderr, "fuzz campaign: campaign.json does not read back to the same definition\n");
      std::abort();
    }
    if (def.total_runs() > 0) {
      const RunPoint p = campaign_point(def, 0);
      (void)io::campaign_scenario_factory(def)(run_overrides(def, p.values));
    }
  });
  return 0;
}
