// 05: an LCM subscriber that prints the controller's setpoints (PREFIX + SETPOINT, cdpr::setpoint_t) as
// winch-controller (prefix CDPR_) or cdpr-sim (CDPR_SIM_) publish them; the channels lcm-spy shows.
//   example_05_lcm_telemetry [SECONDS] [PREFIX] [LCM_URL]
#include <cstdio>
#include <cstdlib>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "cdpr/setpoint_t.hpp"

class Printer {
 public:
  int count = 0;
  void on_setpoint(const lcm::ReceiveBuffer*, const std::string& channel, const cdpr::setpoint_t* m) {
    if (count++ % 50 == 0) {
      std::printf("%s t %.3f s phase %d lengths", channel.c_str(), m->utime * 1e-6, m->phase);
      for (int i = 0; i < m->n && i < 5; ++i) std::printf(" %.4f", m->lengths[i]);
      std::printf("\n");
    }
  }
};

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const std::string prefix = argc > 2 ? argv[2] : "CDPR_";
  lcm::LCM lcm(argc > 3 ? argv[3] : "udpm://239.255.76.67:7667?ttl=0");
  if (!lcm.good()) {
    std::fprintf(stderr, "LCM is not available (no multicast route? see the README)\n");
    return 1;
  }
  Printer p;
  lcm.subscribe(prefix + "SETPOINT", &Printer::on_setpoint, &p);
  const int slices = static_cast<int>(seconds * 10);
  for (int k = 0; k < slices; ++k) lcm.handleTimeout(100);
  std::printf("%d setpoint messages in %.1f s\n", p.count, seconds);
  return 0;
}
