// Where a robot-side node's messages go. The node (shoal::vision::VisionNode,
// shoal::controller::ControllerNode) decides what to say and when; a transport decides where it
// goes: the LCM buses (BusTransport, shoal/bus_transport.h), the simulator's in-process driver,
// or a log replay that compares what the node says with what was recorded.
//
// A message passed to a transport is the node's own, valid until the node's next call: a
// transport that keeps it longer copies it.
#pragma once

#include "shoal/fin_cmd_t.hpp"
#include "shoal/hello_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/vision_blobs_t.hpp"

namespace shoal {

class NodeTransport {
 public:
  virtual ~NodeTransport() = default;
  // SHOAL_HELLO: announcements and answers to a sim's hello.
  virtual void send_hello(const hello_t& m) = 0;
  // SHOAL_R<id>_LEADER: for the robot's controller, and the sim's log.
  virtual void send_estimate(const leader_estimate_t& m) = 0;
  // SHOAL_R<id>_BLOBS: the image cycle's blob record, for viewers.
  virtual void send_blobs(const vision_blobs_t& m) = 0;
  // SHOAL_R<id>_FINS.
  virtual void send_fins(const fin_cmd_t& m) = 0;
  // False when nobody would read a blob record (the node then does not make one).
  virtual bool wants_blobs() const { return true; }
};

// A transport that keeps what a node said last until its caller takes it: the simulator's
// in-process driver (which sends it on in the robots' order, from its own thread) and log
// replay (which compares it with the log). No handshake there: hellos are dropped.
class HeldOutputs final : public NodeTransport {
 public:
  explicit HeldOutputs(bool blobs_wanted = true) : blobs_wanted_(blobs_wanted) {}
  void send_hello(const hello_t&) override {}
  void send_estimate(const leader_estimate_t& m) override { estimate = &m; }
  void send_blobs(const vision_blobs_t& m) override { blobs = &m; }
  void send_fins(const fin_cmd_t& m) override {
    fins = m;
    has_fins = true;
  }
  bool wants_blobs() const override { return blobs_wanted_; }
  void clear() {
    estimate = nullptr;
    blobs = nullptr;
    has_fins = false;
  }

  const leader_estimate_t* estimate = nullptr;  // the node's own message (see above)
  const vision_blobs_t* blobs = nullptr;
  fin_cmd_t fins{};
  bool has_fins = false;

 private:
  bool blobs_wanted_;
};

}  // namespace shoal
