#include "dss/interpreter.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <type_traits>

#include "common/log.h"
#include "common/strings.h"
#include "common/suggest.h"
#include "dss/properties.h"
#include "dss/time_units.h"
#include "model/pv_output.h"

namespace gridrl::dss {
namespace fs = std::filesystem;
using model::ElementClass;

namespace {

constexpr int kMaxIncludeDepth = 64;

struct ClassName {
  const char* name;
  ElementClass cls;
};

const ClassName kClasses[] = {
    {"vsource", ElementClass::kVsource},           {"line", ElementClass::kLine},
    {"transformer", ElementClass::kTransformer},   {"capacitor", ElementClass::kCapacitor},
    {"reactor", ElementClass::kReactor},           {"load", ElementClass::kLoad},
    {"pvsystem", ElementClass::kPVSystem},         {"regcontrol", ElementClass::kRegControl},
    {"capcontrol", ElementClass::kCapControl},     {"invcontrol", ElementClass::kInvControl},
    {"linecode", ElementClass::kLineCode},         {"xfmrcode", ElementClass::kXfmrCode},
    {"loadshape", ElementClass::kLoadShape},       {"wiredata", ElementClass::kWireData},
    {"linegeometry", ElementClass::kLineGeometry}, {"monitor", ElementClass::kMonitor},
    {"xycurve", ElementClass::kXYCurve},           {"tshape", ElementClass::kTShape},
    {"energymeter", ElementClass::kEnergyMeter},   {"growthshape", ElementClass::kGrowthShape},
};

// Classes that exist in OpenDSS and do not change a snapshot power flow here.
const char* const kPassiveClasses[] = {
    "fuse", "relay", "recloser", "swtcontrol", "sensor", "tcc_curve", "spectrum", "priceshape",
};

// Classes that change the power flow and that gridrl does not model (yet).
const char* const kUnsupportedClasses[] = {
    "generator",      "storage",      "storagecontroller",
    "isource",        "expcontrol",   "linespacing",
    "cndata",         "tsdata",       "indmach012",
    "upfc",           "upfccontrol",  "gicline",
    "gictransformer", "vccs",         "windgen",
    "gendispatcher",  "esppvcontrol", "vsconverter",
    "fault",          "autotrans",    "genericpccontrol",
    "dynamicexp",
};

enum class Verb {
  kNew,
  kEdit,
  kMore,
  kRedirect,
  kCompile,
  kClear,
  kSet,
  kCalcVoltageBases,
  kBusCoords,
  kSolve,
  kBatchEdit,
  kDisable,
  kEnable,
  kOpen,
  kClose,
  kIgnored,
  kSetkVBase,
  kSample,
  kReset,
  kUnknown
};

struct VerbName {
  const char* name;
  Verb verb;
};

// OpenDSS accepts abbreviated commands; the table order decides ties ("m" is More).
const VerbName kVerbs[] = {
    {"new", Verb::kNew},
    {"edit", Verb::kEdit},
    {"more", Verb::kMore},
    {"m", Verb::kMore},
    {"~", Verb::kMore},
    {"redirect", Verb::kRedirect},
    {"compile", Verb::kCompile},
    {"clear", Verb::kClear},
    {"set", Verb::kSet},
    {"calcvoltagebases", Verb::kCalcVoltageBases},
    {"buscoords", Verb::kBusCoords},
    {"solve", Verb::kSolve},
    {"batchedit", Verb::kBatchEdit},
    {"disable", Verb::kDisable},
    {"enable", Verb::kEnable},
    {"open", Verb::kOpen},
    {"close", Verb::kClose},
    {"setkvbase", Verb::kSetkVBase},
    {"show", Verb::kIgnored},
    {"plot", Verb::kIgnored},
    {"export", Verb::kIgnored},
    {"visualize", Verb::kIgnored},
    {"interpolate", Verb::kIgnored},
    {"help", Verb::kIgnored},
    {"cleanup", Verb::kIgnored},
    {"closedi", Verb::kIgnored},
    {"sample", Verb::kSample},
    {"reset", Verb::kReset},
    {"totals", Verb::kIgnored},
    {"summary", Verb::kIgnored},
    {"latlongcoords", Verb::kIgnored},
    {"makebuslist", Verb::kIgnored},
    {"guids", Verb::kIgnored},
    {"fileedit", Verb::kIgnored},
    {"obfuscate", Verb::kIgnored},
    {"zsc", Verb::kIgnored},
    {"currents", Verb::kIgnored},
    {"voltages", Verb::kIgnored},
    {"powers", Verb::kIgnored},
    {"losses", Verb::kIgnored},
    {"var", Verb::kIgnored},
    {"addbusmarker", Verb::kIgnored},
    {"clearbusmarkers", Verb::kIgnored},
    {"relcalc", Verb::kIgnored},
};

Verb lookup_verb(const std::string& word) {
  const std::string w = to_lower(word);
  for (const VerbName& v : kVerbs)
    if (w == v.name) return v.verb;
  if (w.size() >= 3) {
    for (const VerbName& v : kVerbs)
      if (istarts_with(v.name, w)) return v.verb;
  }
  return Verb::kUnknown;
}

std::string class_label(ElementClass cls) {
  for (const ClassName& c : kClasses)
    if (c.cls == cls) return c.name;
  return "passive";
}

// Splits "Class.name" -> class, name. Name may be empty.
void split_object(const std::string& object, std::string* cls, std::string* name) {
  const size_t dot = object.find('.');
  *cls = to_lower(trim(object.substr(0, dot)));
  *name = dot == std::string::npos ? "" : to_lower(trim(object.substr(dot + 1)));
}

std::string read_whole_file(const std::string& path, const SourceLocation& where) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(where, "cannot open file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t nul = s.find('\0');
  if (nul != std::string::npos) {
    const int line =
        1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<long>(nul), '\n'));
    throw Error(SourceLocation{path, line},
                "binary byte 0x00: this is a binary file, not an OpenDSS script");
  }
  return s;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

// What like= copies: everything but the element's own control state (a PVSystem's inverter
// state: TPVsystemObj.MakeLike copies the settings, not InverterON).
template <class T>
T copy_like(const T& self, const T& other) {
  T copy = other;
  if constexpr (std::is_same_v<T, model::PVSystem>) {
    copy.inverter_on = self.inverter_on;
    copy.vw_mode = self.vw_mode;
    copy.kw_requested = self.kw_requested;
    copy.kvar_out = self.kvar_out;
  }
  // An InvControl's controlled elements and their state are its own (made at its edit's end).
  if constexpr (std::is_same_v<T, model::InvControl>) {
    copy.resolved = false;
    copy.ders.clear();
  }
  // So is a RegControl's direction (TRegControlObj.MakeLike copies the reverse settings, not
  // InReverseMode, InCogenMode or ReversePending).
  if constexpr (std::is_same_v<T, model::RegControl>) {
    copy.in_reverse_mode = self.in_reverse_mode;
    copy.in_cogen_mode = self.in_cogen_mode;
    copy.reverse_pending = self.reverse_pending;
  }
  return copy;
}

template <class T>
void apply_props(T& obj, const std::vector<Param>& params, size_t first,
                 const PropertyTable<T>& table, model::ElementList<T>& list, PropContext& ctx) {
  int last = -1;
  for (size_t k = first; k < params.size(); ++k) {
    const Param& p = params[k];
    if (p.name.empty()) {
      ++last;
      if (last >= static_cast<int>(table.size())) {
        throw Error(ctx.where,
                    "too many positional values for " + ctx.element + " (at '" + p.value + "')");
      }
    } else if (iequals(p.name, "like")) {
      const T* other = list.find(to_lower(p.value));
      if (other == nullptr) {
        throw Error(ctx.where, ctx.element + ": like=" + p.value + " names no such element");
      }
      const std::string name = obj.name;
      const SourceLocation at = obj.defined_at;
      // The copy replaces what this edit set so far, reactances named before like= included
      // (like= naming the element itself copies nothing).
      if (other != &obj) ctx.transformer_x_named = false;
      obj = copy_like(obj, *other);
      obj.name = name;
      obj.defined_at = at;
      continue;
    } else {
      last = find_property(table, p.name);
      if (last < 0) {
        std::vector<std::string> names;
        for (const auto& prop : table) names.push_back(prop.name);
        const std::string guess = closest_name(to_lower(p.name), names);
        throw Error(ctx.where, "unknown property '" + p.name + "' on " + ctx.element +
                                   (guess.empty() ? "" : " (did you mean " + guess + "?)"));
      }
    }
    table[static_cast<size_t>(last)].set(obj, p, ctx);
  }
}

// Calls fn(list, table) with the circuit's element list and the property table of class
// `cls`; passive classes have neither, fn is not called for them.
template <class Fn>
void with_class(model::Circuit& c, ElementClass cls, Fn&& fn) {
  switch (cls) {
    case ElementClass::kVsource:
      return fn(c.vsources, vsource_properties());
    case ElementClass::kLine:
      return fn(c.lines, line_properties());
    case ElementClass::kTransformer:
      return fn(c.transformers, transformer_properties());
    case ElementClass::kCapacitor:
      return fn(c.capacitors, capacitor_properties());
    case ElementClass::kReactor:
      return fn(c.reactors, reactor_properties());
    case ElementClass::kLoad:
      return fn(c.loads, load_properties());
    case ElementClass::kPVSystem:
      return fn(c.pvsystems, pvsystem_properties());
    case ElementClass::kRegControl:
      return fn(c.regcontrols, regcontrol_properties());
    case ElementClass::kCapControl:
      return fn(c.capcontrols, capcontrol_properties());
    case ElementClass::kInvControl:
      return fn(c.invcontrols, invcontrol_properties());
    case ElementClass::kLineCode:
      return fn(c.linecodes, linecode_properties());
    case ElementClass::kXfmrCode:
      return fn(c.xfmrcodes, xfmrcode_properties());
    case ElementClass::kLoadShape:
      return fn(c.loadshapes, loadshape_properties());
    case ElementClass::kWireData:
      return fn(c.wiredata, wiredata_properties());
    case ElementClass::kLineGeometry:
      return fn(c.linegeometries, linegeometry_properties());
    case ElementClass::kMonitor:
      return fn(c.monitors, monitor_properties());
    case ElementClass::kEnergyMeter:
      return fn(c.energymeters, energymeter_properties());
    case ElementClass::kXYCurve:
      return fn(c.xycurves, xycurve_properties());
    case ElementClass::kTShape:
      return fn(c.tshapes, tshape_properties());
    case ElementClass::kGrowthShape:
      return fn(c.growthshapes, growthshape_properties());
    case ElementClass::kPassive:
      return;
  }
}

// Elements with terminals, which the power flow numbers nodes for in the device order
// (not codes, shapes or controls).
bool in_device_order(ElementClass cls) {
  return cls == ElementClass::kVsource || cls == ElementClass::kLine ||
         cls == ElementClass::kTransformer || cls == ElementClass::kCapacitor ||
         cls == ElementClass::kReactor || cls == ElementClass::kLoad ||
         cls == ElementClass::kPVSystem;
}

// BatchEdit's name pattern: the part of "Class.regex" after the first dot.
std::regex batchedit_pattern(const std::string& spec, size_t dot, const SourceLocation& where) {
  try {
    return std::regex(to_lower(spec.substr(dot + 1)), std::regex::icase);
  } catch (const std::regex_error&) {
    throw Error(where, "BatchEdit: bad pattern in '" + spec + "'");
  }
}

// Set Mode=: OpenDSS's names in its order (first prefix match wins, as its enum lookup).
struct ModeName {
  const char* name;
  bool supported;
  model::SolveMode mode;
};
const ModeName kModes[] = {
    {"snap", true, model::SolveMode::kSnapshot},
    {"daily", true, model::SolveMode::kDaily},
    {"yearly", true, model::SolveMode::kYearly},
    {"m1", false, {}},
    {"ld1", false, {}},
    {"peakday", false, {}},
    {"dutycycle", true, model::SolveMode::kDuty},
    {"direct", false, {}},
    {"mf", false, {}},
    {"faultstudy", false, {}},
    {"m2", false, {}},
    {"m3", false, {}},
    {"ld2", false, {}},
    {"autoadd", false, {}},
    {"dynamic", false, {}},
    {"harmonic", false, {}},
    {"time", false, {}},
    {"harmonict", false, {}},
    {"snapshot", true, model::SolveMode::kSnapshot},
    {"dynamics", false, {}},
    {"harmonics", false, {}},
    {"s", true, model::SolveMode::kSnapshot},
    {"y", true, model::SolveMode::kYearly},
    {"h", false, {}},
    {"t", false, {}},
    {"f", false, {}},
};

model::SolveMode parse_solve_mode(const std::string& value, const SourceLocation& where) {
  const std::string v = to_lower(trim(value));
  const ModeName* found = nullptr;
  for (const ModeName& m : kModes)
    if (v == m.name) found = found == nullptr ? &m : found;
  for (const ModeName& m : kModes)
    if (found == nullptr && !v.empty() && istarts_with(m.name, v)) found = &m;
  if (found == nullptr) throw Error(where, "unknown solution Mode '" + value + "'");
  if (!found->supported) {
    throw Error(where, "Mode=" + value +
                           " is not supported by gridrl (supported: snapshot, "
                           "daily, yearly, duty; see docs/opendss-support.md)");
  }
  return found->mode;
}

// OpenDSS's TSolutionObj.Set_Mode: the clock restarts, ControlMode returns to the last one
// set, and each mode has its default step size and number of steps.
void set_mode(model::SolutionSettings* s, model::SolveMode mode) {
  s->mode = mode;
  s->time = model::SolutionTime{};
  s->control_mode = s->default_control_mode;
  // TSolutionObj.Set_Mode: only the daily and yearly modes sample the meters; Euler again.
  s->sample_meters = mode == model::SolveMode::kDaily || mode == model::SolveMode::kYearly;
  s->trapezoidal = false;
  switch (mode) {
    case model::SolveMode::kSnapshot:
      s->number = 1;
      break;
    case model::SolveMode::kDaily:
      s->step_s = 3600;
      s->number = 24;
      break;
    case model::SolveMode::kYearly:
      s->step_s = 3600;
      s->number = 8760;
      break;
    case model::SolveMode::kDuty:
      s->step_s = 1;
      s->control_mode = model::ControlMode::kTime;
      break;
  }
}

// StepSize: seconds, or a number ending in h, m or s (OpenDSS's interpretTimeStepSize).
double parse_step_size(const Param& p, const SourceLocation& where) {
  std::string v;
  double scale = 1;
  if (!split_time_unit(p.value, &v, &scale)) {
    throw Error(where, "StepSize=" + p.value + ": the unit must be h, m or s");
  }
  double step = 0;
  if (!parse_double_strict(v, &step)) {
    throw Error(where, "StepSize=" + p.value + " is not a number (with an optional h, m or s)");
  }
  step *= scale;
  if (!(step > 0) || !std::isfinite(step)) {
    throw Error(where, "StepSize=" + p.value + ": the step size must be positive");
  }
  return step;
}

// time=[hour sec] (OpenDSS's Set_Time: the hour rounded, halves to even).
model::SolutionTime parse_time(const Param& p, const SourceLocation& where) {
  const std::vector<double> v = to_doubles(p, "time", where);
  if (v.size() != 2) throw Error(where, "Set time= needs [hour seconds], found '" + p.value + "'");
  if (!(v[0] >= 0) || !(v[1] >= 0) || v[0] > 1e9 || !std::isfinite(v[1])) {
    throw Error(where, "Set time=" + p.value + ": hour and seconds must be >= 0");
  }
  model::SolutionTime t;
  t.hour = static_cast<int>(std::nearbyint(v[0]));
  t.sec = v[1];
  return t;
}

}  // namespace

