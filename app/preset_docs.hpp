#pragma once
// The key tables of docs/presets.md as data: the GUI's form shows them as tooltips, and
// presets/schema.json carries them as "description" (for editors that read JSON Schema; a
// test keeps the two in step).
#include <map>
#include <string>

namespace granbend {

struct PresetKeyDoc {
  std::string default_text;  // the table's "default" cell
  std::string meaning;       // its "meaning" cell
};

// "## `section`..." headings, then "| `key` | default | meaning |" rows, by JSON path
// ("/assembly/count"). Rows of several keys ("`sizes.min`, `sizes.max`") give each; rows with
// a wildcard ("`relax.*`") are left out.
std::map<std::string, PresetKeyDoc> parse_preset_docs(const std::string& markdown);

// The unit of a preset key by its JSON path (README "Units and conventions": D = 1, k = 1), or
// "" for a pure number, a count of particles, a switch or a name.
std::string preset_key_unit(const std::string& path);

}  // namespace granbend
