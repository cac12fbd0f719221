#include "core/execution/rope_log.h"

#include <stdexcept>

namespace tetherplan {

const char* RopeLogHeader() {
  return "rope_clearance_m,rope_deviation_m,rope_outside_body_m,tension1_n,tension2_n";
}

std::array<double, kRopeLogColumns> RopeLogValues(const RopeSample& sample) {
  return {sample.clearance_m, sample.deviation_m, sample.outside_body_m, sample.tension_n[0],
          sample.tension_n[1]};
}

int RopeNodeCount(const std::vector<SimRow>& rows) {
  return rows.empty() ? 0 : static_cast<int>(rows.front().rope_nodes_world.size());
}

std::string RopeCsvHeader(int nodes) {
  std::string header = "t";
  for (int k = 0; k < nodes; ++k) {
    const std::string i = std::to_string(k);
    header += ",x" + i + ",y" + i + ",z" + i;
  }
  return header;
}

void WriteRopeCsv(const SimResult& result, std::ostream& out) {
  const int nodes = RopeNodeCount(result.rows);
  if (!result.rows.empty() && nodes == 0) {
    throw std::invalid_argument("rope.csv: the rope was not monitored (SimOptions::monitor_rope)");
  }
  const std::streamsize precision = out.precision();
  const std::ios_base::fmtflags flags = out.flags();
  out.precision(10);
  out.unsetf(std::ios_base::floatfield);
  out << RopeCsvHeader(nodes) << '\n';
  for (const SimRow& r : result.rows) {
    out << r.t_s;
    for (const Eigen::Vector3d& p : r.rope_nodes_world) {
      out << ',' << p.x() << ',' << p.y() << ',' << p.z();
    }
    out << '\n';
  }
  out.precision(precision);
  out.flags(flags);
}

}  // namespace tetherplan