bool lookup_class(const std::string& name, ElementClass* cls) {
  const std::string n = to_lower(name);
  for (const ClassName& c : kClasses) {
    if (n == c.name) {
      *cls = c.cls;
      return true;
    }
  }
  for (const char* p : kPassiveClasses) {
    if (n == p) {
      *cls = ElementClass::kPassive;
      return true;
    }
  }
  return false;
}

void Interpreter::run_file(const std::string& path) {
  dir_stack_.push_back(fs::current_path().string());
  include(path, true, SourceLocation{});
  dir_stack_.pop_back();
}

void Interpreter::run_text(const std::string& text, const std::string& origin,
                           const std::string& directory) {
  dir_stack_.push_back(directory);
  try {
    run_lines(split_lines(text), origin);
  } catch (...) {
    dir_stack_.pop_back();
    throw;
  }
  dir_stack_.pop_back();
}

void Interpreter::run_command(const std::string& line, const SourceLocation& where) {
  if (dir_stack_.empty()) dir_stack_.push_back(fs::current_path().string());
  const std::string text = trim(strip_comment(line));
  if (text.empty()) return;
  run_one(text, where);
}

void Interpreter::run_lines(const std::vector<std::string>& lines, const std::string& file) {
  bool in_block_comment = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    const SourceLocation where{file, static_cast<int>(i + 1)};
    std::string line = trim(lines[i]);
    if (in_block_comment) {
      const size_t end = line.find("*/");
      if (end == std::string::npos) continue;
      in_block_comment = false;
      line = trim(line.substr(end + 2));
    }
    if (line.rfind("/*", 0) == 0) {
      const size_t end = line.find("*/", 2);
      if (end == std::string::npos) {
        in_block_comment = true;
        continue;
      }
      line = trim(line.substr(end + 2));
    }
    line = trim(strip_comment(line));
    if (line.empty()) continue;
    run_one(line, where);
  }
}

