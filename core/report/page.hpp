// What the self-contained pages (viewer.html, report.html) share: the bundled scripts built into
// <executable>/../share/dextrack/ and the escaping that lets data and code sit inline.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace dt {

// The text of a bundled script (viewer.js, report.js), ready to sit inside <script>: from
// $<env> if set, else <executable>/../share/dextrack/<file>. Throws naming the path when missing.
std::string bundled_script(const std::string& file, const char* env);

// JSON for a <script type="application/json"> element: nothing in it can close the element.
std::string inline_json(const nlohmann::json& data);

// A JSON file; InputError naming it when it does not parse.
nlohmann::json read_json_file(const std::string& path);

}  // namespace dt
