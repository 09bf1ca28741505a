#include "dss/lexer.h"

#include <cctype>
#include <cmath>

#include "common/strings.h"

namespace gridrl::dss {
namespace {

char closing_for(char open) {
  switch (open) {
    case '(':
      return ')';
    case '[':
      return ']';
    case '{':
      return '}';
    case '"':
      return '"';
    case '\'':
      return '\'';
    default:
      return 0;
  }
}

bool is_separator(char c) { return std::isspace(static_cast<unsigned char>(c)) || c == ','; }

// Reads a delimited group starting at text[*pos] (an opening delimiter). Brackets nest;
// quotes do not. Advances *pos past the closing delimiter.
std::string read_group(std::string_view text, size_t* pos, const SourceLocation& where) {
  const char open = text[*pos];
  const char close = closing_for(open);
  const bool nests = open != close;
  int depth = 1;
  size_t i = *pos + 1;
  for (; i < text.size(); ++i) {
    if (nests && text[i] == open) {
      ++depth;
    } else if (text[i] == close) {
      if (--depth == 0) break;
    }
  }
  if (i >= text.size()) {
    throw Error(where, std::string("unterminated '") + open + "' in: " + std::string(text));
  }
  std::string group(text.substr(*pos + 1, i - *pos - 1));
  *pos = i + 1;
  return group;
}

std::string read_word(std::string_view text, size_t* pos, bool stop_at_equals) {
  size_t start = *pos;
  size_t i = start;
  while (i < text.size() && !is_separator(text[i]) && !(stop_at_equals && text[i] == '=')) ++i;
  *pos = i;
  return std::string(text.substr(start, i - start));
}

void skip_separators(std::string_view text, size_t* pos) {
  while (*pos < text.size() && is_separator(text[*pos])) ++*pos;
}

void skip_spaces(std::string_view text, size_t* pos) {
  while (*pos < text.size() && std::isspace(static_cast<unsigned char>(text[*pos]))) ++*pos;
}

Param read_value(std::string_view text, size_t* pos, const SourceLocation& where) {
  Param p;
  if (*pos < text.size() && closing_for(text[*pos]) != 0) {
    p.open = text[*pos];
    p.value = read_group(text, pos, where);
  } else {
    p.value = read_word(text, pos, false);
  }
  return p;
}

// True when text[pos..] starts with a bare word followed by '=' (possibly after spaces).
bool next_is_assignment(std::string_view text, size_t pos) {
  if (pos >= text.size() || closing_for(text[pos]) != 0 || text[pos] == '=') return false;
  read_word(text, &pos, true);
  skip_spaces(text, &pos);
  return pos < text.size() && text[pos] == '=';
}

std::string describe(const std::string& what, const Param& p) {
  return what + " value '" + p.value + "'";
}

}  // namespace

std::string strip_comment(std::string_view line) {
  char quote = 0;
  int depth = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '(' || c == '[' || c == '{') {
      ++depth;
    } else if ((c == ')' || c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (depth == 0 &&
               (c == '!' || (c == '/' && i + 1 < line.size() && line[i + 1] == '/'))) {
      return std::string(line.substr(0, i));
    }
  }
  return std::string(line);
}

std::vector<Param> tokenize(std::string_view text, const SourceLocation& where) {
  std::vector<Param> params;
  size_t pos = 0;
  skip_separators(text, &pos);
  while (pos < text.size()) {
    if (closing_for(text[pos]) != 0) {
      params.push_back(read_value(text, &pos, where));
    } else {
      std::string word = read_word(text, &pos, true);
      size_t look = pos;
      skip_spaces(text, &look);
      if (look < text.size() && text[look] == '=') {
        pos = look + 1;
        const size_t after_equals = pos;
        skip_spaces(text, &pos);
        if (word.empty())
          throw Error(where, "'=' without a property name in: " + std::string(text));
        // "bus1= bus2=b": the next word is another name=value, so this value is empty.
        if (pos > after_equals && next_is_assignment(text, pos)) {
          Param empty;
          empty.name = word;
          params.push_back(std::move(empty));
          continue;
        }
        Param p = read_value(text, &pos, where);
        p.name = word;
        params.push_back(std::move(p));
      } else {
        Param p;
        p.value = std::move(word);
        params.push_back(std::move(p));
      }
    }
    skip_separators(text, &pos);
  }
  return params;
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;  // OpenDSS's RPN works in degrees

bool is_binary_operator(const std::string& tok) {
  return tok == "+" || tok == "-" || tok == "*" || tok == "/" || tok == "^" || tok == "atan2";
}

// `a tok b`, with b the value that was on top of the stack.
double apply_binary(const std::string& tok, double a, double b) {
  if (tok == "+") return a + b;
  if (tok == "-") return a - b;
  if (tok == "*") return a * b;
  if (tok == "/") return a / b;
  if (tok == "^") return std::pow(a, b);
  return std::atan2(a, b) / kDegToRad;
}

// Applies the one-operand function `tok` to *x; false when `tok` is not one.
bool apply_unary(const std::string& tok, double* x) {
  double& v = *x;
  if (tok == "sqrt")
    v = std::sqrt(v);
  else if (tok == "sqr")
    v = v * v;
  else if (tok == "inv")
    v = 1.0 / v;
  else if (tok == "chs")
    v = -v;
  else if (tok == "ln")
    v = std::log(v);
  else if (tok == "exp")
    v = std::exp(v);
  else if (tok == "log10" || tok == "log")
    v = std::log10(v);
  else if (tok == "sin")
    v = std::sin(v * kDegToRad);
  else if (tok == "cos")
    v = std::cos(v * kDegToRad);
  else if (tok == "tan")
    v = std::tan(v * kDegToRad);
  else if (tok == "asin")
    v = std::asin(v) / kDegToRad;
  else if (tok == "acos")
    v = std::acos(v) / kDegToRad;
  else if (tok == "atan")
    v = std::atan(v) / kDegToRad;
  else if (tok == "deg")
    v = v / kDegToRad;
  else if (tok == "rad")
    v = v * kDegToRad;
  else
    return false;
  return true;
}

}  // namespace

double eval_rpn(std::string_view text, const SourceLocation& where) {
  std::vector<double> stack;
  auto need = [&](size_t n, const std::string& op) {
    if (stack.size() < n)
      throw Error(where, "RPN '" + std::string(text) + "': '" + op + "' needs " +
                             std::to_string(n) + " operand(s)");
  };
  for (const std::string& raw : split(text, " \t\r\n,")) {
    const std::string tok = to_lower(raw);
    double number = 0;
    if (parse_double_strict(tok, &number)) {
      stack.push_back(number);
    } else if (is_binary_operator(tok)) {
      need(2, tok);
      const double b = stack.back();
      stack.pop_back();
      stack.back() = apply_binary(tok, stack.back(), b);
    } else if (tok == "pi") {
      stack.push_back(kPi);
    } else if (tok == "swap") {
      need(2, tok);
      std::swap(stack[stack.size() - 1], stack[stack.size() - 2]);
    } else {
      need(1, tok);
      if (!apply_unary(tok, &stack.back())) {
        throw Error(where, "RPN '" + std::string(text) + "': unknown token '" + raw + "'");
      }
    }
  }
  if (stack.size() != 1 || !std::isfinite(stack.back())) {
    throw Error(where, "RPN '" + std::string(text) + "' does not evaluate to one finite number");
  }
  return stack.back();
}

double to_double(const Param& p, const std::string& what, const SourceLocation& where) {
  double v = 0;
  if (parse_double_strict(p.value, &v)) return v;
  if (p.open == '(' || p.open == '[' || p.open == '"' || p.open == '\'' || p.open == '{') {
    const std::vector<std::string> words = split(p.value, " \t,");
    if (words.size() == 1 && parse_double_strict(words[0], &v)) return v;
    if (p.open == '(' || p.open == '{') return eval_rpn(p.value, where);
  }
  throw Error(where, "bad number: " + describe(what, p));
}

int to_int(const Param& p, const std::string& what, const SourceLocation& where) {
  const double v = to_double(p, what, where);
  if (v != std::floor(v) || std::fabs(v) > 1e9) {
    throw Error(where, "expected a whole number: " + describe(what, p));
  }
  return static_cast<int>(v);
}

bool to_bool(const Param& p, const std::string& what, const SourceLocation& where) {
  const std::string v = to_lower(trim(p.value));
  if (v.empty()) throw Error(where, "expected yes/no: " + describe(what, p));
  if (v[0] == 'y' || v[0] == 't' || v == "1" || v == "on") return true;
  if (v[0] == 'n' || v[0] == 'f' || v == "0" || v == "off") return false;
  throw Error(where, "expected yes/no: " + describe(what, p));
}

std::vector<double> to_doubles(const Param& p, const std::string& what,
                               const SourceLocation& where) {
  std::vector<double> out;
  for (const std::string& w : split(p.value, " \t\r\n,|")) {
    double v = 0;
    if (!parse_double_strict(w, &v)) {
      throw Error(where, "bad number '" + w + "' in " + describe(what, p));
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> to_words(const Param& p) { return split(p.value, " \t\r\n,"); }

int matrix_order(const Param& p) { return static_cast<int>(split(p.value, "|").size()); }

std::vector<double> to_matrix(const Param& p, int n, const std::string& what,
                              const SourceLocation& where) {
  if (n <= 0) throw Error(where, what + ": matrix order must be positive");
  std::vector<std::string> rows = split(p.value, "|");
  std::vector<double> m(static_cast<size_t>(n) * n, 0.0);
  if (rows.size() == 1 && n > 1) {
    // No '|': either the full matrix or the lower triangle written in one run.
    Param whole = p;
    const std::vector<double> v = to_doubles(whole, what, where);
    if (v.size() == static_cast<size_t>(n * n)) return v;
    if (v.size() != static_cast<size_t>(n * (n + 1) / 2)) {
      throw Error(where, what + ": " + std::to_string(v.size()) + " values do not make a " +
                             std::to_string(n) + "x" + std::to_string(n) + " matrix");
    }
    size_t k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) m[i * n + j] = m[j * n + i] = v[k++];
    return m;
  }
  if (rows.size() != static_cast<size_t>(n)) {
    throw Error(where, what + ": " + std::to_string(rows.size()) + " rows given, expected " +
                           std::to_string(n) + " (open or wrong-sized matrix '" + p.value + "')");
  }
  for (int i = 0; i < n; ++i) {
    Param row;
    row.value = rows[i];
    const std::vector<double> v = to_doubles(row, what, where);
    if (v.size() == static_cast<size_t>(i + 1)) {
      for (int j = 0; j <= i; ++j) m[i * n + j] = m[j * n + i] = v[j];
    } else if (v.size() == static_cast<size_t>(n)) {
      for (int j = 0; j < n; ++j) m[i * n + j] = v[j];
    } else {
      throw Error(where, what + ": row " + std::to_string(i + 1) + " has " +
                             std::to_string(v.size()) + " values in matrix '" + p.value + "'");
    }
  }
  return m;
}

}  // namespace gridrl::dss