void Interpreter::run_one(const std::string& line, const SourceLocation& where) {
  input_digest_.add_bytes(line);
  try {
    // "~kw=5" continues like "~ kw=5": the tilde is a command of its own.
    if (line.size() > 1 && line[0] == '~' && line[1] != ' ') {
      execute(tokenize("~ " + line.substr(1), where), where);
      return;
    }
    execute(tokenize(line, where), where);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // Last line of defence: whatever the reader failed on, the user learns where. The fuzzer
    // treats this message as a finding (it means a check is missing).
    throw InternalError(where,
                        std::string("internal error while reading '") + line + "': " + e.what());
  }
}

std::string Interpreter::resolve_path(const std::string& path_text) const {
  std::string p = trim(path_text);
  for (char& c : p) {
    if (c == '\\') c = '/';
  }
  fs::path path(p);
  if (path.is_relative() && !dir_stack_.empty()) path = fs::path(dir_stack_.back()) / path;
  // error_code overloads throughout: a name the OS rejects (too long, bad characters) must
  // become "not found" here, not a filesystem_error escaping the reader.
  std::error_code ec;
  if (fs::exists(path, ec)) return path.lexically_normal().string();
  // Scripts written on Windows name files case-insensitively.
  const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  fs::directory_iterator it(dir, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (iequals(it->path().filename().string(), path.filename().string())) {
      return it->path().lexically_normal().string();
    }
  }
  return path.lexically_normal().string();
}

