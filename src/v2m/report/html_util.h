// Small pieces shared by the report page's sections (report_html*.cc): safe
// access to report.json's content, number formatting, table cells. The page
// is rendered from whatever report.json holds, including sections other
// stages add later, so every lookup tolerates a missing key.
#pragma once

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <string>
#include <vector>

namespace v2m::report::html {

// j[key] when j is an object holding it, else null (never inserts, never throws).
const nlohmann::json& Get(const nlohmann::json& j, const char* key);
// The same along a path of keys.
const nlohmann::json& Get(const nlohmann::json& j, std::initializer_list<const char*> path);

// A number with `format` (fmt syntax), "–" for anything else.
std::string Num(const nlohmann::json& value, const char* format = "{:.4g}");
// A fraction as "12.34 %", "–" when not a number.
std::string Percent(const nlohmann::json& fraction);
// A string escaped for HTML; other JSON values as their dump.
std::string Text(const nlohmann::json& value);

// Per record of `records` (an array) the number at `path`, NaN where there is
// none: one plot series. And the string at `key` per record: the x labels.
std::vector<double> Column(const nlohmann::json& records, std::initializer_list<const char*> path);
std::vector<std::string> Labels(const nlohmann::json& records, const char* key);

std::string Row(std::initializer_list<std::string> cells, bool header = false);
std::string NumCell(const std::string& text);

}  // namespace v2m::report::html
