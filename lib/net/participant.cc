#include "net/participant.h"

#include <cstdlib>
#include <map>
#include <mutex>
#include <regex>

#include "net/loopback_xml.h"

namespace rmx::net {
namespace {

std::string ConfigArgument(const std::string& c) {
  if (c.rfind("<", 0) == 0 || c.rfind("file://", 0) == 0) return c;
  if (!c.empty() && c[0] == '/') return "file://" + c;
  char* cwd = realpath(".", nullptr);
  std::string abs = std::string(cwd ? cwd : ".") + "/" + c;
  std::free(cwd);
  return "file://" + abs;
}

// The domains this process configured, by id, with the config they were made with. Process-wide
// because Cyclone's domains are.
struct DomainShare {
  std::weak_ptr<Entity> entity;
  std::string config;
};
std::mutex g_domains_mu;
std::map<int, DomainShare> g_domains;

Result<std::shared_ptr<Entity>> ShareDomain(int id, const std::string& config, const std::string& source) {
  std::lock_guard<std::mutex> lock(g_domains_mu);
  DomainShare& share = g_domains[id];
  if (auto existing = share.entity.lock()) {
    if (share.config != config)
      return Status::InvalidArgument("DDS domain " + std::to_string(id) + " is already open in this process with another config");
    return existing;
  }
  dds_entity_t d = dds_create_domain(dds_domainid_t(id), config.c_str());
  if (d < 0) return DdsStatus(d, "DDS domain " + std::to_string(id) + " with config " + source);
  auto entity = std::make_shared<Entity>(d);
  share = {entity, config};
  return entity;
}

}  // namespace

std::string BuiltinLoopbackConfig() {
  std::string xml = kLoopbackXml;
  xml = std::regex_replace(xml, std::regex("<\\?xml[^>]*\\?>"), "");
  xml = std::regex_replace(xml, std::regex("<!--[\\s\\S]*?-->"), "");
  return xml;
}

Result<Participant> Participant::Open(const DdsSetup& setup) {
  Participant p;
  std::string config;
  if (!setup.dds_config.empty()) {
    config = ConfigArgument(setup.dds_config);
    p.source_ = config.rfind("<", 0) == 0 ? "inline XML" : config;
  } else if (const char* env = std::getenv("CYCLONEDDS_URI"); env && *env) {
    p.source_ = std::string("CYCLONEDDS_URI=") + env;  // Cyclone reads it itself
  } else {
    config = BuiltinLoopbackConfig();
    p.source_ = "built-in loopback";
  }
  if (!setup.extra_xml.empty()) {
    if (config.empty()) config = std::getenv("CYCLONEDDS_URI");  // as Cyclone would read it
    config += "," + setup.extra_xml;
    p.source_ += " + security";
  }
  if (!config.empty()) {
    RMX_ASSIGN_OR_RETURN(p.domain_, ShareDomain(setup.domain, config, p.source_));
  }
  dds_qos_t* q = dds_create_qos();
  dds_qset_userdata(q, setup.name.data(), setup.name.size());
  dds_entity_t pp = dds_create_participant(dds_domainid_t(setup.domain), q, nullptr);
  dds_delete_qos(q);
  if (pp < 0) return DdsStatus(pp, "DDS participant on domain " + std::to_string(setup.domain) + " (config: " + p.source_ + ")");
  p.participant_ = Entity(pp);
  return p;
}

}  // namespace rmx::net