void Interpreter::check_readable(const std::string& path, const std::string& what,
                                 const std::string& path_text, const SourceLocation& where) const {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    throw Error(where, what + ": file '" + path_text + "' not found (looked for " + path + ")");
  }
  if (fs::is_directory(st)) {
    throw Error(where, what + ": '" + path_text + "' is a directory, not a file");
  }
  // A FIFO, /dev/zero or /dev/stdin would block or never end.
  if (!fs::is_regular_file(st)) {
    throw Error(where, what + ": '" + path_text + "' is not a regular file");
  }
}

std::string Interpreter::include_chain(const std::string& canonical) const {
  std::string chain;
  for (const std::string& f : include_stack_) chain += fs::path(f).filename().string() + " -> ";
  return chain + fs::path(canonical).filename().string();
}

void Interpreter::include(const std::string& path_text, bool is_compile,
                          const SourceLocation& where) {
  const std::string verb = is_compile ? "Compile" : "Redirect";
  const std::string path = resolve_path(path_text);
  check_readable(path, verb, path_text, where);
  std::error_code ec;
  std::string canonical = fs::weakly_canonical(path, ec).string();
  if (ec) canonical = path;
  if (std::find(include_stack_.begin(), include_stack_.end(), canonical) != include_stack_.end()) {
    throw Error(where, verb + " '" + path_text +
                           "' would read a file that is already being read "
                           "(loop: " +
                           include_chain(canonical) + ")");
  }
  if (static_cast<int>(include_stack_.size()) >= kMaxIncludeDepth) {
    throw Error(where, verb + " '" + path_text + "': Redirect/Compile nested deeper than " +
                           std::to_string(kMaxIncludeDepth));
  }
  const std::string text = read_whole_file(path, where);
  const std::string dir = fs::path(canonical).parent_path().string();
  include_stack_.push_back(canonical);
  dir_stack_.push_back(dir);
  try {
    run_lines(split_lines(text), path);
  } catch (...) {
    include_stack_.pop_back();
    dir_stack_.pop_back();
    throw;
  }
  include_stack_.pop_back();
  dir_stack_.pop_back();
  // Compile moves the current directory to the compiled file's folder (OpenDSS behaviour).
  if (is_compile && !dir_stack_.empty()) dir_stack_.back() = dir;
}

