// A campaign file (config/campaigns/*.yaml): the base vehicle config or world, the axes whose
// product is the job list, the program under test, the verdicts. Validated like every config:
// errors name the file, line and key, unknown keys get a did-you-mean.
//
//   name: serial-faults
//   bridge: {config: lauv-serial, set: ["KEY=VALUE", ...]}     # or {world: NAME}
//   pacing: realtime                                            # realtime | fast | {speedup: F}
//   duration_s: 90                                              # each job's virtual time
//   timeout_s: 300                                              # wall time (default 2 x duration / speed-up + 60)
//   jobs_at_once: 2                                             # default: the local rule (README)
//   axes:
//     scenarios: [none, fin-jam, depth-sensor-failure]          # none: nominal; NAME or FILE
//     seeds: {from: 1, to: 4}                                   # or a list
//     sweeps:                                                   # named --set sweeps
//       current: {key: environment.current_ned_m_s, values: ["[0, 0, 0]", "[0.3, 0, 0]"]}
//   program:                                                    # optional: the program under test
//     command: [lauv-onboard-serial, --tty-dir, "{tty_dir}", --duration, "80"]
//     files: [{template: onboard.ini.in, output: onboard.ini}]  # rendered per job; {file:onboard.ini}
//     faketime: false                                           # scale its clocks by the speed-up (libfaketime)
//   verdicts: [...]                                             # verdict.h
//
// Placeholders in the command and the templates: {job} {job_dir} {run_dir} {tty_dir}
// {control_socket} {can_interface} {speedup} {duration_s} {seed} {campaign_dir} {port0}..{port3}
// (free TCP ports the kernel chose) {file:NAME} (a rendered file's path). An unknown one is an error.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "campaign/verdict.h"

namespace lauv::bridge {

struct CampaignSweep {
  std::string name;  // the axis name
  std::string key;   // the --set key
  std::vector<std::string> values;  // each a --set value as written
};

struct CampaignTemplateFile {
  std::string template_path;  // resolved against the campaign file's folder
  std::string output;         // a plain file name in the job folder
  std::string text;           // the template, read at load time
};

enum class CampaignPacing { kRealtime, kFast, kSpeedup };

struct CampaignSpec {
  std::string file;     // where it was read from
  std::string text;     // its text (copied into the campaign folder)
  std::string name;
  std::string config;   // bridge.config as given (resolved by lauv-hil run), or
  std::string world;    // bridge.world
  std::vector<std::string> sets;  // bridge.set: every job's KEY=VALUE
  CampaignPacing pacing = CampaignPacing::kRealtime;
  double speedup = 1.0;
  double duration_s = 60.0;
  double timeout_s = 0.0;  // 0: the default
  std::optional<int> jobs_at_once;
  std::vector<std::string> scenarios;  // "none" or a scenario NAME/FILE; at least one
  std::vector<long long> seeds;        // at least one
  std::vector<CampaignSweep> sweeps;
  std::vector<std::string> program;    // argv template; empty: no program under test
  std::vector<CampaignTemplateFile> files;
  bool faketime = false;
  std::vector<Criterion> criteria;

  double job_timeout_s() const;  // timeout_s, or the default
};

// Throws ConfigError (file:line: 'key': why).
CampaignSpec load_campaign_file(const std::string& path);

// The placeholders a command or template may use (without braces; "file:NAME" and "portN" by pattern).
bool is_campaign_placeholder(const std::string& name, const std::vector<CampaignTemplateFile>& files);

}  // namespace lauv::bridge
