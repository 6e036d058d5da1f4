#include "sim/io/torque_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "sim/io/json_reader.hpp"
#include "sim/model/error.hpp"

namespace loopsim {

namespace {

constexpr std::size_t kMaxCsvBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxCsvRows = 1000000;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t a = 0;
  for (;;) {
    const std::size_t b = line.find(',', a);
    cells.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return cells;
    a = b + 1;
  }
}

// The whole cell must be one finite number ("1x", "", "nan" are errors).
bool parse_cell(const std::string& cell, double& v) {
  const char* s = cell.c_str();
  while (*s == ' ') ++s;
  char* end = nullptr;
  v = std::strtod(s, &end);
  if (end == s) return false;
  while (*end == ' ') ++end;
  return *end == '\0' && std::isfinite(v);
}

}  // namespace

// Rows apply from their own time on (zero-order hold), so the first row must
// be at t = 0: an effort before the first row's time would be taken from a row
// that does not apply yet, and no row may start before the run. Times increase
// strictly; every cell is a finite number.
void load_torque_csv(ActuatorLaw& law, const std::string& path, int n) {
  const std::string text = read_input_file(path, kMaxCsvBytes);
  law.csv_t.clear();
  law.csv_tau.clear();
  std::size_t pos = 0;
  long lineno = 0;
  std::vector<std::string> header;
  int tau_col = -1;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string at = path + ":" + std::to_string(lineno) + ": ";
    if (lineno == 1) {
      header = split(line);
      for (size_t c = 0; c < header.size() && tau_col < 0; ++c)
        if (header[c] == "tau_a0") tau_col = static_cast<int>(c);
      bool ok = header[0] == "t" && tau_col > 0 && tau_col + n <= static_cast<int>(header.size());
      for (int i = 0; ok && i < n; ++i) ok = header[tau_col + i] == "tau_a" + std::to_string(i);
      if (!ok) throw InputError(at + "header must start with 't' and contain tau_a0..tau_a" + std::to_string(n - 1));
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      throw InputError(at + "expected " + std::to_string(header.size()) + " columns as in the header, got " +
                       std::to_string(cells.size()));
    std::vector<double> vals(cells.size());
    for (size_t c = 0; c < cells.size(); ++c)
      if (!parse_cell(cells[c], vals[c]))
        throw InputError(at + "column '" + header[c] + "': not a finite number: '" + cells[c] + "'");
    if (law.csv_t.empty() && vals[0] != 0.0)
      throw InputError(at + "column 't': the first row must be at t = 0 (rows apply from their own time on), got " +
                       cells[0]);
    if (!law.csv_t.empty() && !(vals[0] > law.csv_t.back()))
      throw InputError(at + "column 't': time must increase strictly, got " + cells[0] + " after " +
                       std::to_string(law.csv_t.back()));
    if (law.csv_t.size() >= kMaxCsvRows) throw InputError(at + "more than " + std::to_string(kMaxCsvRows) + " rows");
    law.csv_t.push_back(vals[0]);
    law.csv_tau.emplace_back(vals.begin() + tau_col, vals.begin() + tau_col + n);
  }
  if (lineno == 0) throw InputError(path + ": empty torque history");
  if (law.csv_t.empty()) throw InputError(path + ": no rows in torque history");
}

}  // namespace loopsim
