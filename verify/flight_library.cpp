#include "verify/flight_library.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace jezero::verify {
namespace {

std::string tail_of(const std::filesystem::path& log, std::size_t chars) {
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return s.size() > chars ? "..." + s.substr(s.size() - chars) : s;
}

std::string joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

// Starts argv with stdout and stderr appended to `log`; returns the pid.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot start '{}': error {}", argv[0], rc));
  return pid;
}

// Runs the commands, at most `jobs` at once; every command's output goes to
// its own log. Throws on the first failure (after the running ones end).
void run_all(const std::vector<std::vector<std::string>>& commands,
             const std::vector<std::filesystem::path>& logs, int jobs) {
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  std::string failure;
  while (next < commands.size() || !running.empty()) {
    while (failure.empty() && next < commands.size() &&
           static_cast<int>(running.size()) < std::max(1, jobs)) {
      std::filesystem::remove(logs[next]);
      running[spawn_logged(commands[next], logs[next])] = next;
      ++next;
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw std::runtime_error("waitpid failed while compiling the flight library");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    if ((!WIFEXITED(status) || WEXITSTATUS(status) != 0) && failure.empty())
      failure = fmt::format("command failed: {}\n{}", joined(commands[i]), tail_of(logs[i], 4000));
  }
  if (!failure.empty()) throw std::runtime_error(failure);
}

template <class Fn>
Fn symbol(void* handle, const char* name, const std::filesystem::path& lib) {
  dlerror();
  void* p = dlsym(handle, name);
  if (p == nullptr)
    throw std::runtime_error(
        fmt::format("{}: no symbol {} (not built with the verifier's shim?)", lib.string(), name));
  return reinterpret_cast<Fn>(p);
}

}  // namespace

std::vector<std::string> flight_compile_flags(const CompileOptions& o) {
  const std::filesystem::path root = o.source_root.empty() ? JEZERO_SOURCE_DIR : o.source_root;
  return {"-std=c++20",      o.optimisation,      "-fPIC",        "-fvisibility=hidden",
          "-fno-exceptions", "-fno-rtti",         "-Wall",        "-Wextra",
          "-Werror",         "-pedantic",         "-Wconversion", "-Wsign-conversion",
          "-Wshadow",        "-I" + root.string()};
}

void compile_flight_library(const std::filesystem::path& generated_dir,
                            const std::filesystem::path& library, const CompileOptions& o) {
  const std::string cxx = o.compiler.empty() ? JEZERO_HOST_CXX : o.compiler;
  const std::filesystem::path root = o.source_root.empty() ? JEZERO_SOURCE_DIR : o.source_root;
  const std::filesystem::path objdir = library.parent_path() / "obj";
  std::filesystem::create_directories(objdir);
  std::vector<std::filesystem::path> sources;
  for (const auto& e : std::filesystem::directory_iterator(generated_dir))
    if (e.path().extension() == ".cpp") sources.push_back(e.path());
  if (sources.empty())
    throw std::runtime_error(generated_dir.string() + ": no generated .cpp files");
  std::sort(sources.begin(), sources.end());
  sources.push_back(root / "verify" / "shim" / "flight_shim.cpp");

  std::vector<std::string> flags = flight_compile_flags(o);
  flags.push_back("-I" + generated_dir.string());
  std::vector<std::vector<std::string>> commands;
  std::vector<std::filesystem::path> logs, objects;
  for (const auto& src : sources) {
    const std::filesystem::path obj = objdir / (src.stem().string() + ".o");
    std::vector<std::string> c{cxx};
    c.insert(c.end(), flags.begin(), flags.end());
    c.insert(c.end(), {"-c", src.string(), "-o", obj.string()});
    commands.push_back(std::move(c));
    logs.push_back(objdir / (src.stem().string() + ".log"));
    objects.push_back(obj);
  }
  spdlog::info("compiling {} flight sources with {} {}", sources.size(), cxx, o.optimisation);
  run_all(commands, logs, o.jobs);
  std::vector<std::string> link{cxx, "-shared", "-o", library.string() + ".tmp"};
  for (const auto& obj : objects) link.push_back(obj.string());
  run_all({link}, {objdir / "link.log"}, 1);
  // Renamed into place only when complete: a stopped build leaves no library.
  std::filesystem::rename(library.string() + ".tmp", library);
}

FlightLibrary::FlightLibrary(const std::filesystem::path& library) {
  handle_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr)
    throw std::runtime_error(fmt::format("dlopen {}: {}", library.string(), dlerror()));
  try {
    symbol<JezeroShimConstantsFn>(handle_, JEZERO_SHIM_CONSTANTS, library)(&constants_);
    if (constants_.shim_abi_version != shim::kShimAbiVersion)
      throw std::runtime_error(fmt::format("{}: shim ABI {}, the verifier expects {}",
                                           library.string(), constants_.shim_abi_version,
                                           shim::kShimAbiVersion));
    gnc_ = symbol<JezeroShimGncStepFn>(handle_, JEZERO_SHIM_GNC_STEP, library);
    monitor_ = symbol<JezeroShimMonitorStepFn>(handle_, JEZERO_SHIM_MONITOR_STEP, library);
    select_ = symbol<JezeroShimSelectAgentFn>(handle_, JEZERO_SHIM_SELECT_AGENT, library);
  } catch (...) {
    dlclose(handle_);
    throw;
  }
}

FlightLibrary::~FlightLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

}  // namespace jezero::verify