void Interpreter::check_connected(const SourceLocation& where) const {
  const std::optional<model::IsolatedBus> isolated = model::find_isolated_bus(circuit_);
  if (!isolated) return;
  throw Error(where, "Solve: bus '" + isolated->bus + "' of " + isolated->element + " (" +
                         isolated->defined_at.str() +
                         ") is not connected to any source (isolated bus; check its lines, "
                         "transformers and enabled=)");
}

void Interpreter::require_circuit(const SourceLocation& where, const std::string& what) const {
  if (!has_circuit_) {
    throw Error(where, what + " before any 'New Circuit.<name>': the script defines no circuit");
  }
}

void Interpreter::execute(const std::vector<Param>& params, const SourceLocation& where) {
  if (params.empty()) return;
  const Param& head = params[0];
  if (!head.name.empty()) {
    execute_implicit_edit(params, where);
    return;
  }
  const Verb verb = lookup_verb(head.value);
  std::string arg = params.size() > 1 ? params[1].value : "";
  switch (verb) {
    case Verb::kNew:
      cmd_new(params, 1, where);
      break;
    case Verb::kEdit:
      if (params.size() < 2) throw Error(where, "Edit needs Class.name");
      cmd_edit(params[1].value, params, 2, where, false);
      break;
    case Verb::kMore:
      if (!target_.valid) throw Error(where, "'~'/More with no element to continue");
      apply(target_.cls, target_.name, params, 1, where, false);
      break;
    case Verb::kRedirect:
    case Verb::kCompile:
      if (params.size() < 2) throw Error(where, head.value + " needs a file name");
      include(arg, verb == Verb::kCompile, where);
      break;
    case Verb::kClear:
      cmd_clear();
      break;
    case Verb::kSet:
      cmd_set(params, 1, where);
      break;
    case Verb::kCalcVoltageBases:
      require_circuit(where, "CalcVoltageBases");
      if (on_calc_voltage_bases) on_calc_voltage_bases(circuit_, where);
      break;
    case Verb::kBusCoords:
      require_circuit(where, "BusCoords");
      if (params.size() < 2) throw Error(where, "BusCoords needs a file name");
      cmd_buscoords(arg, where);
      break;
    case Verb::kSolve:
      cmd_solve(params, where);
      break;
    case Verb::kBatchEdit:
      cmd_batchedit(params, where);
      break;
    case Verb::kDisable:
    case Verb::kEnable:
      cmd_enable(params, verb == Verb::kEnable, where);
      break;
    case Verb::kOpen:
    case Verb::kClose:
      cmd_switch(params, verb == Verb::kOpen, where);
      break;
    case Verb::kSetkVBase:
      cmd_setkvbase(params, where);
      break;
    case Verb::kSample:
      // OpenDSS samples every Monitor and EnergyMeter here; gridrl samples them after every
      // time step only, which is the same unless a meter would take this extra sample.
      if (circuit_.energymeters.size() > 0) {
        throw Error(where, "'" + head.value +
                               "' with EnergyMeters defined is not supported (gridrl samples "
                               "the meters after every step of a daily or yearly Solve)");
      }
      ignored_.push_back(where.str() + ": " + head.value);
      break;
    case Verb::kReset:
      cmd_reset(params, where);
      break;
    case Verb::kIgnored:
      ignored_.push_back(where.str() + ": " + head.value);
      log::debug(where.str() + ": '" + head.value + "' has no effect in gridrl; skipped");
      break;
    case Verb::kUnknown:
      throw Error(where, "unknown command '" + head.value + "'");
  }
}

void Interpreter::execute_implicit_edit(const std::vector<Param>& params,
                                        const SourceLocation& where) {
  // "Transformer.reg1.Taps=[...]" or an option-less "Class.name.prop=value".
  const Param& head = params[0];
  const std::string full = head.name;
  const size_t last_dot = full.rfind('.');
  const size_t first_dot = full.find('.');
  if (first_dot == std::string::npos || first_dot == last_dot) {
    throw Error(where, "unknown command '" + full + "=" + head.value + "'");
  }
  std::vector<Param> rest = params;
  rest[0].name = full.substr(last_dot + 1);
  cmd_edit(full.substr(0, last_dot), rest, 0, where, false);
}

void Interpreter::cmd_clear() {
  // Keep the revision counter growing: a solver built on the old circuit must notice.
  const int revision = circuit_.revision + 1;
  const int generation = circuit_.generation + 1;
  circuit_ = model::Circuit{};
  circuit_.revision = revision;
  circuit_.generation = generation;
  has_circuit_ = false;
  target_ = Target{};
}

void Interpreter::cmd_solve(const std::vector<Param>& params, const SourceLocation& where) {
  require_circuit(where, "Solve");
  // OpenDSS: "Solve mode=daily number=24" is "Set mode=daily number=24" then Solve.
  if (params.size() > 1) cmd_set(params, 1, where);
  check_connected(where);
  ++solve_count_;
  if (on_solve) on_solve(circuit_, where);
}

