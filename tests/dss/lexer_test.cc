// The OpenDSS lexer: comments, parameters, arrays, matrices and inline RPN.
#include "dss/lexer.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace gridrl::dss {
namespace {

const SourceLocation kHere{"lexer_test.dss", 7};

std::vector<Param> tok(const std::string& text) { return tokenize(text, kHere); }

TEST(StripComment, BangAndDoubleSlashAtEndOfLine) {
  EXPECT_EQ(strip_comment("New Line.a ! a comment"), "New Line.a ");
  EXPECT_EQ(strip_comment("New Line.a // another"), "New Line.a ");
  EXPECT_EQ(strip_comment("! whole line"), "");
  EXPECT_EQ(strip_comment("// whole line"), "");
}

TEST(StripComment, KeepsCommentCharactersInsideQuotesAndBrackets) {
  EXPECT_EQ(strip_comment("mult=(file=a!b.txt) ! c"), "mult=(file=a!b.txt) ");
  EXPECT_EQ(strip_comment("x=\"a//b\" // c"), "x=\"a//b\" ");
  EXPECT_EQ(strip_comment("x='a!b'"), "x='a!b'");
}

TEST(Tokenize, NamedAndPositional) {
  const std::vector<Param> p = tok("New Line.l1 bus1=a bus2=b 0.5");
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].value, "New");
  EXPECT_EQ(p[1].value, "Line.l1");
  EXPECT_EQ(p[2].name, "bus1");
  EXPECT_EQ(p[2].value, "a");
  EXPECT_TRUE(p[4].name.empty());
  EXPECT_EQ(p[4].value, "0.5");
}

TEST(Tokenize, SpacesAroundEquals) {
  const std::vector<Param> p = tok("nphases= 3 r1 =0.1 x1 = 0.2");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].name, "nphases");
  EXPECT_EQ(p[0].value, "3");
  EXPECT_EQ(p[1].name, "r1");
  EXPECT_EQ(p[1].value, "0.1");
  EXPECT_EQ(p[2].name, "x1");
  EXPECT_EQ(p[2].value, "0.2");
}

TEST(Tokenize, EmptyValueBeforeAnotherAssignment) {
  // "bus1= bus2=b" gives bus1 an empty value; it must not swallow "bus2=b".
  const std::vector<Param> p = tok("bus1= bus2=b");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].name, "bus1");
  EXPECT_EQ(p[0].value, "");
  EXPECT_EQ(p[1].name, "bus2");
  EXPECT_EQ(p[1].value, "b");
}

TEST(Tokenize, CommasSeparate) {
  const std::vector<Param> p = tok("a=1, b=2,c=3");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[2].name, "c");
  EXPECT_EQ(p[2].value, "3");
}

TEST(Tokenize, ArraysInAllFourDelimiters) {
  const std::vector<Param> p = tok("a=[1 2] b=(3 4) c=\"5 6\" d='7 8'");
  ASSERT_EQ(p.size(), 4u);
  const char opens[] = {'[', '(', '"', '\''};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(p[k].open, opens[k]);
    EXPECT_EQ(to_doubles(p[k], "x", kHere).size(), 2u);
  }
  EXPECT_EQ(to_doubles(p[3], "x", kHere)[1], 8.0);
}

TEST(Tokenize, NestedBrackets) {
  const std::vector<Param> p = tok("mult=(file=(x).txt) y=1");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].value, "file=(x).txt");
}

TEST(Tokenize, UnterminatedGroupsThrowWithLocation) {
  for (const char* bad : {"a=[1 2", "a=(1 2", "a=\"1 2", "a='1 2", "a={1"}) {
    try {
      tok(bad);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("lexer_test.dss:7"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("unterminated"), std::string::npos) << e.what();
    }
  }
}

