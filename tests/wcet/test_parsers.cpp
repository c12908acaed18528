// What the driver reads from the tools, and the inputs file round trip.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

#include "target/host/analysis.hpp"
#include "target/host/inputs_file.hpp"
#include "target/host/run.hpp"

namespace jezero::wcet {
namespace {

TEST(Parsers, McuOutput) {
  const auto r = parse_mcu_output(
      "calibration ticks_per_4096_nops=6555 empty_ticks=2\n"
      "record 0 agent=1 eps255=0 gnc_milli_insns=2548076297 monitor_milli_insns=431410965 "
      "gnc_stack_bytes=208 monitor_stack_bytes=348 p_attack_q15=21055 action0=-1909\nPASS\n");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].agent, 1);
  EXPECT_DOUBLE_EQ(r[0].gnc_insns, 2548076.297);
  EXPECT_DOUBLE_EQ(r[0].monitor_insns, 431410.965);
  EXPECT_EQ(r[0].gnc_stack_bytes, 208);
}

TEST(Parsers, SizeOutputAndArchiveTotals) {
  const SectionSizes s = parse_size_output(
      "   text\t   data\t    bss\t    dec\t    hex\tfilename\n 157648\t    900\t  79184\t 237732\t "
      " 3a0a4\tm7.elf\n");
  EXPECT_EQ(s.text, 157648);
  EXPECT_EQ(s.rom(), 158548);
  EXPECT_EQ(s.ram(), 80084);
  const SectionSizes t = parse_size_output(
      "   text\t   data\t    bss\t    dec\t    hex\tfilename\n    10\t      0\t      4\t     14\t  "
      "    e\ta.o (ex lib.a)\n"
      "    30\t      2\t      8\t     40\t     28\t(TOTALS)\n");
  EXPECT_EQ(t.text, 30);
  EXPECT_EQ(t.bss, 8);
  EXPECT_THROW(parse_size_output("nonsense"), std::runtime_error);
}

TEST(Parsers, InputsFileRoundTrip) {
  std::vector<InputRecord> recs(2);
  recs[0] = {123456, 0, 1, std::vector<std::uint8_t>(4, 7), std::vector<std::uint8_t>(4, 8)};
  recs[1] = {-5, 20, 3, {1, 2, 3, 4}, {5, 6, 7, 255}};
  const auto path =
      std::filesystem::temp_directory_path() / ("wcet_inputs_" + std::to_string(getpid()));
  std::ofstream(path, std::ios::binary) << inputs_bytes(recs, 4);
  const auto back = read_inputs(path.string(), 4);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].altitude_cm, -5);
  EXPECT_EQ(back[1].eps_255, 20);
  EXPECT_EQ(back[1].frame_prev, recs[1].frame_prev);
  EXPECT_THROW(read_inputs(path.string(), 5), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(Analysis, QuantilesAndHighWaterMarksByHand) {
  EXPECT_DOUBLE_EQ(quantile({5, 1, 4, 2, 3}, 0.5), 3);
  EXPECT_DOUBLE_EQ(quantile({5, 1, 4, 2, 3}, 1.0), 5);
  const auto hw = high_water_marks({3, 1, 4, 4, 5, 2});
  ASSERT_EQ(hw.size(), 3u);
  EXPECT_EQ(hw[1].index, 2);
  EXPECT_DOUBLE_EQ(hw[2].value, 5);
}

TEST(Analysis, MarginIsDeadlineMinusPwcetNeverBelowTheMax) {
  std::vector<double> us;
  for (int i = 0; i < 200; ++i) us.push_back(100 + (i * 37 % 11));
  const TaskTiming t = analyse("gnc", "warm, alone", us, 10, 1e-9, 200000);
  EXPECT_TRUE(t.fitted);
  EXPECT_GE(t.pwcet, t.summary.max);
  EXPECT_DOUBLE_EQ(t.margin_us, 200000 - t.pwcet);
}

}  // namespace
}  // namespace jezero::wcet
