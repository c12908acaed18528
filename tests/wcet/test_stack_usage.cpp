// The deepest chain of a small call graph in gcc's .ci format, by hand.
#include <gtest/gtest.h>

#include "target/host/stack_usage.hpp"

namespace jezero::wcet {
namespace {

// root (16) calls a (40) and b (8); b calls c (100) and memset (no size);
// a calls c. Deepest: root > a > c = 156 (root > b > c is 124).
const char* kCi = R"ci(graph: { title: "x.cpp"
node: { title: "_Z4rootv" label: "void ns::Task::activate()\nx.cpp:1:1\n16 bytes (static)" }
node: { title: "_Z1av" label: "void a()\nx.cpp:2:1\n40 bytes (static)" }
node: { title: "_Z1bv" label: "void b()\nx.cpp:3:1\n8 bytes (static)" }
node: { title: "_Z1cv" label: "void c()\nx.cpp:4:1\n100 bytes (dynamic,bounded)" }
node: { title: "memset" label: "void* __builtin_memset(void*, int, unsigned int)\n<built-in>" shape : ellipse }
edge: { sourcename: "_Z4rootv" targetname: "_Z1av" label: "x.cpp:1:5" }
edge: { sourcename: "_Z4rootv" targetname: "_Z1bv" label: "x.cpp:1:9" }
edge: { sourcename: "_Z1bv" targetname: "_Z1cv" label: "x.cpp:3:5" }
edge: { sourcename: "_Z1bv" targetname: "memset" }
edge: { sourcename: "_Z1av" targetname: "_Z1cv" label: "x.cpp:2:5" }
})ci";

const char* kRecursive = R"ci(node: { title: "f" label: "void f()\nx:1:1\n8 bytes (static)" }
edge: { sourcename: "f" targetname: "f" label: "x:1:2" })ci";

TEST(StackUsage, DeepestChainByHand) {
  CallGraph g;
  parse_callgraph(kCi, g);
  EXPECT_EQ(g.frame_bytes.at("_Z1cv"), 100);
  const StackBound b = stack_bound(g, "Task::activate");
  EXPECT_EQ(b.bytes, 16 + 40 + 100);
  ASSERT_EQ(b.chain.size(), 3u);
  EXPECT_EQ(b.chain[1], "void a()");
  EXPECT_EQ(b.unsized,
            (std::vector<std::string>{"void* __builtin_memset(void*, int, unsigned int)"}));
  EXPECT_TRUE(b.dynamic);  // c's frame is marked dynamic
  EXPECT_FALSE(b.recursion);
  EXPECT_THROW(stack_bound(g, "no_such_function"), std::runtime_error);
}

TEST(StackUsage, RecursionIsReported) {
  CallGraph g;
  parse_callgraph(kRecursive, g);
  EXPECT_TRUE(stack_bound(g, "f()").recursion);
}

}  // namespace
}  // namespace jezero::wcet