void Interpreter::cmd_reset(const std::vector<Param>& params, const SourceLocation& where) {
  // OpenDSS: Reset alone resets monitors, meters, faults and controls; `Reset Meters` (`me...`)
  // the meters only. gridrl resets the meters; the rest has no effect here (as before).
  const std::string what = params.size() > 1 ? to_lower(params[1].value) : "";
  if (what.empty() || what.rfind("me", 0) == 0) {
    ++circuit_.meter_resets;
  }
  if (what.rfind("me", 0) != 0) ignored_.push_back(where.str() + ": " + params[0].value);
}

void Interpreter::cmd_setkvbase(const std::vector<Param>& params, const SourceLocation& where) {
  require_circuit(where, "SetkVBase");
  std::string bus;
  double kv_ln = -1;
  for (size_t k = 1; k < params.size(); ++k) {
    const std::string n = to_lower(params[k].name);
    if (n == "bus") bus = to_lower(params[k].value);
    if (n == "kvll") kv_ln = to_double(params[k], "kVLL", where) / std::sqrt(3.0);
    if (n == "kvln") kv_ln = to_double(params[k], "kVLN", where);
  }
  if (bus.empty() || kv_ln <= 0) throw Error(where, "SetkVBase needs bus= and kVLL= or kVLN=");
  circuit_.bus_kv_base_ln[bus] = kv_ln;
}

void Interpreter::cmd_new(const std::vector<Param>& params, size_t first,
                          const SourceLocation& where) {
  if (params.size() <= first) throw Error(where, "New needs Class.name");
  const Param& obj = params[first];
  std::string object = obj.value;
  if (!obj.name.empty()) {
    if (!iequals(obj.name, "object")) {
      throw Error(where, "New expects Class.name, found '" + obj.name + "=" + obj.value + "'");
    }
  }
  std::string cls, name;
  split_object(object, &cls, &name);
  if (name.empty()) throw Error(where, "New " + object + ": the element needs a name (Class.name)");
  if (cls == "circuit") {
    new_circuit(name, params, first + 1, where);
    // OpenDSS names its export files after the circuit as the script spells it.
    circuit_.name_as_written = trim(object.substr(object.find('.') + 1));
    return;
  }
  cmd_edit(object, params, first + 1, where, true);
}

void Interpreter::new_circuit(const std::string& name, const std::vector<Param>& params,
                              size_t first, const SourceLocation& where) {
  const double base_frequency = circuit_.base_frequency_hz;
  const int revision = circuit_.revision + 1;
  const int generation = circuit_.generation + 1;
  circuit_ = model::Circuit{};
  circuit_.base_frequency_hz = base_frequency;
  circuit_.revision = revision;
  circuit_.generation = generation;
  circuit_.name = name;
  has_circuit_ = true;
  // The circuit's properties are those of its Vsource "source" on bus "sourcebus".
  std::vector<Param> with_bus;
  with_bus.push_back(Param{"bus1", "sourcebus", 0});
  with_bus.insert(with_bus.end(), params.begin() + static_cast<long>(first), params.end());
  cmd_edit("vsource.source", with_bus, 0, where, true);
}

void Interpreter::cmd_edit(const std::string& object, const std::vector<Param>& params,
                           size_t first, const SourceLocation& where, bool create) {
  std::string cls_name, name;
  split_object(object, &cls_name, &name);
  ElementClass cls;
  if (!lookup_class(cls_name, &cls)) {
    for (const char* u : kUnsupportedClasses) {
      if (cls_name == u) {
        throw Error(where, "element class '" + cls_name + "' (" + object +
                               ") is not supported by gridrl; see docs/opendss-support.md");
      }
    }
    throw Error(where, "unknown element class '" + cls_name + "' in '" + object + "'");
  }
  if (name.empty()) throw Error(where, "'" + object + "' needs an element name (Class.name)");
  const bool is_code = cls == ElementClass::kLineCode || cls == ElementClass::kXfmrCode ||
                       cls == ElementClass::kLoadShape || cls == ElementClass::kWireData ||
                       cls == ElementClass::kLineGeometry || cls == ElementClass::kXYCurve ||
                       cls == ElementClass::kTShape || cls == ElementClass::kGrowthShape;
  if (!is_code && cls != ElementClass::kPassive) {
    require_circuit(where, "'" + object + "'");
  }
  if (cls == ElementClass::kPassive) {
    // Parsed so that scripts load; these classes do not change the power flow.
    if (create) {
      auto added = circuit_.passives.add(cls_name + "." + name);
      added.first->class_name = cls_name;
      added.first->defined_at = where;
    } else if (circuit_.passives.find(cls_name + "." + name) == nullptr) {
      throw Error(where, "Edit: " + object + " does not exist");
    }
    target_ = Target{cls, cls_name + "." + name, true};
    return;
  }
  apply(cls, name, params, first, where, create);
}

