#include "structure/registry.hpp"

namespace roughgas::structure {

std::string observables_markdown() {
  std::string md =
      "| scene switch | needs from the engine | accumulator | summary.json | method | shown in "
      "|\n|---|---|---|---|---|---|\n";
  for (const auto& o : kObservables) {
    std::string needs;
    const auto add = [&](unsigned bit, const char* what) {
      if (!(o.needs & bit)) return;
      if (!needs.empty()) needs += ", ";
      needs += what;
    };
    add(need::snapshots, "snapshots");
    add(need::collision_log, "collision log");
    add(need::unwrapped, "unwrapped positions");
    add(need::extra_stops, "extra stops");
    md += "| `" + std::string(o.key) + "` | " + needs + " | " + std::string(o.accumulator) + " | " +
          std::string(o.summary) + " | " + std::string(o.method) + " | " + std::string(o.figure) +
          " |\n";
  }
  return md;
}

}  // namespace roughgas::structure
