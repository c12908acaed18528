// Parsing gcc's call-graph files and the deepest chain (host side).
#include "target/host/stack_usage.hpp"

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace jezero::wcet {

void parse_callgraph(const std::string& ci_text, CallGraph& g) {
  static const std::regex node(R"re(node: \{ title: "([^"]+)" label: "([^"]*)")re");
  static const std::regex edge(R"re(edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)")re");
  static const std::regex bytes(R"re(\\n(\d+) bytes \((\w+)[^)]*\)$)re");
  std::istringstream in(ci_text);
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, node)) {
      const std::string title = m[1], label = m[2];
      g.label[title] = label.substr(0, label.find("\\n"));
      std::smatch b;
      if (std::regex_search(label, b, bytes)) {
        g.frame_bytes[title] = std::stol(b[1]);
        if (b[2] != "static") g.dynamic.insert(title);
      }
    } else if (std::regex_search(line, m, edge)) {
      g.calls[m[1]].insert(m[2]);
    }
  }
}

CallGraph read_callgraphs(const std::filesystem::path& dir) {
  CallGraph g;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".ci") continue;
    std::ifstream f(e.path());
    std::stringstream s;
    s << f.rdbuf();
    parse_callgraph(s.str(), g);
  }
  return g;
}

StackBound stack_bound(const CallGraph& g, const std::string& root_substring) {
  StackBound b;
  for (const auto& [title, label] : g.label)
    if (g.frame_bytes.count(title) && label.find(root_substring) != std::string::npos) {
      b.root = title;
      break;
    }
  if (b.root.empty())
    throw std::runtime_error("no function matching '" + root_substring + "' in the call graph");
  std::map<std::string, long> memo;
  std::map<std::string, std::string> next;
  std::set<std::string> on_path, unsized;
  std::function<long(const std::string&)> depth = [&](const std::string& f) -> long {
    if (auto it = memo.find(f); it != memo.end()) return it->second;
    if (on_path.count(f)) {
      b.recursion = true;
      return 0;
    }
    const auto fb = g.frame_bytes.find(f);
    if (fb == g.frame_bytes.end()) {
      unsized.insert(g.label.count(f) ? g.label.at(f) : f);
      return memo[f] = 0;
    }
    if (g.dynamic.count(f)) b.dynamic = true;
    on_path.insert(f);
    long deepest = 0;
    if (auto c = g.calls.find(f); c != g.calls.end())
      for (const auto& callee : c->second) {
        const long d = depth(callee);
        if (d > deepest || !next.count(f)) {
          deepest = std::max(deepest, d);
          next[f] = callee;
        }
      }
    on_path.erase(f);
    return memo[f] = fb->second + deepest;
  };
  b.bytes = depth(b.root);
  for (std::string f = b.root; !f.empty();) {
    b.chain.push_back(g.label.count(f) ? g.label.at(f) : f);
    auto it = next.find(f);
    f = it == next.end() ? "" : it->second;
    if (b.chain.size() > 64) break;
  }
  b.unsized.assign(unsized.begin(), unsized.end());
  return b;
}

nlohmann::json to_json(const StackBound& b) {
  return {{"root", b.root},           {"bytes", b.bytes},
          {"chain", b.chain},         {"unsized_callees", b.unsized},
          {"recursion", b.recursion}, {"dynamic", b.dynamic}};
}

}  // namespace jezero::wcet
