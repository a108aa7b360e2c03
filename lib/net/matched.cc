#include "net/matched.h"

namespace rmx::net {

std::vector<std::string> MatchedRobots(dds_entity_t entity, bool entity_is_writer) {
  // Cyclone returns the number matched, which may exceed the array: grow it and ask again.
  std::vector<dds_instance_handle_t> handles(64);
  dds_return_t n;
  for (;;) {
    n = entity_is_writer ? dds_get_matched_subscriptions(entity, handles.data(), handles.size())
                         : dds_get_matched_publications(entity, handles.data(), handles.size());
    if (n <= dds_return_t(handles.size())) break;
    handles.resize(size_t(n));
  }
  std::vector<std::string> out;
  for (int i = 0; i < n; i++) {
    dds_builtintopic_endpoint_t* ep = entity_is_writer ? dds_get_matched_subscription_data(entity, handles[i])
                                                       : dds_get_matched_publication_data(entity, handles[i]);
    if (!ep) continue;  // unmatched since
    void* data = nullptr;
    size_t size = 0;
    if (ep->qos && dds_qget_userdata(ep->qos, &data, &size) && data) {
      out.emplace_back(static_cast<const char*>(data), size);
      dds_free(data);
    } else {
      out.emplace_back("*");
    }
    dds_builtintopic_free_endpoint(ep);
  }
  return out;
}

bool HasRobot(const std::vector<std::string>& tags, const std::string& robot) {
  for (const auto& s : tags)
    if (robot.empty() ? s != "*" : s == robot) return true;
  return false;
}

}  // namespace rmx::net
