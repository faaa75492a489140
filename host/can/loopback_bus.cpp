#include "cdpr/host/can/can_port.hpp"

#include <algorithm>

namespace cdpr::host {

class LoopbackBus::Endpoint : public CanPort {
 public:
  explicit Endpoint(LoopbackBus& bus) : bus_(bus) { bus_.endpoints_.push_back(this); }
  ~Endpoint() override {
    bus_.endpoints_.erase(std::remove(bus_.endpoints_.begin(), bus_.endpoints_.end(), this), bus_.endpoints_.end());
  }
  bool send(const bus::CanFrame& frame) override {
    for (Endpoint* e : bus_.endpoints_)
      if (e != this && !e->queue_.push(frame)) ++bus_.dropped_;
    ++bus_.frames_;
    return true;
  }
  int receive(bus::FrameBuffer& out) override {
    const int moved = queue_.pop_into(out.frames + out.count, bus::kMaxFramesPerCycle - out.count);
    out.count += moved;
    return moved;
  }
  const char* name() const override { return "loopback"; }

 private:
  LoopbackBus& bus_;
  RingBuffer<bus::CanFrame, kLoopbackQueue> queue_;
};

std::unique_ptr<CanPort> LoopbackBus::attach() {
  return std::make_unique<Endpoint>(*this);
}

}  // namespace cdpr::host
