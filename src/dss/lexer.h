// Tokenizing OpenDSS command text: comments, parameters, quoted groups, arrays,
// lower-triangular matrices and inline RPN arithmetic.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"

namespace gridrl::dss {

// One parameter of a command: `name=value` or a positional `value`.
struct Param {
  std::string name;   // as written (case kept); empty for a positional value
  std::string value;  // the text, without the enclosing quotes or brackets
  char open = 0;      // the opening delimiter: '(' '[' '{' '"' '\'' or 0 for a bare word
};

// Removes `!` and `//` comments that are outside quotes and brackets.
std::string strip_comment(std::string_view line);

// Splits command text into parameters. Whitespace and commas separate them; `=` may have
// spaces around it. Throws Error (at `where`) on an unterminated quote or bracket.
std::vector<Param> tokenize(std::string_view text, const SourceLocation& where);

// Typed readings of a parameter value. Each throws Error naming `what` and `where`.
double to_double(const Param& p, const std::string& what, const SourceLocation& where);
int to_int(const Param& p, const std::string& what, const SourceLocation& where);
bool to_bool(const Param& p, const std::string& what, const SourceLocation& where);
// Array of numbers: "[1 2 3]", "(1, 2, 3)", "1 2 3" or a file reference "(file=x.txt)" is
// rejected here (see LoadShape handling).
std::vector<double> to_doubles(const Param& p, const std::string& what,
                               const SourceLocation& where);
// Array of words: "[wye wye]", "[150 150r]".
std::vector<std::string> to_words(const Param& p);
// Square matrix of order n from full or lower-triangular rows separated by '|'.
// Returns n*n values, row-major, symmetric.
std::vector<double> to_matrix(const Param& p, int n, const std::string& what,
                              const SourceLocation& where);
// Order of a '|'-separated lower-triangular or full matrix (number of rows).
int matrix_order(const Param& p);

// Evaluates OpenDSS inline RPN, e.g. "0.00625 12 * 1 +" -> 1.075. Throws on bad input.
double eval_rpn(std::string_view text, const SourceLocation& where);

}  // namespace gridrl::dss
