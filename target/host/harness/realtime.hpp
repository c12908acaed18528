#pragma once
// What the WCET harness asks of the host OS before it measures: the thread
// on one core, SCHED_FIFO, all memory locked; and the cold-cache flush.
// Every request reports whether it was granted: in a container SCHED_FIFO
// or mlockall may be refused, and the report must say so.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace jezero::wcet {

struct Granted {
  bool ok = false;
  std::string detail;  // what was asked, and the error when refused
};

Granted pin_to_core(int core);
Granted set_fifo(int priority);
Granted lock_memory();

// Evicts the program's code, constants and data (clflush of every line of
// the executable's mappings on x86-64) and the data caches (a write and
// read sweep over a buffer of twice the last-level cache), so the next
// activation starts cold. Returns how it flushes, for the report.
class CacheFlusher {
 public:
  CacheFlusher();
  void flush();
  const std::string& method() const { return method_; }

 private:
  struct Range {
    std::uintptr_t lo, hi;
  };
  std::string method_;
  std::size_t line_ = 64;
  std::vector<Range> ranges_;
  std::vector<unsigned char> sweep_;
  unsigned sink_ = 0;
};

}  // namespace jezero::wcet
