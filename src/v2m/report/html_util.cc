#include "v2m/report/html_util.h"

#include "v2m/report/report_html.h"

#include <fmt/format.h>

#include <cmath>

namespace v2m::report::html {

using nlohmann::json;

const json& Get(const json& j, const char* key) {
  static const json null;
  if (!j.is_object()) return null;
  const auto it = j.find(key);
  return it == j.end() ? null : *it;
}

const json& Get(const json& j, std::initializer_list<const char*> path) {
  const json* node = &j;
  for (const char* key : path) node = &Get(*node, key);
  return *node;
}

std::string Num(const json& value, const char* format) {
  if (!value.is_number()) return "–";
  return fmt::format(fmt::runtime(format), value.get<double>());
}

std::string Percent(const json& fraction) {
  return fraction.is_number() ? fmt::format("{:.2f} %", 100 * fraction.get<double>()) : "–";
}

std::string Text(const json& value) { return EscapeHtml(value.is_string() ? value.get<std::string>() : value.dump()); }

std::vector<double> Column(const json& records, std::initializer_list<const char*> path) {
  std::vector<double> values;
  if (!records.is_array()) return values;
  for (const json& r : records) {
    const json& v = Get(r, path);
    values.push_back(v.is_number() ? v.get<double>() : NAN);
  }
  return values;
}

std::vector<std::string> Labels(const json& records, const char* key) {
  std::vector<std::string> labels;
  if (!records.is_array()) return labels;
  for (const json& r : records) {
    const json& v = Get(r, key);
    labels.push_back(v.is_string() ? v.get<std::string>() : v.dump());
  }
  return labels;
}

std::string Row(std::initializer_list<std::string> cells, bool header) {
  std::string row = "<tr>";
  for (const std::string& c : cells) row += header ? "<th>" + c + "</th>" : "<td>" + c + "</td>";
  return row + "</tr>\n";
}

std::string NumCell(const std::string& text) { return "<td class=\"num\">" + text + "</td>"; }

}  // namespace v2m::report::html
