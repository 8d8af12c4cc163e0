// The drivers' outbox: encodes a message once and sends it to the bus and/or the run's log. A
// robot's own channels go to its robot bus or camera bus where it has them (see RobotBus in
// bus.h). Internal to shoal_sim.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "log_writer.h"
#include "shoal/bus.h"
#include "shoal/convert.h"
#include "shoal/image_t.hpp"
#include "shoal/sim/run.h"

namespace shoal::sim {

class Outbox {
 public:
  Outbox(Bus* bus, LogWriter* rec, RunStats* st) : bus_(bus), rec_(rec), st_(st) {}
  // False when nothing would be sent anywhere (an in-process run without a log).
  bool active() const { return bus_ || rec_; }
  // Camera images stay out of the log when false (they still go to the bus).
  void set_log_images(bool on) { log_images_ = on; }
  // False when a camera image would go nowhere.
  bool wants_images() const { return bus_ || (rec_ && log_images_); }
  bool logs_images() const { return rec_ && log_images_; }
  // Robot `id`'s own buses (nullptr: the main bus). Owned by the caller.
  void set_robot_buses(int id, Bus* robot_bus, Bus* camera_bus) {
    const size_t i = static_cast<size_t>(id);
    if (robot_.size() <= i) robot_.resize(i + 1, nullptr);
    if (camera_.size() <= i) camera_.resize(i + 1, nullptr);
    robot_[i] = robot_bus;
    camera_[i] = camera_bus;
  }
  // To the main bus.
  template <class M>
  void send(const std::string& channel, const M& m, int64_t utime) {
    send_on(bus_, channel, m, utime);
  }
  // To robot `id`'s bus, and to the main bus too when it has a bus of its own.
  template <class M>
  void send_robot(int id, const std::string& channel, const M& m, int64_t utime) {
    Bus* rb = at(robot_, id);
    send_on(rb ? rb : bus_, channel, m, utime);
    if (rb && bus_) bus_->publish_raw(channel, buf_.data(), static_cast<int>(buf_.size()));
  }
  // To robot `id`'s camera bus only.
  template <class M>
  void send_camera(int id, const std::string& channel, const M& m, int64_t utime) {
    Bus* cb = at(camera_, id);
    send_on(cb ? cb : bus_, channel, m, utime);
  }
  // A camera image, `header` (its data empty) and the pixels apart: like send_camera, logged only
  // when images are (set_log_images). Encoded straight from the pixels.
  void send_image(int id, const std::string& channel, const image_t& header,
                  const uint8_t* pixels, int64_t utime) {
    Bus* cb = at(camera_, id);
    send_encoded(cb ? cb : bus_, channel, utime, log_images_,
                 [&] { return encode_image_into(header, pixels, &buf_); });
  }
  // To robot `id`'s camera bus, where it has one of its own; not logged (the main bus's copy
  // is) and not counted.
  template <class M>
  void send_camera_copy(int id, const std::string& channel, const M& m) {
    Bus* cb = at(camera_, id);
    if (!cb) return;
    cb->publish_raw(channel, copy_buf_.data(), encode(m, &copy_buf_));
  }
  // Robot `id`'s camera bus, nullptr when it has none of its own (it uses the main bus).
  Bus* camera_bus(int id) const { return at(camera_, id); }
  // Encodes m into `buf` and publishes it on `bus` (one robot's camera bus, from a render
  // thread: nothing else of the outbox is touched). Neither logged nor counted: the driver's
  // thread does both, in order, with log_sent_image.
  template <class M>
  static void publish_from_thread(Bus* bus, const std::string& channel, const M& m,
                                  std::vector<uint8_t>* buf) {
    bus->publish_raw(channel, buf->data(), encode(m, buf));
  }
  // The same for an image, `header` (its data empty) and the pixels apart.
  static void publish_image_from_thread(Bus* bus, const std::string& channel,
                                        const image_t& header, const uint8_t* pixels,
                                        std::vector<uint8_t>* buf) {
    bus->publish_raw(channel, buf->data(), encode_image_into(header, pixels, buf));
  }
  // An image that went out from a render thread (publish_image_from_thread, or its frames in
  // shared memory): logged where images are, encoded straight into the log's queue, and counted.
  void log_sent_image(const std::string& channel, const image_t& header, const uint8_t* pixels,
                      int64_t utime) {
    if (logs_images()) {
      last_channel_ = channel;
      rec_->write_with(channel, encoded_image_size(header), utime,
                       [&](uint8_t* out) { encode_image(header, pixels, out); });
    }
    ++st_->sent;
  }
  // Publishes the last message sent once more on robot `id`'s camera bus and, with
  // `robot_bus_too`, its robot bus, where it has them (not logged again).
  void repeat_on_robot_buses(int id, bool robot_bus_too) {
    for (Bus* b : {robot_bus_too ? at(robot_, id) : nullptr, at(camera_, id)}) {
      if (b) b->publish_raw(last_channel_, buf_.data(), static_cast<int>(buf_.size()));
    }
  }

 private:
  // m's encoding into *buf, which it fills; returns its size.
  template <class M>
  static int encode(const M& m, std::vector<uint8_t>* buf) {
    const int size = m.getEncodedSize();
    buf->resize(static_cast<size_t>(size));
    m.encode(buf->data(), 0, size);
    return size;
  }
  static int encode_image_into(const image_t& header, const uint8_t* pixels,
                               std::vector<uint8_t>* buf) {
    buf->resize(static_cast<size_t>(encoded_image_size(header)));
    return encode_image(header, pixels, buf->data());
  }
  static Bus* at(const std::vector<Bus*>& v, int id) {
    return static_cast<size_t>(id) < v.size() ? v[static_cast<size_t>(id)] : nullptr;
  }
  template <class M>
  void send_on(Bus* bus, const std::string& channel, const M& m, int64_t utime,
               bool to_log = true) {
    send_encoded(bus, channel, utime, to_log, [&] { return encode(m, &buf_); });
  }
  // `encode_into_buf` fills buf_ and returns the size, only when the message goes somewhere.
  template <class Encode>
  void send_encoded(Bus* bus, const std::string& channel, int64_t utime, bool to_log,
                    const Encode& encode_into_buf) {
    if (!bus && !(rec_ && to_log)) return;
    const int size = encode_into_buf();
    last_channel_ = channel;
    if (bus) bus->publish_raw(channel, buf_.data(), size);
    if (rec_ && to_log) rec_->write(channel, buf_.data(), size, utime);
    ++st_->sent;
  }

  Bus* bus_;
  LogWriter* rec_;
  RunStats* st_;
  std::vector<Bus*> robot_, camera_;
  std::vector<uint8_t> buf_, copy_buf_;
  std::string last_channel_;
  bool log_images_ = true;
};

}  // namespace shoal::sim
