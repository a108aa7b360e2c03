// Which robots' endpoints are matched with one of ours. A Bus tags every reader it makes, and its reply
// writer, with its robot id (the endpoint's user data, qos.h's Tagged); untagged endpoints (rmxctl's)
// show as "*". Only lib/net includes this.
#pragma once

#include <dds/dds.h>

#include <string>
#include <vector>

namespace rmx::net {

// The tags of the readers matched with writer `entity` (entity_is_writer) or of the writers matched
// with reader `entity`, however many (an error reads as none).
std::vector<std::string> MatchedRobots(dds_entity_t entity, bool entity_is_writer);

// Whether `tags` holds `robot`; an empty `robot` asks for any tagged endpoint.
bool HasRobot(const std::vector<std::string>& tags, const std::string& robot);

}  // namespace rmx::net
