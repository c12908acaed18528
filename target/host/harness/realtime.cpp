// Pinning, SCHED_FIFO, mlockall and the cold-cache flush (host side of the
// WCET harness; Linux).
#include "realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define JEZERO_HAVE_CLFLUSH 1
#endif

extern "C" char end;  // the linker's end of .bss

namespace jezero::wcet {

namespace {
std::string err() { return std::strerror(errno); }
}  // namespace

Granted pin_to_core(int core) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc != 0) return {false, "pin to core " + std::to_string(core) + ": " + std::strerror(rc)};
  return {true, "pinned to core " + std::to_string(core)};
}

Granted set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc != 0)
    return {false, "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(rc)};
  return {true, "SCHED_FIFO priority " + std::to_string(priority)};
}

Granted lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) return {false, "mlockall: " + err()};
  return {true, "mlockall(MCL_CURRENT | MCL_FUTURE)"};
}

CacheFlusher::CacheFlusher() {
  // Virtual machines may report an implausible L3 (hundreds of MiB, the
  // host's total); beyond 64 MiB the sweep covers L2 only and the clflush
  // below takes the program's own lines out of L3.
  long llc = sysconf(_SC_LEVEL3_CACHE_SIZE);
  if (llc <= 0 || llc > (64L << 20)) llc = sysconf(_SC_LEVEL2_CACHE_SIZE);
  if (llc <= 0) llc = 8L << 20;  // unknown
  const long line = sysconf(_SC_LEVEL1_DCACHE_LINESIZE);
  if (line > 0) line_ = static_cast<std::size_t>(line);
  sweep_.assign(2 * static_cast<std::size_t>(llc), 1);
  method_ = "sweep of " + std::to_string(sweep_.size() >> 10) +
            " KiB (2x the last cache level it covers)";
#ifdef JEZERO_HAVE_CLFLUSH
  // The executable's own mappings (code, constants, data) and the one that
  // holds the end of .bss (the generated arenas live there).
  char exe[4096] = {};
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  const std::string exe_path = n > 0 ? std::string(exe, static_cast<std::size_t>(n)) : "";
  const auto bss_end = reinterpret_cast<std::uintptr_t>(&end);
  std::ifstream maps("/proc/self/maps");
  std::string l;
  while (std::getline(maps, l)) {
    std::istringstream s(l);
    std::string range, perms, off, dev, inode, path;
    s >> range >> perms >> off >> dev >> inode >> path;
    const auto dash = range.find('-');
    const std::uintptr_t lo = std::stoull(range.substr(0, dash), nullptr, 16);
    const std::uintptr_t hi = std::stoull(range.substr(dash + 1), nullptr, 16);
    if (perms[0] != 'r') continue;
    if ((!exe_path.empty() && path == exe_path) || (lo < bss_end && bss_end <= hi))
      ranges_.push_back({lo, hi});
  }
  std::size_t bytes = 0;
  for (const auto& r : ranges_) bytes += r.hi - r.lo;
  method_ = "clflush of the executable's " + std::to_string(ranges_.size()) + " mappings (" +
            std::to_string(bytes >> 10) + " KiB) + " + method_;
#endif
}

void CacheFlusher::flush() {
  // Write then read: dirty lines of other data are written back and
  // replaced by the sweep's.
  for (std::size_t i = 0; i < sweep_.size(); i += line_) sweep_[i] = static_cast<unsigned char>(i);
  unsigned acc = 0;
  for (std::size_t i = 0; i < sweep_.size(); i += line_) acc += sweep_[i];
  sink_ += acc;
#ifdef JEZERO_HAVE_CLFLUSH
  for (const auto& r : ranges_)
    for (std::uintptr_t a = r.lo; a < r.hi; a += line_)
      _mm_clflush(reinterpret_cast<const void*>(a));
  _mm_mfence();
#endif
}

}  // namespace jezero::wcet
