// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/identity_source.h"

#include <openssl/evp.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "vsa/app/build_info.h"  // generated into the build tree

namespace vsa::app {

BuildInfo GetBuildInfo() {
  return {build_info::kVersion, build_info::kGitCommit, build_info::kBuildType, build_info::kTarget};
}

bool Sha256Hex(const std::string& bytes, std::string* hex) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1) return false;
  static constexpr char kHex[] = "0123456789abcdef";
  hex->clear();
  for (unsigned int i = 0; i < size; ++i) {
    hex->push_back(kHex[digest[i] >> 4]);
    hex->push_back(kHex[digest[i] & 0xf]);
  }
  return true;
}

bool Sha256FileHex(const std::string& path, std::string* hex, std::string* error) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    *error = path + ": cannot open it to hash it (" + std::strerror(errno) + ")";
    return false;
  }
  std::ostringstream bytes;
  bytes << file.rdbuf();
  if (file.bad()) {
    *error = path + ": read error while hashing it";
    return false;
  }
  if (!Sha256Hex(bytes.str(), hex)) {
    *error = "SHA-256 is not available from libcrypto";
    return false;
  }
  return true;
}

bool MakeIdentityInfo(const IdentitySources& sources, lcm_bridge::IdentityInfo* out, std::string* error) {
  const BuildInfo build = GetBuildInfo();
  out->actuator = sources.actuator;
  out->version = build.version;
  out->git_commit = build.git_commit;
  out->build_type = build.build_type;
  out->target = build.target;
  out->hal = sources.hal;
  out->spring_table_hash = lcm_bridge::HexHash64(sources.table_hash);
  out->spring_table_source = sources.table_source;
  if (!Sha256FileHex(sources.config_path, &out->config_hash, error)) return false;
  out->can_config_hash.clear();
  if (!sources.can_config_path.empty() && !Sha256FileHex(sources.can_config_path, &out->can_config_hash, error)) {
    return false;
  }
  return true;
}

}  // namespace vsa::app
