// The OpenDSS interpreter: language features and OpenDSS's order-dependent property semantics.
#include "dss/interpreter.h"

#include <gtest/gtest.h>

#include <string>

#include "script_dir.h"

namespace gridrl::dss {
namespace {

using gridrl::testing::ScriptDir;

constexpr const char* kCircuit = "New Circuit.c basekv=12.47\n";

model::Circuit run(Interpreter& in, const std::string& text) {
  in.run_text(text, "test.dss", ".");
  return in.circuit();
}

model::Circuit run(const std::string& text) {
  Interpreter in;
  return run(in, text);
}

TEST(Interpreter, CommentsOfEveryKind) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "! a comment line\n"
                               "// another\n"
                               "/* a block\n"
                               "New Line.hidden bus1=a bus2=b\n"
                               "*/\n"
                               "/* one-line block */ New Line.l1 bus1=a bus2=b ! end of line\n"
                               "New Line.l2 bus1=b bus2=c // end of line\n");
  EXPECT_EQ(c.lines.size(), 2u);
  EXPECT_EQ(c.lines.find("hidden"), nullptr);
  EXPECT_EQ(c.lines.find("l2")->bus2.bus, "c");
}

TEST(Interpreter, TildeAndMoreContinue) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Line.l1 bus1=a\n"
                               "~ bus2=b\n"
                               "  ~length=2\n"
                               "more units=kft\n");
  const model::Line* l = c.lines.find("l1");
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->bus2.bus, "b");
  EXPECT_EQ(l->length, 2.0);
  EXPECT_EQ(l->length_units, model::LengthUnit::kKft);
}

TEST(Interpreter, CaseInsensitive) {
  const model::Circuit c =
      run("new circuit.C BaseKV=4.16\nNEW LINE.L1 BUS1=A BUS2=B LENGTH=3\n"
          "edit line.l1 Length=4\n");
  EXPECT_EQ(c.vsources.find("source")->base_kv, 4.16);
  EXPECT_EQ(c.lines.find("l1")->bus1.bus, "a");
  EXPECT_EQ(c.lines.find("l1")->length, 4.0);
}

TEST(Interpreter, SpacesAroundEqualsAndQuotedArrays) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Transformer.t phases= 3 windings =2 buses = [a b] "
                               "conns='wye delta' kvs=\"12.47 0.48\" kvas=(500 500)\n");
  const model::Transformer* t = c.transformers.find("t");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->windings[1].bus.bus, "b");
  EXPECT_EQ(t->windings[1].conn, model::Connection::kDelta);
  EXPECT_EQ(t->windings[1].kv, 0.48);
  EXPECT_EQ(t->windings[1].kva, 500);
}

TEST(Interpreter, LowerTriangularAndFullMatrices) {
  const model::Circuit c =
      run("New LineCode.lt nphases=3 rmatrix=[1 | 2 3 | 4 5 6] xmatrix=(1 2 4 2 3 5 4 5 6)\n"
          "New LineCode.two nphases=2 cmatrix=[1 2 | 2 3]\n");
  const model::LineCode* lt = c.linecodes.find("lt");
  ASSERT_NE(lt, nullptr);
  EXPECT_EQ(lt->rmatrix, lt->xmatrix);
  EXPECT_EQ(lt->rmatrix[2], 4.0);
  EXPECT_EQ(lt->rmatrix[6], 4.0);
  EXPECT_TRUE(lt->matrices_given);
  EXPECT_TRUE(c.linecodes.find("two")->cmatrix_given);
}

TEST(Interpreter, InlineRpn) {
  const model::Circuit c =
      run(std::string(kCircuit) + "New Transformer.t xhl=(8 1000 /) tap=(0.00625 12 * 1 +)\n");
  const model::Transformer* t = c.transformers.find("t");
  EXPECT_DOUBLE_EQ(t->xhl, 0.008);
  EXPECT_DOUBLE_EQ(t->windings[0].tap, 1.075);
}

