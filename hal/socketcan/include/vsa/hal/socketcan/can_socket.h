// SPDX-License-Identifier: Apache-2.0
#pragma once

// Linux glue: a CAN_RAW socket bound to one interface. Non-blocking; error frames enabled.

#include <cstdint>
#include <string>

#include "vsa/can/can_frame.h"

namespace vsa {

/// What a received error frame says (CAN_ERR_* classes, linux/can/error.h).
struct CanErrorReport {
  bool bus_off = false;     ///< CAN_ERR_BUSOFF: the controller left the bus
  bool restarted = false;   ///< CAN_ERR_RESTARTED: it is back after a bus-off
  bool tx_timeout = false;  ///< CAN_ERR_TX_TIMEOUT
  bool no_ack = false;      ///< CAN_ERR_ACK: nobody acknowledged (no node on the bus)
  bool controller = false;  ///< CAN_ERR_CRTL: error-passive / warning / overflow
  bool protocol = false;    ///< CAN_ERR_PROT / CAN_ERR_BUSERROR: bit, stuff, form errors
};
/// Classifies an error frame (frame.id carries kCanErrFlag and the CAN_ERR_* class bits).
CanErrorReport ClassifyErrorFrame(const CanFrame& frame);

/// Cumulative traffic counters of one socket.
struct CanSocketStats {
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_overruns = 0;  ///< ENOBUFS / EAGAIN: the interface queue was full
  std::uint64_t tx_errors = 0;    ///< other send failures (interface down, ...)
  std::uint64_t rx_frames = 0;    ///< data and RTR frames received
  std::uint64_t rx_errors = 0;    ///< receive failures
  std::uint64_t error_frames = 0; ///< error frames received
};

/// A CAN_RAW socket on one interface, receiving only the identifiers of the given CAN Simple
/// nodes (any command id, standard frames only) plus error frames.
class CanSocket {
 public:
  CanSocket() = default;
  ~CanSocket();
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;

  enum class SendResult : std::uint8_t { kSent, kOverrun, kError };
  enum class ReceiveResult : std::uint8_t { kFrame, kErrorFrame, kNone, kError };

  /// Opens and binds. `node_ids` empty: receive every standard frame. False with `error` set
  /// (naming the interface and what to do) when it cannot.
  bool Open(const std::string& iface, const std::uint8_t* node_ids, int node_count, std::string* error);
  void Close();
  bool is_open() const { return fd_ >= 0; }

  /// Sends without blocking. kOverrun when the queue is full (counted), kError otherwise.
  SendResult Send(const CanFrame& frame);
  /// Takes one received frame if there is one, without blocking.
  ReceiveResult Receive(CanFrame* frame);
  /// Waits until a frame can be read or `timeout_ns` passed; true when readable.
  bool WaitReadable(std::int64_t timeout_ns);

  int fd() const { return fd_; }
  const CanSocketStats& stats() const { return stats_; }
  /// errno of the latest failed send or receive (0 if none).
  int last_errno() const { return last_errno_; }

 private:
  int fd_ = -1;
  CanSocketStats stats_;
  int last_errno_ = 0;
};


}  // namespace vsa
