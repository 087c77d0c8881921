// A report: the analysis of a folder of packings (or of a `jampack run` output) as a list of
// ordinary jampack commands and plotting tools, run one after another in the report folder.
// Every number in index.html comes from a file one of those commands wrote, and commands.sh runs
// the same commands again. Three stages, one file each: plan (analysis/report_plan.cpp: what each
// packing is and which commands it gets), run (analysis/report_steps.cpp: the steps as processes
// in a working folder renamed into place at the end), page (analysis/report_index.cpp).
// `jampack report` (app/cmd_report.cpp) parses its options into ReportSettings and prints.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace jampack::analysis {

// One command of the report: argv[0] is the program (the jampack executable, or python3).
struct ReportStep {
  ReportStep(std::string title_, std::vector<std::string> argv_, std::string log_, std::vector<std::string> products_,
             bool optional_ = false, std::vector<std::size_t> needs_ = {})
      : title(std::move(title_)), argv(std::move(argv_)), log(std::move(log_)), products(std::move(products_)),
        optional(optional_), needs(std::move(needs_)) {}
  std::string title;                  // what it makes, for the page ("S(q)", "fit A + B q", ...)
  std::vector<std::string> argv;
  std::string log;                    // its stdout and stderr, relative to the report folder
  std::vector<std::string> products;  // files it writes, relative to the report folder
  bool optional = false;              // a refusal is a finding (no prepeak), not a failure
  std::vector<std::size_t> needs;     // steps (indices) whose products it reads
  int status = -1;                    // exit status; -1: not run (a step it needs failed)
  std::string last_line;              // the last line of its log
};

// One packing of the report and what is known of it before any command runs.
struct ReportPacking {
  std::string name;   // its subfolder in the report
  std::string input;  // absolute path of the packing file
  std::size_t n = 0;
  double sigma = 0, phi = 0;
  bool periodic = true;               // in all three directions
  bool bed = false;                   // periodic in x and y, open in z
  double z_mid = 0;                   // the middle of the centres' z range (a bed's slab)
  double min_width = 0;               // smallest perpendicular box width
  std::vector<double> windows, windows_dropped;  // W legal in this box, and those too large
  double fit_min = 0, fit_max = 0, prepeak_min = 0, prepeak_max = 0;
  std::string note;                   // why an analysis was left out
  // Steps of this packing (indices into the report's list), -1 where left out.
  long sq = -1, fit = -1, prepeak = -1, coord = -1, rdf = -1;
  std::vector<std::pair<std::string, std::string>> figures;  // (caption, PNG path)
};

struct Report {
  std::string source;                 // the folder reported on (absolute)
  std::string command_line;           // how this report was made
  bool run_output = false;            // a `jampack run` folder (thermo.csv)
  std::vector<ReportPacking> packings;
  std::vector<ReportStep> steps;
  std::vector<std::pair<std::string, std::string>> figures;  // of the whole report
  std::string trajectory_table;       // sq --frame all of snapshots.h5, if any
};

// What a report is asked to do. Ranges are in units of q sigma, windows in units of sigma.
struct ReportSettings {
  std::string source;                 // the folder reported on
  std::string output;                 // the report folder (absolute: check_report_folders' result)
  std::vector<double> windows{8, 16, 32};
  std::pair<double, double> fit_range{1, 4}, prepeak_range{0, 1.5};
  std::string baseline;               // binned S(q) CSV of the prepeak's baseline; empty: the fit line
  int threads = 0;                    // --threads of each jampack command (0: theirs, all)
  std::string jampack;                // the jampack executable the steps run
  std::string python = "/usr/bin/python3", tools;  // Debian's python3 (matplotlib) and tools/
  std::string command_line;           // how this report was made, for the page
};

// The folder reported on and the report folder, checked before anything runs (the source a
// folder; the output absent, empty or an earlier report (index.html), in a writable folder; a run
// folder's thermo.csv one a jampack run wrote). Returns the report folder as an absolute path
// (default: SOURCE/report).
std::string check_report_folders(const std::string& source, const std::string& output);
// The prepeak's baseline: an existing binned S(q) CSV (InputError naming the file otherwise).
void check_report_baseline(const std::string& baseline);

// The report's packings (each read once: N, sigma, phi, box kind, the windows that fit) and its
// steps, none run yet.
Report plan_report(const ReportSettings& settings);

struct ReportStepCounts {
  std::size_t failed = 0, findings = 0;
  int first_failure = 0;  // exit status of the first failed step (0: none)
};

// Runs every step whose inputs exist in a fresh working folder `work`, then writes commands.sh and
// index.html there; `say` gets one line per step begun or failed. A signal (Ctrl-C) between steps
// removes `work` and ends the process by that signal. `out` names the report folder in messages.
ReportStepCounts run_report_steps(Report& report, const std::string& work, const std::string& out,
                                  const std::function<void(const std::string&)>& say);

// Puts the finished working folder in place of `out` (an earlier report there is replaced).
void put_report_in_place(const std::string& work, const std::string& out);

// The HTML page of a report whose steps have run (statuses set), with a table of the numbers
// read back from the steps' products and links to every file.
std::string report_index_html(const Report& report, const std::string& folder);

// The shell script that runs the steps again from the report folder.
std::string report_commands_script(const Report& report);

}  // namespace jampack::analysis
