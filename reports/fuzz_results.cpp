// libFuzzer target for the readers `roughgas report` and `merge` apply to a folder from
// elsewhere (built by reports/fuzz.cmake with -DROUGHGAS_FUZZ=ON). Input starting with '{'
// (after blanks) is a summary.json, anything else a replicas.bin. Contract checked: any bytes
// give a result or a std::exception (InputError, MalformedResult, runtime_error: the one-line
// errors `report` turns into exit 2); a crash, hang, huge allocation or sanitizer report is a
// bug. An accepted summary is also rendered (report.md, results.tex, manifest.json without
// figures) into a scratch folder, so the escaping of every text it carries is exercised.
#if defined(ROUGHGAS_FUZZ_TARGET)  // compiled only into roughgas_fuzz_results

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

#include "ensemble/ensemble.hpp"
#include "reports/report.hpp"
#include "reports/summary_json.hpp"

namespace {

const std::string& scratch() {
  static const std::string d = [] {
    std::string t = (std::filesystem::temp_directory_path() / "roughgas-fuzz-XXXXXX").string();
    if (!mkdtemp(t.data())) std::abort();
    return t;
  }();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace roughgas;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string_view::npos && text[first] == '{') {
    analysis::Summary s;
    try {
      s = reports::summary_from_json(nlohmann::json::parse(text));
    } catch (const std::exception&) {
      return 0;  // refused: `report` says why in one line
    }
    try {
      reports::write_run_report(scratch(), s, false);
    } catch (const std::exception&) {
      // a summary the reader took but the report cannot show: still an orderly error
    }
    return 0;
  }
  try {
    const auto saved = parse_results(std::as_bytes(std::span(data, size)));
    // What load_results promises: each replica once, inside the header's range.
    if (static_cast<int>(saved.results.size()) != saved.last - saved.first) std::abort();
    for (const auto& r : saved.results)
      if (r.index < saved.first || r.index >= saved.last) std::abort();
  } catch (const std::exception&) {
  }
  return 0;
}

#endif
