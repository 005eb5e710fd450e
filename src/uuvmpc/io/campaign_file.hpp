#pragma once
// Campaign files (TOML, campaigns/) and a campaign's data files: campaign.json and runs.csv.
// Format and definitions: docs/campaigns.md.
//
//   scenario = "../scenarios/depth.toml"     base scenario, relative to the campaign file
//   controllers = ["mpc", "lqr", "pid"]      mpc | pid | fuzzy-pid | lqr | nmpc
//   runs = 500                               samples (each with every grid combination)
//   seed = 7                                 integer >= 0
//   [vary]                                   dotted scenario key = distribution
//   "plant.scale.added_mass" = "uniform(0.5, 1.5)"
//   "plant.scale.thruster_lag" = "normal(1.0, 0.3, 0.5, 2.0)"   mean, sd, truncated to [lo, hi]
//   "disturbance.seed" = "integer(1, 1000000)"
//   "mpc.Nc" = "choice(3, 5, 8)"
//   "sample_time" = "grid(0.25, 0.5)"       every value for every sample (full factorial)
//   "disturbance.current[0]" = "uniform(-0.2, 0.2)"   one element of an array key
//   [set]                                    fixed overrides of every run (TOML values)
//   "duration" = 60.0
//
// Values are in the scenario file's units (degrees for angles). A [vary] or [set] table may also
// be written as nested TOML tables (plant.scale.mass = ... without quotes): the keys are the same.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <toml++/toml.h>

#include "uuvmpc/study/campaign.hpp"

namespace uuvmpc::io {

/// Reads and checks a campaign file; throws ConfigError naming the file, the key and what is
/// allowed. The scenario file is read for the arrays that indexed keys change an element of.
CampaignDefinition load_campaign(const std::string& path);

/// Parses one distribution ("uniform(0.5, 1.5)", ...); throws SettingError (key "") naming
/// what is allowed.
Distribution parse_distribution(const std::string& text);

/// Parses a TOML literal of a value (number, "string", true/false, [numbers]); throws
/// SettingError (key "") otherwise.
ParameterValue parse_literal(const std::string& text);

/// A run's overrides as the table load_scenario takes: each value as the TOML node its literal
/// reads back as (what `uuvmpc run --set key=<literal>` gives), without writing or parsing text.
toml::table override_table(const std::vector<Override>& overrides);

/// The base scenario with a run's overrides (what load_scenario(path, overrides) gives), from the
/// scenario file and its vehicle files read once (io::ScenarioSource). Throws ConfigError when
/// the scenario file cannot be parsed.
ScenarioFactory campaign_scenario_factory(const CampaignDefinition& def);

/// uuvmpc::run_campaign with the campaign's scenario factory; a bad key or value found before
/// the runs start becomes a ConfigError naming the campaign file and the key.
CampaignTable run_campaign(const CampaignDefinition& def, const CampaignOptions& options);

/// campaign.json: the definition (what every shard of a campaign has in common) and the shard.
nlohmann::json campaign_json(const CampaignDefinition& def, const ShardSpec& shard);
/// The definition back from campaign.json (`file` names it in errors); throws ConfigError.
CampaignDefinition campaign_from_json(const nlohmann::json& j, const std::string& file);

/// runs.csv: header, then one row per run and controller. Numbers are written in their shortest
/// round-trip form (reading them back gives the same doubles); an absent value is empty.
std::string campaign_csv(const CampaignTable& table);
/// Reads runs.csv back; throws ConfigError naming the file and line.
CampaignTable read_campaign_csv(const std::string& path);

/// A campaign read back from the output folders of its shards (campaign.json and runs.csv
/// each): the rows of every shard in run order. Throws ConfigError when the folders are not
/// shards of one campaign, a shard is missing or given twice, or rows are missing.
struct MergedCampaign {
  CampaignDefinition def;
  CampaignTable table;
};
MergedCampaign merge_campaign_dirs(const std::vector<std::string>& dirs);

}  // namespace uuvmpc::io
