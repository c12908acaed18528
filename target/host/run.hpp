#pragma once
// `jezero wcet` as a library (docs/wcet.md): builds the harness of
// target/host/harness for one bundle's generated code, runs it on the host
// (pinned, SCHED_FIFO, memory locked; warm and cold; alone and with a
// stress-ng co-runner on the other core; both rate groups at once) and on
// Cortex-M4 / M7 under QEMU -icount, and writes the report: report.md,
// report.json, report.png in the output folder.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "target/host/inputs_file.hpp"

namespace jezero::wcet {

struct McuTarget {
  std::string name;       // "cortex-m4"
  std::string toolchain;  // file in cmake/toolchains/ without .cmake
};

struct WcetOptions {
  std::filesystem::path root;           // Jezero source tree
  std::filesystem::path generated_dir;  // jezero codegen output
  std::filesystem::path out_dir;        // report and work folders
  std::vector<InputRecord> inputs;      // replayed on the host, in this order
  std::vector<InputRecord> mcu_inputs;  // the few embedded in the Cortex-M images
  std::string inputs_note;              // where the frames came from
  std::string bundle;                   // for the report
  int repeat = 1;                       // passes over the inputs per condition
  int block = 50;                       // activations per block maximum
  double p_exceed = 1e-9;               // per activation
  double deadline_us = 200000;
  int core_gnc = 0, core_monitor = 1, priority = 80;
  bool realtime = true;  // ask for SCHED_FIFO and mlockall
  bool corunner = true;  // stress-ng conditions
  bool pair = true;      // both rate groups at once
  // Period of the both-rate-groups run: shorter than the 200 ms control
  // period, to gather samples; 0 = twice the longest activation of the
  // single-task runs (at most the deadline), so that neither SCHED_FIFO thread
  // is busy more than half the time: a thread that never sleeps exhausts the
  // kernel's real-time budget (950 ms a second) and is stopped for 50 ms.
  int pair_period_us = 0;
  std::vector<McuTarget> mcu = {{"cortex-m4", "cortex-m4"}, {"cortex-m7", "cortex-m7"}};
  int build_jobs = 2;
};

// Everything measured, as written to report.json.
nlohmann::json run_wcet(const WcetOptions& o);

// The parts, for `jezero bench infer`: the host harness (wcet_timing,
// wcet_bench) built in out_dir/work/host; one Cortex-M image built and run
// on o.mcu_inputs (size, instruction counts, stack), as report.json's "mcu".
// `native`: in out_dir/work/host-native at -O3 -march=native instead of the
// flight flags' -O2 for a generic x86-64 (the peers' libraries pick this
// machine's vector units at run time).
std::filesystem::path build_host_harness(const WcetOptions& o, bool native = false);
nlohmann::json measure_mcu(const WcetOptions& o, const McuTarget& t);

// Parsers of what the tools print (tested on their own).
struct McuRecord {
  int record = 0, agent = 0, eps255 = 0;
  double gnc_insns = 0, monitor_insns = 0;
  long gnc_stack_bytes = 0, monitor_stack_bytes = 0;
};
std::vector<McuRecord> parse_mcu_output(const std::string& text);
struct SectionSizes {
  long text = 0, data = 0, bss = 0;  // bytes (Berkeley format of `size`)
  long rom() const { return text + data; }
  long ram() const { return data + bss; }
};
SectionSizes parse_size_output(const std::string& text);

// The header the Cortex-M images embed (mcu_main.cpp).
std::string mcu_inputs_header(const std::vector<InputRecord>& recs, int frame_bytes);

}  // namespace jezero::wcet
