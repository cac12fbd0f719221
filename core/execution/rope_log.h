#pragma once
// The flown rope's outputs: its rope monitor columns (appended to sim.csv, and the C ABI's rope
// log) and rope.csv, the rope's nodes at every logged sample.

#include "core/execution/rope_monitor.h"
#include "core/execution/sim.h"

#include <array>
#include <ostream>
#include <string>
#include <vector>

namespace tetherplan {

/// Columns of RopeLogValues.
constexpr int kRopeLogColumns = 5;

/// "rope_clearance_m,rope_deviation_m,rope_outside_body_m,tension1_n,tension2_n".
const char* RopeLogHeader();

/// The values of `sample` in RopeLogHeader's order (m, m, m, N, N).
std::array<double, kRopeLogColumns> RopeLogValues(const RopeSample& sample);

/// The nodes of each logged row (the count of the first row; 0 without rows or when the rope
/// was not monitored).
int RopeNodeCount(const std::vector<SimRow>& rows);

/// rope.csv's header for `nodes` nodes: t,x0,y0,z0,…,x{N-1},y{N-1},z{N-1}.
std::string RopeCsvHeader(int nodes);

/// Writes rope.csv: RopeCsvHeader, then per row t and every node (world, m; node 0 at UAV1).
/// @throws std::invalid_argument when the rope was not monitored (rows without nodes).
void WriteRopeCsv(const SimResult& result, std::ostream& out);

}  // namespace tetherplan
