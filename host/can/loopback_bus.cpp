#include "can/can_port.hpp"

namespace cdpr::host {

class LoopbackBus::Endpoint : public CanPort {
 public:
  explicit Endpoint(LoopbackBus& bus) : bus_(bus) { bus_.queues_.push_back(&queue_); }
  ~Endpoint() override {
    for (auto it = bus_.queues_.begin(); it != bus_.queues_.end(); ++it)
      if (*it == &queue_) {
        bus_.queues_.erase(it);
        break;
      }
  }
  bool send(const bus::CanFrame& frame) override {
    for (auto* q : bus_.queues_)
      if (q != &queue_) q->push_back(frame);
    ++bus_.frames_;
    return true;
  }
  int receive(std::vector<bus::CanFrame>& out) override {
    const int n = static_cast<int>(queue_.size());
    out.insert(out.end(), queue_.begin(), queue_.end());
    queue_.clear();
    return n;
  }
  std::string name() const override { return "loopback"; }

 private:
  LoopbackBus& bus_;
  std::deque<bus::CanFrame> queue_;
};

std::unique_ptr<CanPort> LoopbackBus::attach() { return std::make_unique<Endpoint>(*this); }

}  // namespace cdpr::host
