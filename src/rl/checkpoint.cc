#include "rl/checkpoint.h"

#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"

namespace gridrl::rl {
namespace {

constexpr const char* kCheckpointFormat = "gridrl-checkpoint-1";

// The first line of a c10::Error (the rest is a C++ stack trace).
std::string first_line(const char* what) {
  std::string s(what);
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

torch::Tensor read_tensor(torch::serialize::InputArchive& a, const std::string& key, int64_t numel,
                          const std::string& path) {
  torch::Tensor t;
  a.read(key, t);
  if (t.numel() != numel || t.scalar_type() != torch::kFloat32) {
    throw Error(path + ": checkpoint tensor '" + key + "' has " + std::to_string(t.numel()) +
                " values, this policy needs " + std::to_string(numel) +
                " (made for another policy or agent set?)");
  }
  return t;
}

// The format, policy kind and agent count, checked against `id`.
void check_identity(torch::serialize::InputArchive& a, const CheckpointIdentity& id,
                    const std::string& path) {
  c10::IValue v;
  a.read("format", v);
  if (!v.isString() || v.toStringRef() != kCheckpointFormat) {
    throw Error(path + ": not a gridrl checkpoint (format)");
  }
  c10::IValue policy, agents;
  a.read("policy", policy);
  a.read("agents", agents);
  if (policy.toStringRef() != policy_kind_name(id.policy) || agents.toInt() != id.agents) {
    throw Error(path + ": checkpoint is of a " + policy.toStringRef() + " policy with " +
                std::to_string(agents.toInt()) + " agents; the settings ask for a " +
                policy_kind_name(id.policy) + " policy with " + std::to_string(id.agents));
  }
}

void read_learner(torch::serialize::InputArchive& a, const LearnerState& l,
                  const std::string& path) {
  const int64_t na = l.actor->numel(), nc = l.critic->numel();
  l.actor->load(read_tensor(a, "actor", na, path));
  l.critic->load(read_tensor(a, "critic", nc, path));
  c10::IValue v;
  a.read("actor_adam_step", v);
  l.actor_adam->set_state(read_tensor(a, "actor_exp_avg", na, path),
                          read_tensor(a, "actor_exp_avg_sq", na, path), v.toInt());
  a.read("critic_adam_step", v);
  l.critic_adam->set_state(read_tensor(a, "critic_exp_avg", nc, path),
                           read_tensor(a, "critic_exp_avg_sq", nc, path), v.toInt());
}

// Opens `path` and runs `read` on its archive; torch's errors become one Error naming the file.
template <class Read>
auto with_archive(const std::string& path, Read read) {
  try {
    torch::serialize::InputArchive a;
    a.load_from(path);
    return read(a);
  } catch (const c10::Error& e) {
    throw Error(path + ": not a readable gridrl checkpoint (" + first_line(e.what()) + ")");
  }
}

TrainingProgress read_progress(torch::serialize::InputArchive& a) {
  TrainingProgress p;
  c10::IValue v;
  a.read("iteration", v);
  p.iteration = static_cast<int>(v.toInt());
  a.read("env_steps", v);
  p.env_steps = v.toInt();
  a.read("wall_s", v);
  p.wall_s = v.toDouble();
  a.read("metrics", v);
  p.metrics_rows = v.toStringRef();
  return p;
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointIdentity& id,
                      const TrainingProgress& progress, const LearnerState& learner) {
  torch::serialize::OutputArchive a;
  a.write("format", c10::IValue(std::string(kCheckpointFormat)));
  a.write("policy", c10::IValue(std::string(policy_kind_name(id.policy))));
  a.write("agents", c10::IValue(static_cast<int64_t>(id.agents)));
  a.write("seed", c10::IValue(static_cast<int64_t>(id.seed)));
  a.write("iteration", c10::IValue(static_cast<int64_t>(progress.iteration)));
  a.write("env_steps", c10::IValue(static_cast<int64_t>(progress.env_steps)));
  a.write("wall_s", c10::IValue(progress.wall_s));
  a.write("metrics", c10::IValue(progress.metrics_rows));
  a.write("actor", learner.actor->flat());
  a.write("critic", learner.critic->flat());
  a.write("actor_exp_avg", learner.actor_adam->exp_avg());
  a.write("actor_exp_avg_sq", learner.actor_adam->exp_avg_sq());
  a.write("actor_adam_step", c10::IValue(learner.actor_adam->steps()));
  a.write("critic_exp_avg", learner.critic_adam->exp_avg());
  a.write("critic_exp_avg_sq", learner.critic_adam->exp_avg_sq());
  a.write("critic_adam_step", c10::IValue(learner.critic_adam->steps()));
  std::ostringstream out;
  a.save_to(out);
  write_file_atomic(path, out.str());
}

TrainingProgress read_checkpoint(const std::string& path, const CheckpointIdentity& id,
                                 const LearnerState& learner) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no checkpoint to resume from");
  return with_archive(path, [&](torch::serialize::InputArchive& a) {
    check_identity(a, id, path);
    read_learner(a, learner, path);
    return read_progress(a);
  });
}

void read_checkpoint_actor(const std::string& path, ParameterBlock* actor) {
  if (!std::filesystem::exists(path)) throw Error(path + ": no such checkpoint");
  with_archive(path, [&](torch::serialize::InputArchive& a) {
    actor->load(read_tensor(a, "actor", actor->numel(), path));
  });
}

}  // namespace gridrl::rl
