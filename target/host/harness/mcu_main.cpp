// The flight executive on a bare-metal Cortex-M under QEMU (mps2-an386 /
// mps2-an500, semihosting): deterministic instruction counts per activation
// with `-icount`, and each task's stack high-water mark by painting.
// Built by target/host/harness for `jezero wcet`; the records come from
// mcu_inputs.hpp, which the driver writes. Startup and semihosting are
// tests/cross/baremetal's: its reset handler calls run_bitexact(), which
// here is this program.
//
// Instruction counts: under `-icount shift=S` QEMU advances virtual time by
// 2^S ns per instruction; the CMSDK APB timer 0 (0x40000000) counts down at
// the board's clock from that virtual time. A block of exactly 4096 NOPs
// calibrates ticks per instruction, so the count needs neither the clock
// frequency nor S.
#include <cstdint>
#include <cstring>

#include "mcu_inputs.hpp"
#include "target/executive.hpp"
#include "tests/cross/baremetal/semihost.hpp"
#include "tests/cross/platform.hpp"

extern "C" char __stack_top[];
extern "C" char STACK_SIZE[];  // linker-script constant: its address is the size

namespace {

namespace gen = jezero::generated;
using jezero::cross::platform_write;

jezero::target::Links g_links;
jezero::target::GncTask g_gnc(g_links);
jezero::target::MonitorTask g_monitor(g_links);

volatile std::uint32_t* const kTimerCtrl = reinterpret_cast<volatile std::uint32_t*>(0x40000000u);
volatile std::uint32_t* const kTimerValue = reinterpret_cast<volatile std::uint32_t*>(0x40000004u);
volatile std::uint32_t* const kTimerReload = reinterpret_cast<volatile std::uint32_t*>(0x40000008u);

void timer_start() {
  *kTimerCtrl = 0;
  *kTimerReload = 0xFFFFFFFFu;
  *kTimerValue = 0xFFFFFFFFu;
  *kTimerCtrl = 1;  // enable, no interrupt
}
std::uint32_t now() { return *kTimerValue; }  // counts down

void write_u64(std::uint64_t v) {
  char buf[24];
  int i = 23;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 && i > 0);
  platform_write(buf + i);
}
void write_i64(std::int64_t v) {
  if (v < 0) {
    platform_write("-");
    write_u64(static_cast<std::uint64_t>(-v));
  } else {
    write_u64(static_cast<std::uint64_t>(v));
  }
}

constexpr std::uint32_t kPaint = 0xA5C3E1F7u;

std::uintptr_t stack_base() {
  return reinterpret_cast<std::uintptr_t>(__stack_top) -
         reinterpret_cast<std::uintptr_t>(STACK_SIZE);
}

// Paints the free stack below the caller's frame (leaving 16 B of margin).
[[gnu::noinline]] void paint_stack() {
  std::uintptr_t sp = 0;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (auto* p = reinterpret_cast<volatile std::uint32_t*>(stack_base());
       reinterpret_cast<std::uintptr_t>(p) < sp - 16; ++p)
    *p = kPaint;
}
// Bytes below `sp_at_call` that were written since paint_stack.
std::uint32_t stack_used(std::uintptr_t sp_at_call) {
  auto* p = reinterpret_cast<const volatile std::uint32_t*>(stack_base());
  while (*p == kPaint) ++p;
  return static_cast<std::uint32_t>(sp_at_call - reinterpret_cast<std::uintptr_t>(p));
}

[[gnu::noinline]] std::uint32_t ticks_of_4096_nops() {
  const std::uint32_t t0 = now();
  asm volatile(".rept 4096\n\tnop\n\t.endr" ::: "memory");
  const std::uint32_t t1 = now();
  return t0 - t1;
}
[[gnu::noinline]] std::uint32_t ticks_of_nothing() {
  const std::uint32_t t0 = now();
  asm volatile("" ::: "memory");
  const std::uint32_t t1 = now();
  return t0 - t1;
}

// Instructions (x 1000, to keep the fraction) of `ticks` beyond the empty measurement.
std::int64_t milli_insns(std::uint32_t ticks, std::uint32_t empty, std::uint32_t per4096) {
  return (static_cast<std::int64_t>(ticks) - empty) * 4096 * 1000 / per4096;
}

}  // namespace

int jezero::cross::run_bitexact() {
  timer_start();
  const std::uint32_t per4096 = ticks_of_4096_nops();
  const std::uint32_t empty = ticks_of_nothing();
  platform_write("calibration ticks_per_4096_nops=");
  write_u64(per4096);
  platform_write(" empty_ticks=");
  write_u64(empty);
  // The executive's static objects (frames, hand-over slots, messages).
  platform_write(" executive_static_bytes=");
  write_u64(sizeof g_links + sizeof g_gnc + sizeof g_monitor);
  platform_write("\n");
  if (per4096 == 0) {
    platform_write("FAIL: the timer does not advance (run with -icount)\n");
    return 1;
  }
  g_gnc.hold_frames(true);
  jezero::target::GncCommand cmd;
  int failures = 0;
  for (int r = 0; r < kMcuRecords; ++r) {
    std::memcpy(g_gnc.camera_frame(), kMcuFrames[r][0], gen::kFrameBytes);
    std::memcpy(g_gnc.previous_frame(), kMcuFrames[r][1], gen::kFrameBytes);
    std::uintptr_t sp = 0;
    asm volatile("mov %0, sp" : "=r"(sp));
    paint_stack();
    const std::uint32_t t0 = now();
    g_gnc.activate(kMcuAltitudeCm[r], cmd);
    const std::uint32_t t1 = now();
    const std::uint32_t gnc_stack = stack_used(sp);
    paint_stack();
    const std::uint32_t t2 = now();
    const bool judged = g_monitor.activate();
    const std::uint32_t t3 = now();
    const std::uint32_t mon_stack = stack_used(sp);
    failures += judged ? 0 : 1;
    platform_write("record ");
    write_u64(static_cast<std::uint64_t>(r));
    platform_write(" agent=");
    write_i64(cmd.agent);
    platform_write(" eps255=");
    write_u64(kMcuEps255[r]);
    platform_write(" gnc_milli_insns=");
    write_i64(milli_insns(t0 - t1, empty, per4096));
    platform_write(" monitor_milli_insns=");
    write_i64(milli_insns(t2 - t3, empty, per4096));
    platform_write(" gnc_stack_bytes=");
    write_u64(gnc_stack);
    platform_write(" monitor_stack_bytes=");
    write_u64(mon_stack);
    platform_write(" p_attack_q15=");
    write_i64(g_monitor.last().p_attack_q15);
    platform_write(" action0=");
    write_i64(cmd.actions_q15[0]);
    platform_write("\n");
  }
  platform_write(failures == 0 ? "PASS\n" : "FAIL\n");
  return failures;
}
