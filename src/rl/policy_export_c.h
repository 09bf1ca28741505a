// The C sources `gridrl export` writes beside a policy's parameters (rl/policy_export.h): the
// law as a dependency-free C99 header, and a program that replays check vectors through it.
#pragma once

namespace gridrl::rl {

// gridrl_policy.h: gridrl_inverter, gridrl_limits, gridrl_state, gridrl_action, gridrl_step.
extern const char* const kPolicyHeaderC;
// check.c: reads check_vectors.csv and compares the header's actions and setpoints with it.
extern const char* const kCheckProgramC;

}  // namespace gridrl::rl
