// The campaign report on synthetic campaign folders: report.json's counts, rates and jobs,
// report.csv's columns and quoting, report.html's sections and escaping, and the errors.
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "campaign/campaign_report.h"
#include "campaign/campaign_report_model.h"
#include "test_files.h"

namespace {

using nlohmann::json;
using lauv::bridge::write_campaign_report;
using lauv::test::fresh_test_dir;
using lauv::test::read_file;
using lauv::test::write_file;

json criterion(const std::string& name, bool passed, json measured, bool applicable = true) {
  return {{"name", name},       {"applicable", applicable}, {"passed", passed}, {"timing", false},
          {"measured", measured}, {"unit", "m"},            {"limit", "< 0.5"}, {"detail", name + " detail"}};
}

json trace(int points) {
  json t = json::array(), depth = json::array(), roll = json::array();
  for (int i = 0; i < points; ++i) {
    t.push_back(0.1 * i);
    depth.push_back(0.01 * i);
    roll.push_back(i % 7 - 3);
  }
  return {{"t_s", t}, {"depth_m", depth}, {"roll_deg", roll}, {"pitch_deg", json::array()}};
}

// A campaign folder written job by job: campaign.json at the end (write()).
struct CampaignFolder {
  std::string dir;
  json campaign;

  explicit CampaignFolder(std::vector<std::string> axes = {"seed", "scenario"})
      : dir(fresh_test_dir("campaign_report_" + lauv::test::current_test_name())) {
    campaign = {{"name", "demo"}, {"file", "demo.yaml"}, {"axes", axes}, {"criteria", {"depth", "roll"}},
                {"jobs", json::array()}};
  }

  // verdict "" : not run (a folder without verdict.json).
  json& add(const std::string& id, json axes, const std::string& verdict, json criteria = nullptr,
            std::vector<std::string> reasons = {}) {
    campaign["jobs"].push_back({{"id", id}, {"index", campaign["jobs"].size()}, {"axes", axes}, {"seed", 1}});
    std::filesystem::create_directories(dir + "/jobs/" + id);
    verdicts.push_back({{"id", id}, {"verdict", verdict}, {"reasons", reasons},
                        {"criteria", criteria.is_null() ? json::array({criterion("depth", verdict == "pass", 0.25),
                                                                       criterion("roll", true, 12.5)})
                                                        : criteria},
                        {"axes", axes},
                        {"timing", {{"step_lateness_p99_s", 0.0012345}, {"job_wall_s", 61.26}, {"overhead_s", 1.234}}},
                        {"trace", trace(50)}});
    if (verdict.empty()) verdicts.back() = nullptr;
    return verdicts.back();
  }

  void write() const {
    write_file(dir + "/campaign.json", campaign.dump());
    for (std::size_t i = 0; i < verdicts.size(); ++i)
      if (!verdicts[i].is_null())
        write_file(fmt::format("{}/jobs/{}/verdict.json", dir, campaign["jobs"][i]["id"].get<std::string>()),
                   verdicts[i].dump());
  }

  json report() const { return json::parse(read_file(dir + "/report.json")); }
  std::string html() const { return read_file(dir + "/report.html"); }
  std::string csv() const { return read_file(dir + "/report.csv"); }

