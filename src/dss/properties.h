// Property tables: for each OpenDSS class, its properties in OpenDSS's order (positional
// values follow that order) and how each one sets a field of the typed element.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/digest.h"
#include "common/strings.h"
#include "dss/lexer.h"
#include "model/circuit.h"

namespace gridrl::dss {

struct PropContext {
  SourceLocation where;
  model::Circuit* circuit = nullptr;
  std::string element;             // "Line.l1", for messages
  std::string directory;           // of the script being read, for file= references
  Digest* input_digest = nullptr;  // the interpreter's: the numbers of each data file read
  // Whether this edit gave XHL/XHT/XLT (or X12/X13/X23): end_transformer_edit then copies
  // them into XSC. Editing state, so it lives here and not in the model.
  bool transformer_x_named = false;
};

template <class T>
struct Property {
  const char* name;
  std::function<void(T&, const Param&, PropContext&)> set;
};

template <class T>
using PropertyTable = std::vector<Property<T>>;

// Looks a property up: exact name first (case-insensitive), then the first whose name
// starts with `name` (OpenDSS accepts abbreviations). -1 when none.
template <class T>
int find_property(const PropertyTable<T>& table, const std::string& name) {
  for (size_t i = 0; i < table.size(); ++i)
    if (iequals(table[i].name, name)) return static_cast<int>(i);
  for (size_t i = 0; i < table.size(); ++i)
    if (istarts_with(table[i].name, name)) return static_cast<int>(i);
  return -1;
}

// ---- field setters used by the tables ----
template <class T, class M>
Property<T> real_prop(const char* name, double M::*field) {
  return {name, [name, field](T& o, const Param& p, PropContext& c) {
            o.*field = to_double(p, name, c.where);
          }};
}
template <class T, class M>
Property<T> int_prop(const char* name, int M::*field) {
  return {name, [name, field](T& o, const Param& p, PropContext& c) {
            o.*field = to_int(p, name, c.where);
          }};
}
template <class T, class M>
Property<T> bool_prop(const char* name, bool M::*field) {
  return {name, [name, field](T& o, const Param& p, PropContext& c) {
            o.*field = to_bool(p, name, c.where);
          }};
}
template <class T, class M>
Property<T> text_prop(const char* name, std::string M::*field) {
  return {name, [field](T& o, const Param& p, PropContext&) { o.*field = to_lower(p.value); }};
}
// Accepted and kept out of the power flow (ratings, reliability, harmonics, plotting).
template <class T>
Property<T> no_effect(const char* name) {
  return {name, [](T&, const Param&, PropContext&) {}};
}

model::Connection parse_connection(const Param& p, const SourceLocation& where);

// Data files of shapes and curves. `spec` is "file=name", the name relative to the script's
// directory. Rows are a file's lines, each line's numbers separated by commas or spaces;
// Error at the file's line for a word that is not a number.
std::string number_file_path(const std::string& spec, const PropContext& c);
std::vector<std::vector<double>> read_number_rows(const std::string& spec, PropContext& c);
std::vector<double> read_number_file(const std::string& spec, PropContext& c);  // all numbers
// An array property's values: inline, or from "(file=name)" (binary sngfile/dblfile: Error).
std::vector<double> shape_values(const Param& p, const char* what, PropContext& c);

// A bus property's value; messages name the property and the element ("bus1 of line.l1").
inline model::BusConnection bus_value(const std::string& text, const char* prop,
                                      const PropContext& c) {
  return model::parse_bus_connection(text, c.where, std::string(prop) + " of " + c.element);
}

const PropertyTable<model::Vsource>& vsource_properties();
const PropertyTable<model::LineCode>& linecode_properties();
const PropertyTable<model::Line>& line_properties();
const PropertyTable<model::Transformer>& transformer_properties();
const PropertyTable<model::XfmrCode>& xfmrcode_properties();
const PropertyTable<model::Capacitor>& capacitor_properties();
const PropertyTable<model::Reactor>& reactor_properties();
const PropertyTable<model::Load>& load_properties();
const PropertyTable<model::PVSystem>& pvsystem_properties();
const PropertyTable<model::RegControl>& regcontrol_properties();
const PropertyTable<model::CapControl>& capcontrol_properties();
const PropertyTable<model::InvControl>& invcontrol_properties();
const PropertyTable<model::Monitor>& monitor_properties();
const PropertyTable<model::EnergyMeter>& energymeter_properties();
const PropertyTable<model::LoadShape>& loadshape_properties();
const PropertyTable<model::XYCurve>& xycurve_properties();
const PropertyTable<model::TShape>& tshape_properties();
const PropertyTable<model::GrowthShape>& growthshape_properties();
const PropertyTable<model::WireData>& wiredata_properties();
const PropertyTable<model::LineGeometry>& linegeometry_properties();

}  // namespace gridrl::dss

namespace gridrl::dss {
// Runs after each command that edited a transformer (OpenDSS's end-of-edit recalculation);
// `edit` is the context the command's properties were applied with.
// Ends an edit of an InvControl as TInvControlObj.RecalcElementData does: a new or re-listed
// InvControl resolves the PVSystems it controls (DERList, else every enabled PVSystem); one
// that is not defined, or none at all, is an Error at `where`. Its PVSystems lose PFPriority
// unless the mode is VOLTWATT.
void end_invcontrol_edit(model::InvControl& ic, model::Circuit& circuit,
                         const SourceLocation& where);
void end_transformer_edit(model::Transformer& t, const PropContext& edit);
}  // namespace gridrl::dss
