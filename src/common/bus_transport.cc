#include "shoal/bus_transport.h"

namespace shoal {

BusTransport::BusTransport(int robot_id, const std::string& main_url,
                           const std::string& listen_url, const std::string& robot_url)
    : main_(main_url),
      leader_channel_(channels::leader(robot_id)),
      blobs_channel_(channels::blobs(robot_id)),
      fins_channel_(channels::fins(robot_id)) {
  // LCM opens no receive socket before a subscription: `main_` and `robot_` only publish unless
  // the inputs arrive on the main bus.
  if (listen_url != main_.url()) own_in_ = std::make_unique<Bus>(listen_url);
  if (!robot_url.empty() && robot_url != main_.url()) robot_ = std::make_unique<Bus>(robot_url);
}

}  // namespace shoal