TEST(Interpreter, PositionalValuesContinueAfterNamedOne) {
  // 8500-Node writes "switch=y R1=1 1 1 1": the bare values are x1, r0, x0.
  const model::Circuit c =
      run(std::string(kCircuit) + "New Line.sw bus1=a bus2=b switch=y R1=2 3 4 5\n");
  const model::Line* l = c.lines.find("sw");
  EXPECT_TRUE(l->is_switch);
  EXPECT_EQ(l->r1, 2.0);
  EXPECT_EQ(l->x1, 3.0);
  EXPECT_EQ(l->r0, 4.0);
  EXPECT_EQ(l->x0, 5.0);
  EXPECT_EQ(l->length, 0.001);  // switch=y reset the length
}

TEST(Interpreter, PositionalValuesFromTheStart) {
  // Line's first properties are bus1, bus2, linecode, length.
  const model::Circuit c = run(std::string(kCircuit) + "New Line.l a b\n~ length=2\n");
  EXPECT_EQ(c.lines.find("l")->bus1.bus, "a");
  EXPECT_EQ(c.lines.find("l")->bus2.bus, "b");
}

TEST(Interpreter, LikeCopiesThenOverrides) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Load.a bus1=x kw=50 kvar=20 kv=0.48 phases=1\n"
                               "New Load.b like=a bus1=y kw=70\n");
  const model::Load* b = c.loads.find("b");
  EXPECT_EQ(b->name, "b");
  EXPECT_EQ(b->bus1.bus, "y");
  EXPECT_EQ(b->kv, 0.48);
  EXPECT_EQ(b->phases, 1);
  EXPECT_EQ(b->kw, 70.0);
}

TEST(Interpreter, ImplicitEdits) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Transformer.reg1 phases=1 buses=[a.1 b.1] kvs=[2.4 2.4]\n"
                               "New RegControl.x transformer=reg1 winding=2\n"
                               "Transformer.reg1.Taps=[1.0 1.0625]\n"
                               "RegControl.x.maxtapchange=1\n");
  EXPECT_EQ(c.transformers.find("reg1")->windings[1].tap, 1.0625);
  EXPECT_EQ(c.regcontrols.find("x")->max_tap_change, 1);
}

TEST(Interpreter, RedirectIsRelativeToTheIncludingFile) {
  ScriptDir d;
  d.write("sub/codes.dss", "Redirect more/lc.dss\n");  // relative to sub/
  d.write("sub/more/lc.dss", "New LineCode.lc nphases=1 r1=0.5\n");
  d.write("sub/loads.dss", "New Load.ld bus1=b kw=1\n");
  const std::string main = d.write("main.dss", std::string(kCircuit) +
                                                   "Redirect sub/codes.dss\n"
                                                   "Redirect sub/loads.dss\n");
  Interpreter in;
  in.run_file(main);
  EXPECT_EQ(in.circuit().linecodes.find("lc")->r1, 0.5);
  EXPECT_NE(in.circuit().loads.find("ld"), nullptr);
}

TEST(Interpreter, CompileChangesTheDirectory) {
  ScriptDir d;
  d.write("feeder/master.dss", std::string(kCircuit));
  d.write("feeder/extra.dss", "New Load.ld bus1=b kw=1\n");
  // After Compile, relative names resolve in feeder/ (OpenDSS changes directory).
  const std::string main = d.write("run.dss", "Compile feeder/master.dss\nRedirect extra.dss\n");
  Interpreter in;
  in.run_file(main);
  EXPECT_NE(in.circuit().loads.find("ld"), nullptr);
}

