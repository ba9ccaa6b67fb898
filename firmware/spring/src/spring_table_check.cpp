// SPDX-License-Identifier: Apache-2.0
#include "vsa/spring/spring_table_check.h"

#include <cstddef>

namespace vsa {

namespace {

// Appends to a fixed buffer, truncating; always NUL-terminated.
class MessageWriter {
 public:
  MessageWriter(char* buffer, std::size_t capacity) : buffer_(buffer), capacity_(capacity) {
    buffer_[0] = '\0';
  }
  MessageWriter& operator<<(const char* text) {
    for (; text != nullptr && *text != '\0' && length_ + 1 < capacity_; ++text) {
      buffer_[length_++] = *text;
    }
    buffer_[length_] = '\0';
    return *this;
  }
  MessageWriter& Hex(std::uint64_t value) {
    char digits[19] = "0x";
    for (int i = 0; i < 16; ++i) {
      digits[2 + i] = "0123456789abcdef"[(value >> (60 - 4 * i)) & 0xfU];
    }
    digits[18] = '\0';
    return *this << digits;
  }

 private:
  char* buffer_;
  std::size_t capacity_;
  std::size_t length_ = 0;
};

// The config path of the first SpringParams field that differs, in declaration order.
const char* FirstDifference(const SpringParams& a, const SpringParams& b) {
  if (a.n_leaves != b.n_leaves) return "spring.n_leaves";
  if (a.E_Pa != b.E_Pa) return "spring.youngs_modulus_Pa";
  if (a.b_m != b.b_m) return "spring.width_m";
  if (a.h_m != b.h_m) return "spring.thickness_m";
  if (a.L_m != b.L_m) return "spring.length_m";
  if (a.r_m != b.r_m) return "spring.lever_radius_m";
  if (a.sigma_allow_Pa != b.sigma_allow_Pa) return "spring.sigma_allow_Pa";
  if (a.x_r_min_m != b.x_r_min_m) return "spring.x_r_min_m";
  if (a.x_r_max_m != b.x_r_max_m) return "spring.x_r_max_m";
  if (a.lead_m_per_rev != b.lead_m_per_rev) return "ball_screw.lead_m_per_rev";
  return nullptr;
}

}  // namespace

SpringTableCheck CheckSpringTableMatches(const SpringTableData& table, const ActuatorConfig& config,
                                         const char* remedy) {
  SpringTableCheck out;
  const SpringParams wanted = SpringParamsFromConfig(config);
  out.table_hash = table.params_hash;
  out.config_hash = SpringParamsHash(wanted);
  MessageWriter message(out.message, sizeof out.message);

  const ConfigError usable = CheckSpringTableData(table);
  if (!usable.ok()) {
    out.field = usable.field;
    message << "the firmware's spring table is unusable: " << usable.field << ": "
            << usable.message;
    return out;
  }
  if (out.config_hash == out.table_hash) {
    out.ok = true;
    return out;
  }
  out.field = FirstDifference(wanted, table.params);
  message << "config's spring parameters (hash ";
  message.Hex(out.config_hash) << ") differ from the firmware's table (hash ";
  message.Hex(out.table_hash) << ", generated from " << table.source;
  if (out.field != nullptr) message << "; first difference: " << out.field;
  message << "): " << (remedy != nullptr ? remedy : "rebuild with -DVSA_ACTUATOR_CONFIG=FILE");
  return out;
}

}  // namespace vsa
