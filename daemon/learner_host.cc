#include "learner_host.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>

#include "kind_method.h"

namespace rmx::daemon {
namespace {

std::string TrainedRowsKey(const std::string& learner) { return "trained_rows/" + learner; }

}  // namespace

const transfer::MappingMethod* LearnerHost::MethodOf(const std::string& kind) const { return MethodOfKind(*registry_, kind); }

LearnerHost::LearnerHost(std::string robot_id, LearnerTables tables, const learn::Registry* registry, Stats* stats)
    : robot_id_(std::move(robot_id)),
      models_(tables.models),
      datasets_(tables.datasets),
      meta_(tables.meta),
      registry_(registry),
      stats_(stats) {}

Status LearnerHost::Add(const core::LearnerConfig& config, const std::vector<std::string>& domain_inputs) {
  std::vector<std::string> inputs = domain_inputs;
  for (const auto& up : config.inputs_from) {
    auto it = learners_.find(up);
    if (it == learners_.end()) return Status::InvalidArgument("inputs_from: learner '" + up + "' is not defined");
    for (const auto& d : it->second.inputs)
      if (std::find(inputs.begin(), inputs.end(), d) == inputs.end()) inputs.push_back(d);
  }
  // A learner fed by others' scores learns its feature space (their labels) from its first batch.
  learn::LearnerContext ctx{robot_id_, config.name, config.domain,
                            config.inputs_from.empty() ? inputs : std::vector<std::string>{}, config.seed};
  auto learner = registry_->Create(config.kind, ctx, config.options);
  if (!learner.ok()) return learner.status();
  learners_[config.name] = Hosted{config, inputs, std::move(learner).value()};
  return Status::Ok();
}

void LearnerHost::RestoreAll() {
  for (auto& [name, h] : learners_) {
    auto latest = models_->LatestModel(robot_id_, name);
    if (!latest.ok()) {
      if (latest.status().code() != Code::kNotFound) {  // stored, but unreadable (e.g. its file lost)
        stats_->Inc("restore_failed");
        spdlog::error("learner {}: latest stored model does not read ({}); starting untrained", name,
                      latest.status().ToString());
      }
      continue;  // kNotFound: never trained
    }
    auto model = core::Open(latest->wire);
    Status s = model.ok() ? h.learner->Restore(*model) : model.status();
    if (!s.ok()) {
      stats_->Inc("restore_failed");
      spdlog::error("learner {}: stored model {} does not restore ({}); starting untrained", name,
                    core::ModelId(robot_id_, name, latest->wire.version), s.ToString());
      continue;
    }
    spdlog::info("learner {}: restored version {}", name, latest->wire.version);
  }
}

std::vector<std::string> LearnerHost::Names() const {
  std::vector<std::string> out;
  for (const auto& [n, _] : learners_) out.push_back(n);
  return out;
}

bool LearnerHost::Has(const std::string& name) const { return learners_.count(name) > 0; }

const core::LearnerConfig* LearnerHost::Config(const std::string& name) const {
  auto it = learners_.find(name);
  return it == learners_.end() ? nullptr : &it->second.config;
}

const std::vector<std::string>* LearnerHost::Inputs(const std::string& name) const {
  auto it = learners_.find(name);
  return it == learners_.end() ? nullptr : &it->second.inputs;
}

Result<long> LearnerHost::Ingest(const std::string& name, const core::Dataset& rows) {
  auto it = learners_.find(name);
  if (it == learners_.end()) return Status::NotFound("no learner named '" + name + "'");
  RMX_ASSIGN_OR_RETURN(core::Dataset ordered, Reorder(name, it->second.inputs, rows));
  RMX_RETURN_IF_ERROR(datasets_->AppendDataset(name, ordered));
  stats_->Inc("instances_ingested", uint64_t(ordered.size()));
  return ordered.size();
}

bool LearnerHost::HasUntrainedData(const std::string& name) const {
  const long rows = datasets_->DatasetSize(name);
  auto trained = meta_->GetMeta(TrainedRowsKey(name));
  return rows > 0 && (!trained || std::stol(*trained) != rows);
}

Result<core::WireModel> LearnerHost::StoreSnapshot(const std::string& name, const core::Provenance* provenance) {
  Hosted& h = learners_.at(name);
  RMX_ASSIGN_OR_RETURN(core::Model m, h.learner->Snapshot());
  m.owner = robot_id_;
  m.learner = name;
  m.version = models_->MaxVersion(robot_id_, name) + 1;
  if (provenance) m.provenance = *provenance;
  // The versions of the learners whose scores it was built over (inputs_from): `rmxctl lineage` shows
  // them beside the merge sources.
  if (!h.config.inputs_from.empty()) {
    std::string inputs;
    for (const auto& up : h.config.inputs_from)
      inputs += (inputs.empty() ? "" : ",") + core::ModelId(robot_id_, up, models_->MaxVersion(robot_id_, up));
    m.provenance.notes["inputs"] = inputs;
  }
  // Decoded back before it is committed (issue 22; the object-svm defect of issue 20): a version its own
  // kind cannot restore would be served, published and restored at the next start as corrupt. Refused,
  // nothing is stored, and the latest stored version stays the latest.
  if (Status back = registry_->Validate(m); !back.ok()) {
    stats_->Inc("versions_refused/undecodable");
    spdlog::error("learner {}: version {} not stored: its kind {} cannot restore it: {}", name, m.version, m.kind,
                  back.ToString());
    return Status::Internal("learner " + name + ": the new version was not stored: its kind " + m.kind +
                            " cannot restore it (" + back.message() + ")");
  }
  core::WireModel wire = core::Seal(m);
  // Stored before it is published: a version that was seen by a peer is always in our store.
  RMX_RETURN_IF_ERROR(models_->PutModel(wire, /*own=*/true, "own"));
  if (keep_versions_ > 0) {
    auto pruned = models_->PruneVersions(robot_id_, name, keep_versions_);
    if (!pruned.ok()) spdlog::warn("learner {}: old versions not pruned: {}", name, pruned.status().ToString());
    else if (*pruned > 0) stats_->Inc("versions_pruned", uint64_t(*pruned));
  }
  return wire;
}

Result<TrainOutcome> LearnerHost::Train(const std::string& name) {
  auto it = learners_.find(name);
  if (it == learners_.end()) return Status::NotFound("no learner named '" + name + "'");
  RMX_ASSIGN_OR_RETURN(core::Dataset raw, datasets_->LoadDataset(name));
  if (raw.empty() && it->second.learner->TrainsOnData())
    return Status::FailedPrecondition("learner " + name + " has no labelled instances (ingest some first)");
  core::Dataset data;
  if (!raw.empty()) {
    RMX_ASSIGN_OR_RETURN(data, LearnerInputs(it->second, raw));
  }
  const auto t0 = std::chrono::steady_clock::now();
  RMX_RETURN_IF_ERROR(it->second.learner->Train(data).Annotate("train " + name));
  TrainOutcome out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.instances = data.size();
  RMX_ASSIGN_OR_RETURN(out.model, StoreSnapshot(name, nullptr));
  RMX_RETURN_IF_ERROR(meta_->PutMeta(TrainedRowsKey(name), std::to_string(data.size())));
  stats_->Inc("trainings");
  return out;
}

Status LearnerHost::Fit(const std::string& name, const core::Dataset& rows) {
  auto it = learners_.find(name);
  if (it == learners_.end()) return Status::NotFound("no learner named '" + name + "'");
  RMX_ASSIGN_OR_RETURN(core::Dataset ordered, Reorder(name, it->second.inputs, rows));
  RMX_ASSIGN_OR_RETURN(core::Dataset data, LearnerInputs(it->second, ordered));
  RMX_RETURN_IF_ERROR(it->second.learner->Train(data).Annotate("train " + name));
  stats_->Inc("trainings");
  return Status::Ok();
}

Result<core::WireModel> LearnerHost::Commit(const std::string& name, const core::Provenance& provenance) {
  if (!learners_.count(name)) return Status::NotFound("no learner named '" + name + "'");
  return StoreSnapshot(name, &provenance);
}

Result<core::WireModel> LearnerHost::Latest(const std::string& name) const {
  RMX_ASSIGN_OR_RETURN(store::StoredModel m, models_->LatestModel(robot_id_, name));
  return m.wire;
}

Result<learn::ClassificationReport> LearnerHost::Evaluate(const std::string& name, const core::Dataset& rows) const {
  auto it = learners_.find(name);
  if (it == learners_.end()) return Status::NotFound("no learner named '" + name + "'");
  if (!it->second.learner->Trained()) return Status::FailedPrecondition("learner " + name + " is not trained yet");
  RMX_ASSIGN_OR_RETURN(core::Dataset ordered, Reorder(name, it->second.inputs, rows));
  RMX_ASSIGN_OR_RETURN(core::Dataset data, LearnerInputs(it->second, ordered));
  std::vector<std::string> predicted(size_t(data.size()));
  for (long i = 0; i < data.size(); i++) {
    core::Observation o{data.context_ids.empty() ? "" : data.context_ids[size_t(i)], data.features, data.x.row(i).transpose()};
    auto p = it->second.learner->Predict(o);
    if (p.ok()) predicted[size_t(i)] = p->label;  // a row it cannot predict (e.g. NaN) counts as wrong
  }
  return learn::Evaluate(data.labels, predicted);
}

Result<std::vector<RowPrediction>> LearnerHost::Predict(const std::string& name, const core::Dataset& rows) const {
  auto it = learners_.find(name);
  if (it == learners_.end()) return Status::NotFound("no learner named '" + name + "'");
  if (!it->second.learner->Trained()) return Status::FailedPrecondition("learner " + name + " is not trained yet");
  RMX_ASSIGN_OR_RETURN(core::Dataset ordered, Reorder(name, it->second.inputs, rows));
  RMX_ASSIGN_OR_RETURN(core::Dataset data, LearnerInputs(it->second, ordered));
  std::vector<RowPrediction> out(size_t(data.size()));
  for (long i = 0; i < data.size(); i++) {
    RowPrediction& r = out[size_t(i)];
    r.context_id = data.context_ids.empty() ? "" : data.context_ids[size_t(i)];
    auto p = it->second.learner->Predict({r.context_id, data.features, data.x.row(i).transpose()});
    if (p.ok()) r.prediction = std::move(p).value();
    else r.status = p.status();
  }
  return out;
}

Result<RegressionOutcome> LearnerHost::EvaluateRegression(const std::string& name, const core::Dataset& rows) const {
  std::vector<double> truth(rows.labels.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < rows.labels.size(); i++) {
    const std::string& l = rows.labels[i];
    if (l.empty()) continue;
    double v = 0;
    auto [end, ec] = std::from_chars(l.data(), l.data() + l.size(), v);
    if (ec != std::errc() || end != l.data() + l.size() || !std::isfinite(v))
      return Status::InvalidArgument("row " + std::to_string(i) + ": label \"" + l + "\" is not a decimal number");
    truth[i] = v;
  }
  RMX_ASSIGN_OR_RETURN(std::vector<RowPrediction> predicted, Predict(name, rows));
  RegressionOutcome out;
  std::vector<double> values(predicted.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < predicted.size(); i++) {
    if (!predicted[i].status.ok()) continue;
    values[i] = predicted[i].prediction.value;
    if (!std::isfinite(truth[i]) || !std::isfinite(values[i])) continue;
    (predicted[i].prediction.answered_by == core::Prediction::Source::kPeer ? out.teacher_answered : out.own_answered)++;
  }
  out.report = learn::EvaluateRegression(truth, values);
  return out;
}

learn::Task LearnerHost::TaskOf(const std::string& name) const {
  auto it = learners_.find(name);
  const learn::KindInfo* info = it == learners_.end() ? nullptr : registry_->Find(it->second.config.kind);
  return info ? info->task : learn::Task::kClassification;
}

std::vector<std::string> LearnerHost::FeatureSpace(const std::string& name) const {
  auto it = learners_.find(name);
  return it == learners_.end() ? std::vector<std::string>{} : it->second.learner->FeatureSpace();
}

std::vector<std::string> LearnerHost::CertaintyProviders() const {
  std::vector<std::string> out;
  for (const auto& [n, h] : learners_) {
    const transfer::MappingMethod* method = MethodOf(h.config.kind);
    if (method && method->Evidence() == transfer::EvidenceKind::kCertainties) out.push_back(n);
  }
  return out;
}

std::vector<MergeOutcome> LearnerHost::Merge(const core::Model& peer, const std::map<std::string, core::Mapping>& mappings) {
  std::vector<MergeOutcome> out;
  for (auto& [name, h] : learners_) {
    if (h.learner->Kind() != peer.kind) continue;
    if (!h.config.merge_from.empty() &&
        std::none_of(h.config.merge_from.begin(), h.config.merge_from.end(), [&](const std::string& f) {
          return f == peer.owner || f == peer.owner + "/" + peer.learner;
        }))
      continue;
    if (Status s = EnsureInputs(name); !s.ok()) {
      out.push_back({name, false, "not merged yet: " + s.message(), {}});
      continue;
    }
    // A model that already rests on our current version would only echo it back (and the two robots
    // would merge each other's merges forever).
    const uint64_t mine = models_->MaxVersion(robot_id_, name);
    bool echo = false;
    for (const auto& s : peer.provenance.sources) echo |= s.owner == robot_id_ && s.learner == name && s.version == mine;
    if (echo) {
      stats_->Inc("merges_skipped_echo");
      out.push_back({name, false, "not merged: it rests on our current version " + std::to_string(mine), {}});
      continue;
    }
    core::Mapping mapping = core::Mapping::Identity();
    if (h.config.mapping == core::NameMapping::kByName) {
      const auto own = h.learner->FeatureSpace();
      mapping.peer = peer.owner;
      mapping.kind = peer.kind;
      for (const auto& f : peer.feature_space)
        if (std::find(own.begin(), own.end(), f) != own.end()) mapping.pairs[f] = f;
    } else if (auto mit = mappings.find(peer.kind); mit != mappings.end()) {
      mapping = mit->second;
    } else if (const auto* method = MethodOf(peer.kind); method && method->MergesOnlyWhenAgreed()) {
      // The correspondence (e.g. of variables and actions) is agreed, never assumed.
      out.push_back({name, false, "not merged yet: no agreed mapping with " + peer.owner + " (rmxctl negotiate " +
                                      peer.owner + " --kind " + peer.kind + ")", {}});
      continue;
    }
    auto report = h.learner->Merge(peer, mapping);
    if (!report.ok()) {
      if (report.status().code() != Code::kUnsupported) {
        stats_->Inc("merges_refused");
        spdlog::warn("learner {}: merge of {} refused: {}", name, core::ModelId(peer.owner, peer.learner, peer.version),
                     report.status().ToString());
        const std::string& why = report.status().message();
        out.push_back({name, false, why.rfind("refused", 0) == 0 ? why : "refused: " + why, {}});
      }
      continue;
    }
    MergeOutcome mo{name, report->changed, report->summary, {}};
    if (report->changed) {
      auto stored = StoreSnapshot(name, &report->provenance);
      if (!stored.ok()) {
        spdlog::error("learner {}: merged model not stored: {}", name, stored.status().ToString());
        continue;
      }
      mo.model = std::move(stored).value();
      stats_->Inc("merges");
    }
    out.push_back(std::move(mo));
  }
  return out;
}

std::vector<std::pair<std::string, learn::LearnerStats>> LearnerHost::AllStats() const {
  std::vector<std::pair<std::string, learn::LearnerStats>> out;
  for (const auto& [n, h] : learners_) out.emplace_back(n, h.learner->Stats());
  return out;
}

}  // namespace rmx::daemon
