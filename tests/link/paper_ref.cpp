// The paper's Section 5.3 trajectory as a reference file (the format pc_bridge's `exo stream`
// reads, docs in pc_bridge/reffile.py), one knot per control tick, tau_ff = 0. For the link's
// end-to-end tests; build/host/refgen (RNEA issue) writes the same with the feed-forward.
//   link_paper_ref --rate HZ --out FILE [--duration S]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "params.hpp"
#include "trajectory.hpp"

int main(int argc, char** argv) {
  double rate = 200.0, duration = exo::traj::Trajectory::kPaperDurationS;
  const char* out = nullptr;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--rate")) rate = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--out")) out = argv[i + 1];
    else if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
  }
  if (!out || rate <= 0 || duration <= 0) {
    std::fprintf(stderr, "usage: link_paper_ref --rate HZ --out FILE [--duration S]\n");
    return 2;
  }
  try {
    const auto params = exo::Params::load_default();
    const auto tr = exo::traj::Trajectory::paper(params, duration);
    std::FILE* f = std::fopen(out, "w");
    if (!f) {
      std::perror(out);
      return 1;
    }
    std::fprintf(f, "t_s,q1_rad,q2_rad,q3_rad,qd1_rad_s,qd2_rad_s,qd3_rad_s,qdd1_rad_s2,qdd2_rad_s2,qdd3_rad_s2,"
                    "tau1_nm,tau2_nm,tau3_nm\n");
    const long n = long(duration * rate + 0.5);
    for (long i = 0; i <= n; ++i) {
      const auto k = tr.at(double(i) / rate);
      std::fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,0,0,0\n", k.t_s, k.q[0], k.q[1], k.q[2],
                   k.qd[0], k.qd[1], k.qd[2], k.qdd[0], k.qdd[1], k.qdd[2]);
    }
    std::fclose(f);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "link_paper_ref: %s\n", e.what());
    return 1;
  }
  return 0;
}