void Interpreter::apply(ElementClass cls, const std::string& name, const std::vector<Param>& params,
                        size_t first, const SourceLocation& where, bool create) {
  PropContext ctx;
  ctx.where = where;
  ctx.circuit = &circuit_;
  ctx.element = class_label(cls) + "." + name;
  ctx.directory = dir_stack_.empty() ? "." : dir_stack_.back();
  ctx.input_digest = &input_digest_;
  target_ = Target{cls, name, true};
  ++circuit_.revision;

  with_class(circuit_, cls, [&](auto& list, const auto& table) {
    auto& obj = element_to_edit(list, cls, name, ctx, create);
    apply_props(obj, params, first, table, list, ctx);
    // Transformers and XfmrCodes finish each edit with OpenDSS's XSC recalculation.
    using T = std::decay_t<decltype(obj)>;
    if constexpr (std::is_base_of_v<model::Transformer, T>) end_transformer_edit(obj, ctx);
    // Loads finish each edit with OpenDSS's kW/kvar/pf recalculation.
    if constexpr (std::is_same_v<model::Load, T>) model::end_load_edit(obj);
    // PVSystems finish each edit with OpenDSS's evaluation of their output, which moves the
    // inverter's cut-in/cut-out state.
    if constexpr (std::is_same_v<model::PVSystem, T>) model::end_pvsystem_edit(obj, circuit_);
    // An XYCurve's lookups start from its first point again (OpenDSS resets LastValueAccessed
    // when the points are given).
    if constexpr (std::is_same_v<model::XYCurve, T>) obj.last_accessed = 0;
    // InvControls resolve the PVSystems they control.
    if constexpr (std::is_same_v<model::InvControl, T>) end_invcontrol_edit(obj, circuit_, where);
  });
}

template <class T>
T& Interpreter::element_to_edit(model::ElementList<T>& list, ElementClass cls,
                                const std::string& name, const PropContext& ctx, bool create) {
  const SourceLocation& where = ctx.where;
  T* obj = list.find(name);
  if (obj == nullptr) {
    if (!create) throw Error(where, "Edit: " + ctx.element + " does not exist");
    auto added = list.add(name);
    obj = added.first;
    obj->defined_at = where;
    if (in_device_order(cls)) circuit_.device_order.push_back({cls, added.second});
  } else if (create) {
    log::warn(where.str() + ": " + ctx.element +
              " is defined again; the new definition "
              "replaces it");
    obj = list.add(name).first;
    obj->defined_at = where;
  } else {
    return *obj;
  }
  // OpenDSS gives a new LineCode or Line the circuit's frequency as the frequency of its
  // impedance data (LineCode.pas InitPropertyValues, CktElement.pas constructor:
  // BaseFrequency := ActiveCircuit.Fundamental), not 60 Hz: on a 50 Hz circuit the
  // reactances are taken as given, not scaled by 50/60.
  if constexpr (std::is_base_of_v<model::ImpedanceData, T>) {
    obj->base_frequency_hz = circuit_.base_frequency_hz;
  }
  return *obj;
}

void Interpreter::cmd_set(const std::vector<Param>& params, size_t first,
                          const SourceLocation& where) {
  for (size_t k = first; k < params.size(); ++k) {
    const Param& p = params[k];
    const std::string opt = to_lower(p.name.empty() ? p.value : p.name);
    if (p.name.empty()) {
      throw Error(where, "Set expects option=value, found '" + p.value + "'");
    }
    if (opt == "voltagebases" || opt == "vbases") {
      circuit_.voltage_bases_kv = to_doubles(p, "voltagebases", where);
    } else if (opt == "defaultbasefrequency" || opt == "defaultbasefreq" ||
               opt == "basefrequency") {
      const double f = to_double(p, opt, where);
      if (f <= 0) throw Error(where, "base frequency must be positive");
      circuit_.base_frequency_hz = f;
    } else if (opt == "tolerance") {
      const double tol = to_double(p, opt, where);
      if (!(tol > 0)) throw Error(where, "tolerance must be positive");
      circuit_.settings.tolerance = tol;
    } else if (opt == "maxiterations" || opt == "maxiter") {
      const int n = to_int(p, opt, where);
      if (n < 1) throw Error(where, "maxiterations must be >= 1");
      circuit_.settings.max_iterations = n;
    } else if (opt == "maxcontroliter") {
      const int n = to_int(p, opt, where);
      if (n < 1) throw Error(where, "maxcontroliter must be >= 1");
      circuit_.settings.max_control_iterations = n;
    } else if (opt == "controlmode") {
      const std::string v = to_lower(p.value);
      if (v.rfind("stat", 0) == 0)
        circuit_.settings.control_mode = model::ControlMode::kStatic;
      else if (v == "off")
        circuit_.settings.control_mode = model::ControlMode::kOff;
      else if (v.rfind("time", 0) == 0)
        circuit_.settings.control_mode = model::ControlMode::kTime;
      else if (v.rfind("ev", 0) == 0) {
        circuit_.settings.control_mode = model::ControlMode::kEvent;
      } else {
        throw Error(where, "unknown ControlMode '" + p.value + "'");
      }
      // OpenDSS: Set Mode= returns to the last ControlMode the script set.
      circuit_.settings.default_control_mode = circuit_.settings.control_mode;
    } else if (opt == "mode") {
      set_mode(&circuit_.settings, parse_solve_mode(p.value, where));
      ++circuit_.meter_resets;  // OpenDSS resets every meter when the mode is set
    } else if (opt == "year") {
      const int y = to_int(p, opt, where);
      if (y < 0) throw Error(where, "Set year=" + p.value + ": the year must be >= 0");
      // TSolutionObj.Set_Year: the clock starts over and every meter is reset; the loads grow
      // to the year (model::load_nominal_factor).
      circuit_.settings.year = y;
      circuit_.settings.time = model::SolutionTime{};
      ++circuit_.meter_resets;
    } else if (opt == "%growth") {
      // As LoadMult, read at every solve; Y keeps the loads' factors it was built with
      // (OpenDSS does not rebuild it either), and the control queue its actions.
      circuit_.settings.default_growth_rate = 1.0 + to_double(p, opt, where) / 100.0;
    } else if (opt == "trapezoidal") {
      circuit_.settings.trapezoidal = to_bool(p, opt, where);
    } else if (opt == "sampleenergymeters") {
      circuit_.settings.sample_meters = to_bool(p, opt, where);
    } else if (opt == "normvminpu") {
      circuit_.settings.norm_vmin_pu = to_double(p, opt, where);
    } else if (opt == "emergvminpu") {
      circuit_.settings.emerg_vmin_pu = to_double(p, opt, where);
    } else if (opt == "stepsize" || opt == "h") {
      circuit_.settings.step_s = parse_step_size(p, where);
    } else if (opt == "number") {
      const int n = to_int(p, opt, where);
      if (n < 0) throw Error(where, "Set number=" + p.value + ": the number of steps must be >= 0");
      circuit_.settings.number = n;
    } else if (opt == "hour") {
      const int h = to_int(p, opt, where);
      if (h < 0) throw Error(where, "Set hour=" + p.value + ": the hour must be >= 0");
      circuit_.settings.time.hour = h;
    } else if (opt == "sec") {
      const double t = to_double(p, opt, where);
      if (!(t >= 0)) throw Error(where, "Set sec=" + p.value + ": the seconds must be >= 0");
      circuit_.settings.time.sec = t;
    } else if (opt == "time") {
      circuit_.settings.time = parse_time(p, where);
    } else if (opt == "loadmult") {
      circuit_.settings.load_mult = to_double(p, opt, where);
    } else if (opt == "algorithm") {
      const std::string v = to_lower(p.value);
      if (v.rfind("n", 0) == 0 && v.rfind("new", 0) != 0)
        circuit_.settings.algorithm = "normal";
      else if (v.rfind("new", 0) == 0)
        circuit_.settings.algorithm = "newton";
      else
        throw Error(where, "unknown algorithm '" + p.value + "'");
    } else if (opt == "datapath") {
      if (!dir_stack_.empty()) dir_stack_.back() = resolve_path(p.value);
    } else {
      log::warn(where.str() + ": Set " + opt + "=" + p.value + " has no effect in gridrl; ignored");
    }
  }
}

