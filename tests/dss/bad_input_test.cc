// Bad input: every failure is a gridrl::Error whose message names the file, the line and the
// offending text -- never a crash, a hang or a silently wrong circuit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dss/interpreter.h"
#include "script_dir.h"
#include "session/session.h"

namespace gridrl::dss {
namespace {

using gridrl::testing::ScriptDir;

constexpr const char* kCircuit = "New Circuit.c basekv=12.47\n";

// Runs `text` as file `name` and returns the error message ("" if none was thrown).
std::string error_of(const ScriptDir& d, const std::string& name, const std::string& text) {
  const std::string path = d.write(name, text);
  Interpreter in;
  try {
    in.run_file(path);
  } catch (const InternalError& e) {
    ADD_FAILURE() << "a foreign exception reached the safety net: " << e.what();
    return e.what();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The message names "file:line" and contains every fragment of the offending text.
void expect_names(const std::string& message, const std::string& file_line,
                  std::initializer_list<const char*> fragments) {
  EXPECT_NE(message.find(file_line), std::string::npos) << message;
  for (const char* f : fragments) EXPECT_NE(message.find(f), std::string::npos) << message;
}

TEST(BadInput, UnterminatedBracketAndQuote) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", std::string(kCircuit) + "New Line.l bus1=a bus2=b r1=[1 2\n"),
               "a.dss:2:", {"unterminated '['", "r1=[1 2"});
  expect_names(error_of(d, "b.dss", "New Circuit.c basekv=\"12.47\nSolve\n"),
               "b.dss:1:", {"unterminated '\"'", "basekv"});
}

TEST(BadInput, UnknownCommandClassAndProperty) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", std::string(kCircuit) + "\nFrobnicate now\n"),
               "a.dss:3:", {"unknown command", "Frobnicate"});
  expect_names(error_of(d, "b.dss", std::string(kCircuit) + "New Widget.w bus1=x\n"),
               "b.dss:2:", {"unknown element class", "widget"});
  expect_names(error_of(d, "c.dss", std::string(kCircuit) + "New Line.l1 bus1=a flarp=3\n"),
               "c.dss:2:", {"unknown property 'flarp'", "line.l1"});
  // A near miss gets the property it probably meant; a far one gets no guess.
  expect_names(error_of(d, "f.dss", std::string(kCircuit) + "New Line.l1 bus1=a lenght=3\n"),
               "f.dss:2:", {"unknown property 'lenght'", "(did you mean length?)"});
  EXPECT_EQ(error_of(d, "g.dss", std::string(kCircuit) + "New Line.l1 bus1=a flarp=3\n")
                .find("did you mean"),
            std::string::npos);
  // Unsupported classes are named as such, not "unknown".
  expect_names(error_of(d, "e.dss", std::string(kCircuit) + "New Generator.g bus1=a\n"),
               "e.dss:2:", {"generator", "not supported"});
}

TEST(BadInput, BadNumber) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", std::string(kCircuit) + "New Load.ld bus1=a kw=12..4\n"),
               "a.dss:2:", {"bad number", "kw", "12..4"});
  expect_names(error_of(d, "b.dss", std::string(kCircuit) + "New Load.ld bus1=a kw=(1 0 /)\n"),
               "b.dss:2:", {"1 0 /"});
  expect_names(error_of(d, "c.dss", std::string(kCircuit) + "New Line.l bus1=a.x bus2=b\n"),
               "c.dss:2:", {"bad node 'x'", "bus1 of line.l"});
}

TEST(BadInput, OpenOrWrongSizedMatrix) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", "New LineCode.lc nphases=3 rmatrix=[1 | 2 3 | 4 5\n"),
               "a.dss:1:", {"unterminated '['", "rmatrix"});
  expect_names(error_of(d, "b.dss", "New LineCode.lc nphases=3 rmatrix=[1 | 2 3]\n"),
               "b.dss:1:", {"rmatrix of linecode.lc", "2 rows given, expected 3"});
  expect_names(error_of(d, "c.dss", "New LineCode.lc nphases=2 xmatrix=[1 | 2 3 4]\n"),
               "c.dss:1:", {"xmatrix of linecode.lc", "row 2 has 3 values"});
}

TEST(BadInput, MissingRedirectFile) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", std::string(kCircuit) + "Redirect nothere.dss\n"),
               "a.dss:2:", {"Redirect", "nothere.dss", "not found"});
  expect_names(error_of(d, "b.dss", "Redirect .\n"), "b.dss:1:", {"directory"});
}

TEST(BadInput, RedirectLoops) {
  ScriptDir d;
  expect_names(error_of(d, "self.dss", "! comment\nRedirect self.dss\n"),
               "self.dss:2:", {"loop", "self.dss -> self.dss"});
  d.write("loopb.dss", "\n\nRedirect loopa.dss\n");
  expect_names(error_of(d, "loopa.dss", "Redirect loopb.dss\n"),
               "loopb.dss:3:", {"loop", "loopa.dss -> loopb.dss -> loopa.dss"});
}

TEST(BadInput, UndefinedLineCode) {
  ScriptDir d;
  expect_names(
      error_of(d, "a.dss", std::string(kCircuit) + "New Line.l bus1=a bus2=b linecode=zz\n"),
      "a.dss:2:", {"LineCode 'zz'", "line.l", "not defined"});
}

