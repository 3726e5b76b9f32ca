// `rfeps report DIR [DIR ...] [--out DIR]`
#include "app/commands.h"
#include "batch/report.h"

#include <iostream>
#include <memory>

namespace rfeps::app {

Command add_report_command(CLI::App& app) {
  struct Opts {
    std::vector<std::string> dirs;
    std::string out;
    bool html = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "report", "Aggregate the case.json files under one or more batch folders (searched recursively, so "
                "shard folders merge) into summary.json and summary.md");
  sub->add_option("dirs", o->dirs, "Batch output folders")->required();
  sub->add_option("--out", o->out, "Where to write summary.json / summary.md (default: the first folder)");
  sub->add_flag("--html", o->html,
                "Also write report.html: the tables, a plot per metric against the noise level, and a "
                "filterable gallery of the cases' previews (static, opens from file://)");
  return {sub, [o] {
            const std::string out = o->out.empty() ? o->dirs.front() : o->out;
            const batch::Report rep = batch::write_report(o->dirs, out, o->html);
            const auto& cases = rep.summary["cases"];
            std::cout << "report: " << cases["total"] << " cases (" << cases["ok"] << " ok, " << cases["failed"]
                      << " failed, " << cases["unreadable"].size() << " unreadable) -> " << out
                      << "/summary.md, summary.json" << (o->html ? ", report.html" : "") << '\n';
          }};
}

}  // namespace rfeps::app