TEST(ToDouble, PlainQuotedBracketedAndRpn) {
  EXPECT_DOUBLE_EQ(to_double(Param{"", "1.5", 0}, "x", kHere), 1.5);
  EXPECT_DOUBLE_EQ(to_double(Param{"", "2.5", '"'}, "x", kHere), 2.5);
  EXPECT_DOUBLE_EQ(to_double(Param{"", "8 1000 /", '('}, "x", kHere), 0.008);
  EXPECT_DOUBLE_EQ(to_double(Param{"", "0.00625 12 * 1 +", '('}, "x", kHere), 1.075);
  EXPECT_THROW(to_double(Param{"", "12..4", 0}, "x", kHere), Error);
  EXPECT_THROW(to_double(Param{"", "abc", 0}, "x", kHere), Error);
  EXPECT_THROW(to_double(Param{"", "", 0}, "x", kHere), Error);
}

TEST(EvalRpn, Operators) {
  EXPECT_DOUBLE_EQ(eval_rpn("2 3 ^", kHere), 8.0);
  EXPECT_DOUBLE_EQ(eval_rpn("4 sqrt", kHere), 2.0);
  EXPECT_DOUBLE_EQ(eval_rpn("1 2 swap -", kHere), 1.0);
  EXPECT_NEAR(eval_rpn("30 sin", kHere), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(eval_rpn("5 chs", kHere), -5.0);
}

TEST(EvalRpn, BadExpressionsThrow) {
  EXPECT_THROW(eval_rpn("1 +", kHere), Error);    // missing operand
  EXPECT_THROW(eval_rpn("1 2", kHere), Error);    // two results
  EXPECT_THROW(eval_rpn("1 0 /", kHere), Error);  // not finite
  EXPECT_THROW(eval_rpn("1 foo", kHere), Error);  // unknown token
  EXPECT_THROW(eval_rpn("", kHere), Error);       // nothing
}

TEST(ToInt, RejectsFractionsAndHugeValues) {
  EXPECT_EQ(to_int(Param{"", "3", 0}, "n", kHere), 3);
  EXPECT_THROW(to_int(Param{"", "3.5", 0}, "n", kHere), Error);
  EXPECT_THROW(to_int(Param{"", "1e12", 0}, "n", kHere), Error);
}

TEST(ToBool, Words) {
  EXPECT_TRUE(to_bool(Param{"", "Yes", 0}, "b", kHere));
  EXPECT_TRUE(to_bool(Param{"", "true", 0}, "b", kHere));
  EXPECT_FALSE(to_bool(Param{"", "n", 0}, "b", kHere));
  EXPECT_THROW(to_bool(Param{"", "maybe", 0}, "b", kHere), Error);
}

TEST(ToMatrix, LowerTriangularWithBars) {
  const std::vector<double> m = to_matrix(Param{"", "1 | 2 3 | 4 5 6", '['}, 3, "m", kHere);
  const std::vector<double> want = {1, 2, 4, 2, 3, 5, 4, 5, 6};
  EXPECT_EQ(m, want);
}

TEST(ToMatrix, FullWithBarsAndWithout) {
  const std::vector<double> want = {1, 2, 2, 3};
  EXPECT_EQ(to_matrix(Param{"", "1 2 | 2 3", '('}, 2, "m", kHere), want);
  EXPECT_EQ(to_matrix(Param{"", "1 2 2 3", '('}, 2, "m", kHere), want);
  EXPECT_EQ(to_matrix(Param{"", "1 2 3", '('}, 2, "m", kHere), want);  // lower triangle run
}

TEST(ToMatrix, WrongSizesThrow) {
  EXPECT_THROW(to_matrix(Param{"", "1 | 2 3", '['}, 3, "m", kHere), Error);
  EXPECT_THROW(to_matrix(Param{"", "1 | 2 3 4 5", '['}, 2, "m", kHere), Error);
  EXPECT_THROW(to_matrix(Param{"", "1 2 3 4 5", '['}, 2, "m", kHere), Error);
  EXPECT_THROW(to_matrix(Param{"", "1 | x 3", '['}, 2, "m", kHere), Error);
  EXPECT_EQ(matrix_order(Param{"", "1 | 2 3 | 4 5 6", '['}), 3);
}

}  // namespace
}  // namespace gridrl::dss