TEST(BadInput, NoCircuit) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", "\nSolve\n"), "a.dss:2:", {"Solve", "no circuit"});
  expect_names(error_of(d, "b.dss", "New Line.l1 bus1=a bus2=b\n"),
               "b.dss:1:", {"Line.l1", "no circuit"});
  expect_names(error_of(d, "c.dss", "~ kw=3\n"), "c.dss:1:", {"no element to continue"});
}

TEST(BadInput, BinaryGarbage) {
  ScriptDir d;
  std::string garbage = "New Circuit.c\n\x01\x02\xff\xfe";
  garbage += std::string(1, '\0');
  garbage += "\x80zz";
  expect_names(error_of(d, "g.dss", garbage), "g.dss:2:", {"binary"});
  // High bytes without NUL: an unknown command naming the text, not a crash.
  const std::string m = error_of(d, "h.dss", "\xc3\xa9\xff\xfe junk\n");
  expect_names(m, "h.dss:1:", {"unknown command"});
}

TEST(BadInput, EmptyBusName) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", std::string(kCircuit) + "New Line.l1 bus1= bus2=b\n"),
               "a.dss:2:", {"empty bus name", "bus1 of line.l1"});
  expect_names(error_of(d, "b.dss", std::string(kCircuit) + "New Load.ld bus1=.1.2\n"),
               "b.dss:2:", {"empty bus name", "bus1 of load.ld", ".1.2"});
  expect_names(error_of(d, "c.dss", std::string(kCircuit) + "New Transformer.t buses=[a .1]\n"),
               "c.dss:2:", {"empty bus name", "transformer.t"});
}

TEST(BadInput, EmptyFileGivesAnEmptyCircuit) {
  ScriptDir d;
  EXPECT_EQ(error_of(d, "empty.dss", ""), "");  // the reader accepts it; Solve would not
  Interpreter in;
  in.run_file(d.path("empty.dss"));
  EXPECT_FALSE(in.has_circuit());
}

TEST(BadInput, DevicesAndDirectoriesAreNotScripts) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", "Redirect /dev/zero\n"),
               "a.dss:1:", {"/dev/zero", "not a regular file"});
  expect_names(error_of(d, "b.dss", std::string(kCircuit) + "BusCoords /dev/null\n"),
               "b.dss:2:", {"not a regular file"});
  expect_names(
      error_of(d, "c.dss", std::string(kCircuit) + "Redirect " + std::string(5000, 'x') + "\n"),
      "c.dss:2:", {"not found"});
}

TEST(BadInput, OutOfRangeCounts) {
  ScriptDir d;
  expect_names(error_of(d, "a.dss", std::string(kCircuit) + "New Capacitor.c numsteps=1e9\n"),
               "a.dss:2:", {"numsteps"});
  expect_names(error_of(d, "b.dss", "New LineGeometry.g nconds=1e9\n"), "b.dss:1:", {"nconds"});
  expect_names(error_of(d, "c.dss", std::string(kCircuit) + "New Transformer.t windings=11\n"),
               "c.dss:2:", {"windings"});
  expect_names(error_of(d, "e.dss", std::string(kCircuit) + "New Transformer.t wdg=3\n"),
               "e.dss:2:", {"wdg=3", "transformer.t"});
}

TEST(BadInput, IsolatedLoadBusIsReportedAtSolve) {
  ScriptDir d;
  const std::string m =
      error_of(d, "iso.dss", std::string(kCircuit) + "New Load.ld bus1=b9 kw=100\nSolve\n");
  expect_names(m, "iso.dss:3:", {"b9", "load.ld", "iso.dss:2", "not connected"});
  // A disabled line isolates what is behind it.
  const std::string m2 = error_of(d, "off.dss",
                                  std::string(kCircuit) +
                                      "New Line.l bus1=sourcebus bus2=b enabled=no\n"
                                      "New Load.ld bus1=b kw=1\nSolve\n");
  expect_names(m2, "off.dss:4:", {"'b'", "load.ld"});
}

// A hopeless power flow: a 1 GW constant-power load behind a mile of line, with vminpu=0 and
// vlowpu=0 so that it never turns into an impedance (by default OpenDSS, and gridrl, let a load
// below vlowpu draw constant impedance, which always has a solution), has none at all. It must be
// reported as a failure naming the script, never as a converged answer, NaN or a crash.
TEST(BadInput, HopelessPowerFlowIsReportedAsAFailure) {
  ScriptDir d;
  const std::string path =
      d.write("big.dss", std::string(kCircuit) +
                             "New Line.l bus1=sourcebus bus2=b length=1 units=mi\n"
                             "New Load.ld bus1=b kw=1e9 kv=12.47 model=1 vminpu=0 vlowpu=0\n"
                             "Set voltagebases=[12.47]\nCalcVoltageBases\nSolve\n");
  session::Session s;
  try {
    s.run_file(path);
    s.ensure_solved();
  } catch (const InternalError& e) {
    FAIL() << e.what();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("big.dss"), std::string::npos) << m;
    EXPECT_NE(m.find("converge"), std::string::npos) << m;
    return;
  }
  FAIL() << "a circuit without a solution was reported solved (converged: "
         << s.last().last.converged() << ")";
}

}  // namespace
}  // namespace gridrl::dss