void Interpreter::cmd_batchedit(const std::vector<Param>& params, const SourceLocation& where) {
  if (params.size() < 2) throw Error(where, "BatchEdit needs Class..pattern");
  const std::string spec = params[1].value;
  // "Class.regex": "loadshape..*" is class loadshape with the pattern ".*".
  const size_t dot = spec.find('.');
  if (dot == std::string::npos) throw Error(where, "BatchEdit expects Class.regex, got " + spec);
  const std::string cls_name = to_lower(spec.substr(0, dot));
  const std::regex pattern = batchedit_pattern(spec, dot, where);
  ElementClass cls;
  if (!lookup_class(cls_name, &cls)) throw Error(where, "BatchEdit: unknown class " + cls_name);
  std::vector<std::string> names;
  with_class(circuit_, cls, [&](const auto& list, const auto&) {
    for (const auto& e : list.items())
      if (std::regex_match(e.name, pattern)) names.push_back(e.name);
  });
  for (const std::string& n : names) apply(cls, n, params, 2, where, false);
}

void Interpreter::cmd_buscoords(const std::string& path_text, const SourceLocation& where) {
  const std::string path = resolve_path(path_text);
  check_readable(path, "BusCoords", path_text, where);
  std::ifstream in(path);
  if (!in) throw Error(where, "BusCoords: cannot open '" + path_text + "'");
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    const std::string text = trim(strip_comment(line));
    if (text.empty()) continue;
    const std::vector<std::string> parts = split(text, " \t,");
    double x = 0, y = 0;
    if (parts.size() < 3 || !parse_double_strict(parts[1], &x) ||
        !parse_double_strict(parts[2], &y)) {
      // A header line ("Bus,X,Y") is common; anything else is an error.
      if (row == 1) continue;
      throw Error(SourceLocation{path, row}, "expected 'bus x y', found '" + text + "'");
    }
    circuit_.bus_coords[to_lower(parts[0])] = model::BusCoordinate{x, y};
  }
}

void Interpreter::cmd_enable(const std::vector<Param>& params, bool enable,
                             const SourceLocation& where) {
  if (params.size() < 2) throw Error(where, "Enable/Disable needs Class.name");
  std::vector<Param> edit;
  edit.push_back(Param{"enabled", enable ? "yes" : "no", 0});
  cmd_edit(params[1].value, edit, 0, where, false);
}

void Interpreter::cmd_switch(const std::vector<Param>& params, bool open,
                             const SourceLocation& where) {
  (void)open;
  if (params.size() < 2) throw Error(where, "Open/Close needs Class.name");
  throw Error(where, "Open/Close of terminals is not supported; use 'Edit Line.x enabled=no'");
}

}  // namespace gridrl::dss
