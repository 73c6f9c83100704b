#include "preset_docs.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace granbend {

namespace {

std::vector<std::string> backticked(const std::string& s) {
  std::vector<std::string> out;
  for (std::size_t a = s.find('`'); a != std::string::npos; a = s.find('`', a + 1)) {
    const std::size_t b = s.find('`', a + 1);
    if (b == std::string::npos) break;
    out.push_back(s.substr(a + 1, b - a - 1));
    a = b;
  }
  return out;
}

std::string trimmed_without_ticks(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
  const auto first = s.find_first_not_of(" \t"), last = s.find_last_not_of(" \t");
  return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
}

bool ends_with(const std::string& s, const std::string& t) {
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

}  // namespace

std::map<std::string, PresetKeyDoc> parse_preset_docs(const std::string& markdown) {
  std::map<std::string, PresetKeyDoc> out;
  std::vector<std::string> sections;  // backticked names of the current "##" heading
  std::istringstream in(markdown);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      sections = backticked(line.substr(0, line.find(':')));
      continue;
    }
    if (line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(cell);
    if (cells.size() < 4) continue;  // "", key, default, meaning
    const PresetKeyDoc doc{trimmed_without_ticks(cells[2]), trimmed_without_ticks(cells[3])};
    std::string prefix;  // "continued." of "`continued.min_reload_strain`, `max_reload_strain`"
    for (const std::string& named : backticked(cells[1])) {
      if (named.find('*') != std::string::npos) continue;
      std::string key = named;
      if (key.find('.') != std::string::npos)
        prefix = key.substr(0, key.rfind('.') + 1);
      else if (!prefix.empty())
        key = prefix + key;
      const std::string first = key.substr(0, key.find('.'));
      std::string path;
      if (sections.size() > 1 && std::find(sections.begin(), sections.end(), first) != sections.end())
        path = "/" + key;  // "dynamics.steps" under "## `dynamics`, `output`"
      else if (sections.size() == 1)
        path = "/" + sections[0] + "/" + key;
      else
        path = "/" + key;  // top level
      std::replace(path.begin(), path.end(), '.', '/');
      out[path] = doc;
    }
  }
  return out;
}

std::string preset_key_unit(const std::string& path) {
  const auto ends = [&](const char* s) { return ends_with(path, s); };
  if (ends("pressure") || ends("/kn") || ends("/kt")) return "k";
  if (ends("_rate")) return "1/time";
  if (ends("/sizes/min") || ends("/sizes/max") || ends("/skin")) return "D";
  if (ends("steps") || ends("_interval")) return "steps";
  if (ends("/density")) return "mass/D²";
  if (ends("save_strains") || ends("strain_increment") || ends("reload_strain")) return "strain";
  if (ends("/frames/width") || ends("/frames/height")) return "px";
  return {};
}

}  // namespace granbend
