#pragma once
// Worst-case stack depth from gcc's -fcallgraph-info=su files (.ci, VCG):
// per function its own frame ("N bytes (static)"), and the call edges; the
// depth of a root is its frame plus the deepest callee chain. The flight
// code has no recursion and no calls through pointers, so the call graph is
// a DAG and the sum is a bound (a cycle or a dynamic frame is reported).
#include <filesystem>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <set>
#include <string>
#include <vector>

namespace jezero::wcet {

struct CallGraph {
  std::map<std::string, long> frame_bytes;   // mangled name -> own frame
  std::map<std::string, std::string> label;  // mangled name -> readable name
  std::set<std::string> dynamic;             // frames gcc marks dynamic
  std::map<std::string, std::set<std::string>> calls;
};

// Adds the nodes and edges of one .ci file's text.
void parse_callgraph(const std::string& ci_text, CallGraph& g);
// Every *.ci under `dir`.
CallGraph read_callgraphs(const std::filesystem::path& dir);

struct StackBound {
  std::string root;
  long bytes = 0;                    // frame sum along the deepest chain
  std::vector<std::string> chain;    // readable names, root first
  std::vector<std::string> unsized;  // callees without a frame size (library: memset, ...)
  bool recursion = false;
  bool dynamic = false;
};
// `root_substring`: the first function whose readable name contains it.
StackBound stack_bound(const CallGraph& g, const std::string& root_substring);
nlohmann::json to_json(const StackBound& b);

}  // namespace jezero::wcet