TEST(Interpreter, NodeSuffixes) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Line.a bus1=x.1.2.3.0 bus2=y.0.2 phases=2\n"
                               "New Line.b bus1=x.3.2 bus2=z.4.5.6 phases=2\n"
                               "New Line.c bus1=X bus2=w.1\n");
  EXPECT_EQ(c.lines.find("a")->bus1.nodes, (std::vector<int>{1, 2, 3, 0}));
  EXPECT_EQ(c.lines.find("a")->bus2.nodes, (std::vector<int>{0, 2}));
  EXPECT_EQ(c.lines.find("b")->bus1.nodes, (std::vector<int>{3, 2}));
  EXPECT_EQ(c.lines.find("b")->bus2.nodes, (std::vector<int>{4, 5, 6}));
  EXPECT_TRUE(c.lines.find("c")->bus1.nodes.empty());  // defaults 1..n later
  EXPECT_EQ(c.lines.find("c")->bus1.bus, "x");
}

TEST(Interpreter, BatchEditMatchesByRegex) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Load.res1 bus1=a kw=1\nNew Load.res2 bus1=a kw=1\n"
                               "New Load.com1 bus1=a kw=1\n"
                               "BatchEdit Load.res.* kw=5\n");
  EXPECT_EQ(c.loads.find("res1")->kw, 5.0);
  EXPECT_EQ(c.loads.find("res2")->kw, 5.0);
  EXPECT_EQ(c.loads.find("com1")->kw, 1.0);
}

TEST(Interpreter, LengthUnits) {
  const model::Circuit c =
      run(std::string(kCircuit) +
          "New Line.a bus1=a bus2=b units=ft\nNew Line.b bus1=a bus2=b units=mi\n"
          "New Line.c bus1=a bus2=b units=kft\nNew Line.d bus1=a bus2=b units=km\n"
          "New Line.e bus1=a bus2=b units=m\nNew Line.f bus1=a bus2=b units=none\n");
  EXPECT_EQ(c.lines.find("a")->length_units, model::LengthUnit::kFoot);
  EXPECT_EQ(c.lines.find("b")->length_units, model::LengthUnit::kMile);
  EXPECT_EQ(c.lines.find("c")->length_units, model::LengthUnit::kKft);
  EXPECT_EQ(c.lines.find("d")->length_units, model::LengthUnit::kKm);
  EXPECT_EQ(c.lines.find("e")->length_units, model::LengthUnit::kMeter);
  EXPECT_EQ(c.lines.find("f")->length_units, model::LengthUnit::kNone);
  EXPECT_DOUBLE_EQ(model::meters_per_unit(model::LengthUnit::kKft), 304.8);
  EXPECT_DOUBLE_EQ(model::meters_per_unit(model::LengthUnit::kMile), 1609.344);
}

TEST(LoadSemantics, KwAfterKvarReturnsToKwPf) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Load.a bus1=x kvar=30 kw=100 pf=0.8\n"
                               "New Load.b bus1=x kw=100 kvar=30\n");
  double kw = 0, kvar = 0;
  model::load_kw_kvar(*c.loads.find("a"), &kw, &kvar);
  EXPECT_DOUBLE_EQ(kw, 100);
  EXPECT_NEAR(kvar, 75, 1e-9);  // from pf, the kvar=30 is forgotten
  model::load_kw_kvar(*c.loads.find("b"), &kw, &kvar);
  EXPECT_DOUBLE_EQ(kvar, 30);
}

TEST(TransformerSemantics, WindingsResetsWindingData) {
  const model::Circuit c = run(std::string(kCircuit) + "New Transformer.t kv=4.16 windings=3\n");
  const model::Transformer* t = c.transformers.find("t");
  ASSERT_EQ(t->windings.size(), 3u);
  EXPECT_EQ(t->windings[0].kv, 12.47);  // kv= before windings= was lost
}

TEST(TransformerSemantics, KvaOnWindingOnePropagates) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Transformer.a windings=3 kva=50\n"
                               "New Transformer.b windings=3 wdg=2 kva=25\n"
                               "New Transformer.c wdg=2 kva=25\n");
  for (const model::Winding& w : c.transformers.find("a")->windings) EXPECT_EQ(w.kva, 50);
  const model::Transformer* b = c.transformers.find("b");
  EXPECT_EQ(b->windings[0].kva, 1000);  // 3 windings: only winding 2 changes
  EXPECT_EQ(b->windings[1].kva, 25);
  EXPECT_EQ(c.transformers.find("c")->windings[0].kva, 25);  // 2 windings: copied back
}

