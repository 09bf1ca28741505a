// Runs OpenDSS scripts: reads files (Redirect/Compile), executes commands in order and builds
// the engineering model (model::Circuit). Solving is delegated through hooks so that the
// reader does not depend on the power flow.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/digest.h"
#include "common/error.h"
#include "dss/lexer.h"
#include "model/circuit.h"

namespace gridrl::dss {

struct PropContext;

// What the reader's last-resort net throws when a foreign exception (filesystem, regex,
// allocation ...) escaped a command: still a clean "file:line: ..." message for the user, but
// a distinct type so that the fuzzer can count it as a finding (a check is missing).
class InternalError : public Error {
 public:
  using Error::Error;
};

class Interpreter {
 public:
  // Called when the script says Solve / CalcVoltageBases. The hooks may throw Error.
  std::function<void(model::Circuit&, const SourceLocation&)> on_solve;
  std::function<void(model::Circuit&, const SourceLocation&)> on_calc_voltage_bases;

  // Runs a script file as `Compile` would. Throws Error naming file and line.
  void run_file(const std::string& path);
  // Runs commands from text; `origin` names it in messages, `directory` resolves files.
  void run_text(const std::string& text, const std::string& origin, const std::string& directory);
  // Runs one command line (for tests and the CLI's --command).
  void run_command(const std::string& line, const SourceLocation& where);

  model::Circuit& circuit() { return circuit_; }
  const model::Circuit& circuit() const { return circuit_; }
  bool has_circuit() const { return has_circuit_; }
  int solve_count() const { return solve_count_; }
  // Commands that were read but have no effect here (Show, Plot, ...), for the summary.
  const std::vector<std::string>& ignored_commands() const { return ignored_; }
  // A digest of everything the circuit was made from (common/digest.h): every command run, in
  // order, from files, text and run_command, and the numbers of every data file a property
  // read. Two interpreters with the same digest hold the same circuit.
  std::string input_digest() const { return input_digest_.hex(); }

 private:
  struct Target {  // the element that `~` / More continues
    model::ElementClass cls = model::ElementClass::kPassive;
    std::string name;
    bool valid = false;
  };

  void run_lines(const std::vector<std::string>& lines, const std::string& file);
  void run_one(const std::string& line, const SourceLocation& where);
  void execute(const std::vector<Param>& params, const SourceLocation& where);
  // "Class.name.prop=value" as a command of its own: an Edit of that one property.
  void execute_implicit_edit(const std::vector<Param>& params, const SourceLocation& where);
  void cmd_clear();
  void cmd_solve(const std::vector<Param>& params, const SourceLocation& where);
  void cmd_setkvbase(const std::vector<Param>& params, const SourceLocation& where);
  void cmd_reset(const std::vector<Param>& params, const SourceLocation& where);
  void include(const std::string& path_text, bool is_compile, const SourceLocation& where);
  void cmd_new(const std::vector<Param>& params, size_t first, const SourceLocation& where);
  void cmd_edit(const std::string& object, const std::vector<Param>& params, size_t first,
                const SourceLocation& where, bool create);
  void cmd_set(const std::vector<Param>& params, size_t first, const SourceLocation& where);
  void cmd_batchedit(const std::vector<Param>& params, const SourceLocation& where);
  void cmd_buscoords(const std::string& path_text, const SourceLocation& where);
  void cmd_enable(const std::vector<Param>& params, bool enable, const SourceLocation& where);
  void cmd_switch(const std::vector<Param>& params, bool open, const SourceLocation& where);
  void new_circuit(const std::string& name, const std::vector<Param>& params, size_t first,
                   const SourceLocation& where);
  void apply(model::ElementClass cls, const std::string& name, const std::vector<Param>& params,
             size_t first, const SourceLocation& where, bool create);
  // The element an edit applies to: the existing one, or for New a fresh one (replacing one
  // of the same name, as OpenDSS does); fresh circuit elements join the device order.
  template <class T>
  T& element_to_edit(model::ElementList<T>& list, model::ElementClass cls, const std::string& name,
                     const PropContext& ctx, bool create);
  // Throws when a load or PV system sits on a bus no enabled element connects to a source.
  void check_connected(const SourceLocation& where) const;
  void require_circuit(const SourceLocation& where, const std::string& what) const;
  std::string resolve_path(const std::string& path_text) const;
  // Throws unless `path` is an existing regular file (named `path_text` in the script).
  void check_readable(const std::string& path, const std::string& what,
                      const std::string& path_text, const SourceLocation& where) const;
  // "a.dss -> b.dss -> a.dss" for a Redirect loop message.
  std::string include_chain(const std::string& canonical) const;

  model::Circuit circuit_;
  bool has_circuit_ = false;
  Target target_;
  std::vector<std::string> include_stack_;  // canonical paths being read (loop detection)
  std::vector<std::string> dir_stack_;      // directory that relative paths resolve against
  std::vector<std::string> ignored_;
  int solve_count_ = 0;
  Digest input_digest_;
};

// Class names OpenDSS knows, mapped to ours; false when the class is unknown.
bool lookup_class(const std::string& name, model::ElementClass* cls);

}  // namespace gridrl::dss
