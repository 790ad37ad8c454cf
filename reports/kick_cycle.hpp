#pragma once
// The kick cycle in a run report (summary.json "kick_cycle"): T_tr, T_rot and K_omega of the
// snapshots against their phase within the kick interval, as a table and a figure. Shown when
// kicks are rarer than a few collisions per particle (f_dr < kKickCycleShownBelow Omega), where
// each kick draws a visible sawtooth in T_rot; at higher f_dr the cycle is flat within errors.
#include <string>

#include "analysis/summary.hpp"
#include "reports/report_parts.hpp"

namespace roughgas::reports {

inline constexpr double kKickCycleShownBelow = 3.0;  // in units of the collision rate Omega

// The summary has a kick cycle and its f_dr is below kKickCycleShownBelow Omega.
bool kick_cycle_shown(const analysis::Summary& s);

// One row per phase bin: phase range, snapshots, T_tr, T_rot, K_omega (value(error)).
Table kick_cycle_table(const analysis::KickCycle& kc);

// DIR/kick_cycle.csv (phase, value and error of each quantity, the time averages) and its
// figure NAME.{gp,svg,png}; returns the "## Kick cycle" Markdown, "" when not shown.
std::string kick_cycle_section(const std::string& dir, const analysis::Summary& s,
                               const std::string& name = "fig_kick_cycle");

}  // namespace roughgas::reports
