#pragma once
// The one file that spells the keys of summary.json, sweep.json, cost.json, paper.json and the
// `roughgas theory` output (docs/contracts.md), by field tables (json_fields.hpp). Readers throw
// std::runtime_error naming the first missing or malformed key.
#include <nlohmann/json.hpp>
#include <vector>

#include "analysis/cost_study.hpp"
#include "analysis/paper_record.hpp"
#include "analysis/summary.hpp"

namespace roughgas::reports {

nlohmann::json to_json(const analysis::Summary& summary);
analysis::Summary summary_from_json(const nlohmann::json& j);
// summary.json's replica_failures: [{"replica": K, "status": "..."}].
nlohmann::json replica_failures_json(const std::vector<analysis::ReplicaFailure>& failures);

nlohmann::json to_json(const analysis::Sweep& sweep);
analysis::Sweep sweep_from_json(const nlohmann::json& j);

// cost.json and paper.json: what `roughgas cost` and `roughgas paper` write, and what
// `roughgas report DIR` reads back.
nlohmann::json to_json(const analysis::CostStudy& cost);
analysis::CostStudy cost_study_from_json(const nlohmann::json& j);
nlohmann::json to_json(const analysis::PaperRecord& paper);
analysis::PaperRecord paper_record_from_json(const nlohmann::json& j);

// `roughgas theory`: coefficients, steady_state, cooling (and a note where one applies).
nlohmann::json theory_json(const analysis::Theory& theory);
// summary.json's `theory`: the steady state of a driven scene, the cooling state otherwise.
nlohmann::json theory_summary_json(const analysis::Theory& theory);

}  // namespace roughgas::reports
