// rmx's built-in Cyclone configuration (config/cyclonedds/loopback.xml), for tools that hand the same
// configuration to other DDS programs (rmx-bench runs ddsperf with it). Public header: no DDS types.
#pragma once

#include <string>

namespace rmx::net {

// The built-in config with comments and the XML prolog removed, as handed to dds_create_domain.
std::string BuiltinLoopbackConfig();

}  // namespace rmx::net