  std::vector<json> verdicts;
};

// Four jobs over seed x scenario: pass, fail, invalid, not run.
CampaignFolder four_jobs() {
  CampaignFolder c;
  c.add("a", {{"seed", "1"}, {"scenario", "none"}}, "pass");
  c.add("b", {{"seed", "2"}, {"scenario", "none"}}, "fail", nullptr, {"depth detail"});
  c.add("c", {{"seed", "1"}, {"scenario", "fin-jam"}}, "invalid", nullptr, {"bridge missed its budget"});
  c.add("d", {{"seed", "2"}, {"scenario", "fin-jam"}}, "");
  c.write();
  return c;
}

std::string error_of(const std::string& dir) {
  try {
    write_campaign_report(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CampaignReport, CountsAndPassRateOfTheJobsThatRan) {
  const CampaignFolder c = four_jobs();
  const auto summary = write_campaign_report(c.dir);
  EXPECT_EQ(summary.jobs, 4u);
  EXPECT_EQ(summary.pass, 1u);
  EXPECT_EQ(summary.fail, 1u);
  EXPECT_EQ(summary.invalid, 1u);
  EXPECT_EQ(summary.not_run, 1u);
  const json r = c.report();
  EXPECT_EQ(r["campaign"], "demo");
  EXPECT_EQ(r["counts"], json::parse(R"({"jobs":4,"pass":1,"fail":1,"invalid":1,"not_run":1})"));
  EXPECT_DOUBLE_EQ(r["pass_rate"].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(r["axes"], json({"seed", "scenario"}));
  EXPECT_EQ(r["pass_rate_by_axis"]["seed"]["1"], json::parse(R"({"jobs":2,"pass":1,"fail":0,"invalid":1,"not_run":0})"));
  EXPECT_EQ(r["pass_rate_by_axis"]["scenario"]["fin-jam"],
            json::parse(R"({"jobs":2,"pass":0,"fail":0,"invalid":1,"not_run":1})"));
}

TEST(CampaignReport, JobsInCampaignOrderWithVerdictCriteriaAndTiming) {
  const CampaignFolder c = four_jobs();
  write_campaign_report(c.dir);
  const json jobs = c.report()["jobs"];
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[0]["id"], "a");
  EXPECT_EQ(jobs[1]["verdict"], "fail");
  EXPECT_EQ(jobs[1]["reasons"], json({"depth detail"}));
  EXPECT_EQ(jobs[1]["axes"], json::parse(R"({"seed":"2","scenario":"none"})"));
  EXPECT_EQ(jobs[1]["criteria"]["depth"],
            json::parse(R"({"passed":false,"applicable":true,"measured":0.25,"limit":"< 0.5","unit":"m"})"));
  EXPECT_DOUBLE_EQ(jobs[1]["timing"]["step_lateness_p99_s"].get<double>(), 0.0012345);
  EXPECT_EQ(jobs[3]["verdict"], "not_run");
  EXPECT_EQ(jobs[3]["criteria"], json::object());
  EXPECT_TRUE(jobs[3]["timing"]["job_wall_s"].is_null());
}

TEST(CampaignReport, NoJobRunGivesNoPassRate) {
  CampaignFolder c;
  c.add("only", {{"seed", "1"}, {"scenario", "none"}}, "");
  c.write();
  write_campaign_report(c.dir);
  EXPECT_TRUE(c.report()["pass_rate"].is_null());
  EXPECT_NE(c.html().find("id=\"pass-rate\">\u2014<"), std::string::npos);
}

TEST(CampaignReport, EmptyCampaignStillWritesAPage) {
  CampaignFolder c;
  c.write();
  const auto summary = write_campaign_report(c.dir);
  EXPECT_EQ(summary.jobs, 0u);
  EXPECT_NE(c.html().find("No job failed or was invalid."), std::string::npos);
  EXPECT_EQ(c.csv(), "id,seed,scenario,verdict,depth,depth passed,roll,roll passed,step_lateness_p99_s,job_wall_s,"
                     "overhead_s,reasons\r\n");
}

TEST(CampaignReport, CsvHasEveryColumnAndQuotesAsRfc4180) {
  CampaignFolder c;
  c.add("a,1", {{"seed", "1"}, {"scenario", "say \"hi\""}}, "fail",
        json::array({criterion("depth", false, 1.5), criterion("roll", false, nullptr, false)}),
        {"depth: 1.5, too deep", "line\nbreak"});
  c.add("b", {{"seed", "2"}, {"scenario", "none"}}, "");
  c.write();
  write_campaign_report(c.dir);
  EXPECT_EQ(c.csv(),
            "id,seed,scenario,verdict,depth,depth passed,roll,roll passed,step_lateness_p99_s,job_wall_s,overhead_s,reasons\r\n"
            "\"a,1\",1,\"say \"\"hi\"\"\",fail,1.5,false,,n/a,0.0012345,61.26,1.234,\"depth: 1.5, too deep; line\nbreak\"\r\n"
            "b,2,none,not_run,,,,,,,,\r\n");
}

TEST(CampaignReport, HtmlEscapesEverythingFromTheFiles) {
  CampaignFolder c({"seed", "<axis>"});
  c.add("x&y", {{"seed", "1"}, {"<axis>", "<b>v</b>"}}, "fail", nullptr, {"<script>alert('x')</script>"});
  c.campaign["name"] = "a \"name\" <i>";
  c.write();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  for (const char* raw : {"<script>alert", "<b>v</b>", "<axis>", "<i>", "x&y"}) EXPECT_EQ(html.find(raw), std::string::npos) << raw;
  EXPECT_NE(html.find("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("data-job=\"x&amp;y\""), std::string::npos);
  EXPECT_NE(html.find("a &quot;name&quot; &lt;i&gt;"), std::string::npos);
}

TEST(CampaignReport, HtmlIsOneFileWithNothingFromElsewhere) {
  const CampaignFolder c = four_jobs();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  for (const char* outside : {"http://", "https://", "src=", "<link", "@import"})
    EXPECT_EQ(html.find(outside), std::string::npos) << outside;
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.rfind("</html>\n"), html.size() - 8);
}

TEST(CampaignReport, HtmlListsFailuresBeforePasses) {
  const CampaignFolder c = four_jobs();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  const std::size_t table = html.find("id=\"jobs-table\"");
  ASSERT_NE(table, std::string::npos);
  const auto row = [&](const char* id) { return html.find(fmt::format("<tr data-job=\"{}\"", id), table); };
  EXPECT_LT(row("b"), row("c"));  // fail, invalid, pass, not run
  EXPECT_LT(row("c"), row("a"));
  EXPECT_LT(row("a"), row("d"));
  const std::size_t failures = html.find("id=\"failures-table\"");
  EXPECT_LT(failures, table);
  EXPECT_NE(html.find("bridge missed its budget", failures), std::string::npos);
}

TEST(CampaignReport, HtmlColoursEachMeasuredValue) {
  const CampaignFolder c = four_jobs();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  EXPECT_NE(html.find("class=\"num c-fail\" data-criterion=\"depth\" data-passed=\"false\" title=\"depth detail\">0.25<"),
            std::string::npos);
  EXPECT_NE(html.find("class=\"num c-pass\" data-criterion=\"roll\" data-passed=\"true\" title=\"roll detail\">12.5<"),
            std::string::npos);
  EXPECT_NE(html.find("data-field=\"step_lateness_p99_ms\">1.234<"), std::string::npos);
  EXPECT_NE(html.find("data-field=\"job_wall_s\">61.3<"), std::string::npos);
  EXPECT_NE(html.find("data-field=\"overhead_s\">1.23<"), std::string::npos);
}

TEST(CampaignReport, GridOverTheFirstTwoAxesWithMoreThanOneValue) {
  CampaignFolder c({"mission", "seed", "scenario"});
  int n = 0;
  for (const char* seed : {"1", "2", "3"})
    for (const char* scenario : {"none", "jam"})
      c.add(fmt::format("j{}", n), {{"mission", "dive"}, {"seed", seed}, {"scenario", scenario}}, ++n % 2 ? "pass" : "fail");
  c.write();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  EXPECT_NE(html.find("Pass/fail grid: seed \u00d7 scenario"), std::string::npos);
  std::size_t cells = 0;
  for (std::size_t at = html.find("id=\"grid-table\""); (at = html.find("<td data-pass=", at + 1)) != std::string::npos;) ++cells;
  EXPECT_EQ(cells, 6u);
}

TEST(CampaignReport, NoGridWithOnlyOneAxisOfManyValues) {
  CampaignFolder c({"seed", "scenario"});
  c.add("a", {{"seed", "1"}, {"scenario", "none"}}, "pass");
  c.add("b", {{"seed", "2"}, {"scenario", "none"}}, "pass");
  c.write();
  write_campaign_report(c.dir);
  EXPECT_NE(c.html().find("Needs two axes with more than one value."), std::string::npos);
}

TEST(CampaignReport, AtMostSixWorstJobsPlottedFailuresFirst) {
  CampaignFolder c;
  for (int i = 0; i < 10; ++i)
    c.add(fmt::format("j{}", i), {{"seed", std::to_string(i)}, {"scenario", "none"}}, i == 8 ? "fail" : "pass");
  c.write();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  std::size_t plots = 0;
  for (std::size_t at = 0; (at = html.find("<figure class=\"plot-card\"", at + 1)) != std::string::npos;) ++plots;
  EXPECT_EQ(plots, 6u);
  EXPECT_NE(html.find("<figure class=\"plot-card\" data-job=\"j8\" data-verdict=\"fail\""), std::string::npos);
  EXPECT_LT(html.find("data-job=\"j8\" data-verdict=\"fail\"><figcaption"), html.find("data-job=\"j0\" data-verdict=\"pass\"><figcaption"));
}

TEST(CampaignReport, NullTracePointLeavesAGapInTheLine) {
  CampaignFolder c;
  json& v = c.add("a", {{"seed", "1"}, {"scenario", "none"}}, "pass");
  v["trace"]["depth_m"][10] = nullptr;
  c.write();
  write_campaign_report(c.dir);
  const std::string html = c.html();
  const std::size_t svg = html.find("<svg data-signal=\"depth_m\"");
  ASSERT_NE(svg, std::string::npos);
  const std::string path = html.substr(html.find(" d=\"", svg), html.find("\"/></svg>", svg) - html.find(" d=\"", svg));
  EXPECT_EQ(std::count(path.begin(), path.end(), 'M'), 2);
}

TEST(CampaignReport, MissingCampaignJsonNamesTheFile) {
  const std::string dir = fresh_test_dir("campaign_report_missing");
  EXPECT_NE(error_of(dir).find(dir + "/campaign.json"), std::string::npos) << error_of(dir);
}

TEST(CampaignReport, MalformedCampaignJsonNamesTheFile) {
  const std::string dir = fresh_test_dir("campaign_report_malformed");
  write_file(dir + "/campaign.json", "{\"name\": \"x\", \"jobs\": [");
  EXPECT_NE(error_of(dir).find(dir + "/campaign.json: not JSON"), std::string::npos) << error_of(dir);
  write_file(dir + "/campaign.json", R"({"name": "x", "jobs": {}})");
  EXPECT_NE(error_of(dir).find("\"jobs\" is missing or not a list"), std::string::npos) << error_of(dir);
}

TEST(CampaignReport, JobIdThatLeavesTheJobsFolderIsRefused) {
  CampaignFolder c;
  c.campaign["jobs"].push_back({{"id", "../x"}, {"axes", json::object()}});
  c.write();
  EXPECT_NE(error_of(c.dir).find("cannot name a job folder"), std::string::npos) << error_of(c.dir);
}

TEST(CampaignReport, MalformedVerdictJsonNamesTheFile) {
  CampaignFolder c = four_jobs();
  const std::string verdict = c.dir + "/jobs/b/verdict.json";
  write_file(verdict, "{\"verdict\": ");
  EXPECT_NE(error_of(c.dir).find(verdict + ": not JSON"), std::string::npos) << error_of(c.dir);
  write_file(verdict, R"({"verdict": "maybe"})");
  EXPECT_NE(error_of(c.dir).find(verdict + ": \"verdict\" is \"maybe\""), std::string::npos) << error_of(c.dir);
  write_file(verdict, R"({"verdict": "pass", "criteria": [{"name": "depth", "measured": "1.2"}]})");
  EXPECT_NE(error_of(c.dir).find(verdict + ": \"criteria.measured\" is not a number"), std::string::npos) << error_of(c.dir);
}

TEST(CampaignReport, RewritingLeavesNoTemporaryFiles) {
  const CampaignFolder c = four_jobs();
  write_campaign_report(c.dir);
  write_campaign_report(c.dir);
  for (const auto& entry : std::filesystem::directory_iterator(c.dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST(CampaignReportFormat, NumbersAsThePageShowsThem) {
  using namespace lauv::bridge::campaign_report;
  EXPECT_EQ(format_measured(1.234567), "1.235");
  EXPECT_EQ(format_measured(0.000123456), "0.0001235");
  EXPECT_EQ(format_measured(0), "0");
  EXPECT_EQ(format_measured(25), "25");
  EXPECT_EQ(format_measured(9999.4), "9999");
  EXPECT_EQ(format_measured(12345.678), "12346");
  EXPECT_EQ(format_measured(1e-7), "1e-07");
  EXPECT_EQ(format_fixed(0.0012345 * 1000.0, 3), "1.234");
  EXPECT_EQ(format_percent(2.0 / 3.0), "66.7%");
}

}  // namespace
