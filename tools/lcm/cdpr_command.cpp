// cdpr-command: sends one command to a running simulation or winch-controller over LCM.
//   cdpr-command move x y z e1 e2 e3 [--law is|std|std-long] [--shaper KIND] [--T s] [--alpha a]
//   cdpr-command stop | quick-stop | reset | shutdown
// The program plans a goal outside its cycle and answers on its EVENTS and PLAN channels (lcm-spy
// shows them; --wait prints the answer here).
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "cdpr/command_t.hpp"
#include "cdpr/event_t.hpp"
#include "cdpr/plan_t.hpp"

namespace {

struct Answer {
  bool heard = false;
  std::string text;
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const cdpr::event_t* e) {
    if (e->code == 100 || e->name == "move started" || e->name == "move refused" || e->name == "command refused") {
      text += e->text + "\n";
      heard = true;
    }
  }
  void on_plan(const lcm::ReceiveBuffer*, const std::string&, const cdpr::plan_t* p) {
    char b[256];
    std::snprintf(b, sizeof b, "plan: %s, %.3f s, frequencies %.3f-%.3f Hz: %s\n", p->law.c_str(), p->duration, p->f_min,
                  p->f_max, p->status_text.c_str());
    text += b;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cdpr-command: a command to cdpr-sim or winch-controller over LCM"};
  std::string url = "udpm://239.255.76.67:7667?ttl=0", prefix = "CDPR_SIM_", law, shaper;
  double T = 0.0, alpha = 0.0, wait = 0.0;
  std::vector<double> goal;
  app.add_option("--lcm-url", url, "LCM URL")->capture_default_str();
  app.add_option("--prefix", prefix, "channel prefix (CDPR_SIM_ for the simulation, CDPR_ for winch-controller)")->capture_default_str();
  app.add_option("--wait", wait, "seconds to wait for the program's answer (EVENTS, PLAN) and print it");
  app.require_subcommand(1);
  CLI::App* move = app.add_subcommand("move", "a goal: plan, check and run a move to it");
  move->add_option("goal", goal, "x y z e1 e2 e3 (its controlled coordinates are the goal)")->expected(6)->required();
  move->add_option("--law", law, "is (default), std, std-long");
  move->add_option("--shaper", shaper, "shaper kind (the program's default when absent)");
  move->add_option("--T", T, "trapezoid duration (s; the program's default when absent)");
  move->add_option("--alpha", alpha, "acceleration fraction");
  app.add_subcommand("stop", "stop the move along its path (shaped)");
  app.add_subcommand("quick-stop", "the drives' quick stop (latched as a fault)");
  app.add_subcommand("reset", "reset a fault: re-enable the drives where they stand");
  app.add_subcommand("shutdown", "disable the drives and end the program");
  CLI11_PARSE(app, argc, argv);

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "error: LCM: cannot open %s\n", url.c_str());
    return 2;
  }
  Answer answer;
  lcm.subscribe(prefix + "EVENTS", &Answer::on_event, &answer);
  lcm.subscribe(prefix + "PLAN", &Answer::on_plan, &answer);
  cdpr::command_t c{};
  const std::string name = app.get_subcommands().front()->get_name();
  c.command = name == "move" ? cdpr::command_t::MOVE
              : name == "stop" ? cdpr::command_t::STOP
              : name == "quick-stop" ? cdpr::command_t::QUICK_STOP
              : name == "reset" ? cdpr::command_t::RESET
                                : cdpr::command_t::SHUTDOWN;
  for (size_t k = 0; k < goal.size() && k < 6; ++k) c.goal[k] = goal[k];
  c.law = law;
  c.shaper = shaper;
  c.T = T;
  c.alpha = alpha;
  c.utime = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (lcm.publish(prefix + "COMMAND", &c) != 0) {
    std::fprintf(stderr, "error: could not publish on %sCOMMAND\n", prefix.c_str());
    return 2;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait);
  while (wait > 0.0 && std::chrono::steady_clock::now() < until && !answer.heard) lcm.handleTimeout(50);
  if (wait > 0.0) {
    std::printf("%s", answer.text.empty() ? "no answer\n" : answer.text.c_str());
    return answer.heard ? 0 : 1;
  }
  return 0;
}