TEST(TransformerSemantics, LoadLossSplitsOverWindingsOneAndTwo) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Transformer.t windings=3 %loadloss=1\n"
                               "New Transformer.u %loadloss=1 %rs=[0.3 0.4]\n");
  const model::Transformer* t = c.transformers.find("t");
  EXPECT_EQ(t->windings[0].pct_r, 0.5);
  EXPECT_EQ(t->windings[1].pct_r, 0.5);
  EXPECT_EQ(t->windings[2].pct_r, 0.2);                         // untouched
  EXPECT_EQ(c.transformers.find("u")->windings[0].pct_r, 0.3);  // the later one wins
}

TEST(TransformerSemantics, ArrayPropertiesLeaveTheLastWindingActive) {
  const model::Circuit c =
      run(std::string(kCircuit) + "New Transformer.t kvs=[12.47 0.48] tap=1.05\n");
  const model::Transformer* t = c.transformers.find("t");
  EXPECT_EQ(t->windings[0].tap, 1.0);
  EXPECT_EQ(t->windings[1].tap, 1.05);
}

TEST(TransformerSemantics, ThreeWindingHiddenReactanceDefaults) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Transformer.none windings=3\n"
                               "New Transformer.one windings=3 xhl=5\n"
                               "New Transformer.zero windings=3 xhl=0 xlt=0\n");
  // No XHL/XHT/XLT named: XSC keeps 7 % from the 2-winding constructor and 30 % for the
  // pairs the resize added (not 35 %).
  EXPECT_EQ(c.transformers.find("none")->xsc, (std::vector<double>{7, 30, 30}));
  // Naming one copies all three, with 35/30 for the ones not named.
  EXPECT_EQ(c.transformers.find("one")->xsc, (std::vector<double>{5, 35, 30}));
  // A zero reactance puts the default back.
  EXPECT_EQ(c.transformers.find("zero")->xsc, (std::vector<double>{7, 35, 30}));
}

TEST(TransformerSemantics, LikeAndXfmrCodeReplaceReactancesNamedBefore) {
  const model::Circuit c = run(std::string(kCircuit) +
                               "New Transformer.b xscarray=[9]\n"
                               "New XfmrCode.code xscarray=[11]\n"
                               "New Transformer.like_b xhl=5 like=b\n"
                               "New Transformer.coded xhl=5 xfmrcode=code\n"
                               "New Transformer.after xscarray=[9]\n"
                               "Edit Transformer.after xhl=6\n");
  // XHL before like=/xfmrcode= is overwritten with the copied element, XSC included.
  EXPECT_EQ(c.transformers.find("like_b")->xsc, (std::vector<double>{9}));
  EXPECT_EQ(c.transformers.find("coded")->xsc, (std::vector<double>{11}));
  // An edit naming XHL copies it into XSC, whatever an earlier command set.
  EXPECT_EQ(c.transformers.find("after")->xsc, (std::vector<double>{6}));
}

TEST(Interpreter, ClearStartsOver) {
  Interpreter in;
  run(in, std::string(kCircuit) + "New Load.a bus1=x\nClear\n");
  EXPECT_FALSE(in.has_circuit());
  EXPECT_EQ(in.circuit().loads.size(), 0u);
}

TEST(Interpreter, SetOptions) {
  const model::Circuit c =
      run(std::string(kCircuit) + "Set voltagebases=[115 12.47 0.48] tolerance=1e-6 maxiter=30\n");
  EXPECT_EQ(c.voltage_bases_kv, (std::vector<double>{115, 12.47, 0.48}));
  EXPECT_EQ(c.settings.tolerance, 1e-6);
  EXPECT_EQ(c.settings.max_iterations, 30);
}

}  // namespace
}  // namespace gridrl::dss
