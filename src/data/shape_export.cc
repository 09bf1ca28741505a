#include "data/shape_export.h"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "common/atomic_file.h"
#include "common/error.h"

namespace gridrl::data {
namespace {

namespace fs = std::filesystem;

std::string one_per_line(const std::vector<double>& values) {
  std::string text;
  text.reserve(values.size() * 12);
  char cell[32];
  for (double v : values) {
    std::snprintf(cell, sizeof cell, "%.9g\n", v);
    text += cell;
  }
  return text;
}

std::string shape_definition(const LoadSeries& s, const LoadData& data, const fs::path& kw,
                             const fs::path& kvar, const std::string& assign) {
  char head[256];
  std::snprintf(head, sizeof head, "New LoadShape.%s npts=%d minterval=%.9g useactual=yes\n",
                s.load_name.c_str(), data.rows, data.minutes_per_row);
  return std::string(head) + "~ mult=(file=" + kw.string() + ")\n~ qmult=(file=" + kvar.string() +
         ")\nLoad." + s.load_name + "." + assign + "=" + s.load_name + "\n";
}

}  // namespace

ShapeExport write_load_shapes(const LoadData& data, const std::string& dir,
                              const std::string& assign) {
  if (assign != "yearly" && assign != "daily" && assign != "duty") {
    throw Error("load shapes: '" + assign + "' is not a Load shape property (yearly, daily, duty)");
  }
  std::error_code ec;
  const fs::path root = fs::absolute(dir, ec);
  const fs::path shapes = root / "shapes";
  fs::create_directories(shapes, ec);
  if (ec) throw Error("cannot create " + shapes.string() + ": " + ec.message());
  std::string script = "! " + data.source +
                       " as LoadShapes (gridrl shapes): " + std::to_string(data.loads.size()) +
                       " loads, " + std::to_string(data.rows) + " rows of " +
                       std::to_string(data.minutes_per_row) + " min each\n";
  ShapeExport out;
  for (const LoadSeries& s : data.loads) {
    const fs::path kw = shapes / (s.load_name + "_kw.txt");
    const fs::path kvar = shapes / (s.load_name + "_kvar.txt");
    write_file_atomic(kw.string(), one_per_line(s.p_kw));
    write_file_atomic(kvar.string(), one_per_line(s.q_kvar));
    script += shape_definition(s, data, kw, kvar, assign);
    ++out.shapes;
  }
  out.script = (root / "loadshapes.dss").string();
  write_file_atomic(out.script, script);
  return out;
}

}  // namespace gridrl::data
