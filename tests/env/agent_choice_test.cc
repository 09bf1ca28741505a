// The agent choice is parsed once from its text and written back in the same form
// (env/agent_choice.h); policy.json and the CLI both go through it.
#include "env/agent_choice.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "builtin_data.h"
#include "common/error.h"
#include "env/pv_env.h"
#include "problem/problem.h"
#include "test_support.h"

namespace gridrl::env {
namespace {

TEST(AgentChoice, EachFormReadsToItsKindAndWritesBackTheSameText) {
  EXPECT_EQ(parse_agent_choice("").kind, AgentChoice::Kind::kAll);
  EXPECT_EQ(parse_agent_choice(" ALL ").kind, AgentChoice::Kind::kAll);
  EXPECT_EQ(parse_agent_choice("16"), AgentChoice::evenly_spread(16));
  const AgentChoice group = parse_agent_choice("feeder:A");
  EXPECT_EQ(group.kind, AgentChoice::Kind::kGroup);
  EXPECT_EQ(group.group, "a");
  // Names split at commas and spaces, lower case, in the order given.
  EXPECT_EQ(parse_agent_choice("Load_B, load_a"), AgentChoice::loads({"load_b", "load_a"}));
  for (const char* text : {"all", "16", "feeder:a", "load_b,load_a"}) {
    EXPECT_EQ(text_of(parse_agent_choice(text)), text);
  }
}

TEST(AgentChoice, ABadCountOrAnEmptyGroupIsRefusedWhereItIsRead) {
  for (const char* text : {"0", "1.5", "-3"}) {
    EXPECT_NE(test_support::error_of([&] {
                parse_agent_choice(text);
              }).find(std::string("--agents ") + text + ": need a whole number from 1"),
              std::string::npos)
        << text;
  }
  EXPECT_EQ(test_support::error_of([] { parse_agent_choice("feeder: "); }),
            "--agents feeder: : feeder: needs a group name");
}

TEST(AgentChoice, JsonHoldsTheTextAndReadsAWholeNumberToo) {
  EXPECT_EQ(nlohmann::json(AgentChoice::loads({"a", "b"})), "a,b");
  EXPECT_EQ(nlohmann::json(8).get<AgentChoice>(), AgentChoice::evenly_spread(8));
  EXPECT_EQ(nlohmann::json("all").get<AgentChoice>(), AgentChoice{});
}

TEST(AgentChoice, ACountAboveTheLoadsWithDataIsRefusedWhenTheFeederIsKnown) {
  const auto data = testing::builtin_load_data(28);
  EnvConfig c;
  const size_t all = PvEnv(FeederSpec{}, data, c).agents().size();
  ASSERT_GT(all, 2u);
  c.agents = AgentChoice::evenly_spread(2);
  EXPECT_EQ(PvEnv(FeederSpec{}, data, c).agents().size(), 2u);
  c.agents = AgentChoice::evenly_spread(static_cast<int>(all) + 1);
  EXPECT_EQ(test_support::error_of([&] { PvEnv(FeederSpec{}, data, c); }),
            "--agents " + std::to_string(all + 1) + ": need a whole number from 1 to " +
                std::to_string(all) + " (loads with data)");
}

}  // namespace
}  // namespace gridrl::env
