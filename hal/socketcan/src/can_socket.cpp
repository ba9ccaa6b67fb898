// SPDX-License-Identifier: Apache-2.0
#include "vsa/hal/socketcan/can_socket.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <string>

namespace vsa {

static_assert(kCanRtrFlag == CAN_RTR_FLAG && kCanEffFlag == CAN_EFF_FLAG && kCanErrFlag == CAN_ERR_FLAG,
              "CanFrame::id uses the Linux can_id layout");

CanErrorReport ClassifyErrorFrame(const CanFrame& frame) {
  CanErrorReport r;
  const std::uint32_t cls = frame.id & CAN_ERR_MASK;
  r.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  r.restarted = (cls & CAN_ERR_RESTARTED) != 0;
  r.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  r.no_ack = (cls & CAN_ERR_ACK) != 0;
  r.controller = (cls & CAN_ERR_CRTL) != 0;
  r.protocol = (cls & (CAN_ERR_PROT | CAN_ERR_BUSERROR)) != 0;
  return r;
}

CanSocket::~CanSocket() { Close(); }

void CanSocket::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool CanSocket::Open(const std::string& iface, const std::uint8_t* node_ids, int node_count, std::string* error) {
  Close();
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    *error = "CAN interface name '" + iface + "' must be 1.." + std::to_string(IFNAMSIZ - 1) + " characters";
    return false;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    *error = std::string("cannot open a SocketCAN socket: ") + std::strerror(e) +
             (e == EAFNOSUPPORT ? " (this kernel has no CAN support: run under host_tools/vm/vcan-run)" : "");
    return false;
  }
  const unsigned index = if_nametoindex(iface.c_str());
  if (index == 0) {
    *error = "no CAN interface '" + iface + "' (create it: ip link add dev " + iface +
             " type vcan; ip link set " + iface + " up)";
    ::close(fd);
    return false;
  }
  // One filter per node: that node's 11-bit identifiers (any command), standard frames only.
  can_filter filters[8];
  if (node_count < 0 || node_count > 8) {
    *error = "a CanSocket filters 0..8 nodes, got " + std::to_string(node_count);
    ::close(fd);
    return false;
  }
  for (int i = 0; i < node_count; ++i) {
    filters[i].can_id = static_cast<canid_t>(node_ids[i]) << 5;
    filters[i].can_mask = 0x7E0u | CAN_EFF_FLAG;
  }
  const auto filters_size = static_cast<socklen_t>(sizeof(can_filter) * static_cast<std::size_t>(node_count));
  if (node_count > 0 && setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters, filters_size) != 0) {
    *error = std::string("cannot set CAN_RAW_FILTER: ") + std::strerror(errno);
    ::close(fd);
    return false;
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
    *error = std::string("cannot set CAN_RAW_ERR_FILTER: ") + std::strerror(errno);
    ::close(fd);
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    *error = "cannot bind to CAN interface '" + iface + "': " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

CanSocket::SendResult CanSocket::Send(const CanFrame& frame) {
  can_frame f{};
  f.can_id = frame.id;
  f.can_dlc = frame.len > kCanMaxLen ? kCanMaxLen : frame.len;
  std::memcpy(f.data, frame.data, sizeof f.data);
  const ssize_t n = ::send(fd_, &f, sizeof f, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof f)) {
    ++stats_.tx_frames;
    return SendResult::kSent;
  }
  last_errno_ = n < 0 ? errno : EIO;
  if (last_errno_ == ENOBUFS || last_errno_ == EAGAIN) {
    ++stats_.tx_overruns;
    return SendResult::kOverrun;
  }
  ++stats_.tx_errors;
  return SendResult::kError;
}

CanSocket::ReceiveResult CanSocket::Receive(CanFrame* frame) {
  can_frame f{};
  const ssize_t n = ::recv(fd_, &f, sizeof f, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) return ReceiveResult::kNone;
    last_errno_ = errno;
    ++stats_.rx_errors;
    return ReceiveResult::kError;
  }
  if (n != static_cast<ssize_t>(sizeof f)) {
    last_errno_ = EIO;
    ++stats_.rx_errors;
    return ReceiveResult::kError;
  }
  frame->id = f.can_id;
  frame->len = f.can_dlc > kCanMaxLen ? kCanMaxLen : f.can_dlc;
  std::memcpy(frame->data, f.data, sizeof frame->data);
  if ((f.can_id & CAN_ERR_FLAG) != 0) {
    ++stats_.error_frames;
    return ReceiveResult::kErrorFrame;
  }
  ++stats_.rx_frames;
  return ReceiveResult::kFrame;
}

bool CanSocket::WaitReadable(std::int64_t timeout_ns) {
  if (timeout_ns < 0) timeout_ns = 0;
  pollfd p{fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000), static_cast<long>(timeout_ns % 1000000000)};
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  return r > 0 && (p.revents & POLLIN) != 0;
}

}  // namespace vsa
