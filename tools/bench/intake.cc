// Receiver intake, stage by stage and in one process (no DDS): what rmxd B does with a model once the
// sample is taken — SHA-256 over the envelope, Open (checksum + meta), the payload's CBOR decode, the
// kind's validation (decode + checks + Cholesky of every covariance), and the store commit (one model;
// and a batch of received ones in one transaction, as rmxd's intake stores what queued up). Each stage
// as MB/s of the envelope, over repeats, for the transfer sizes. Shows which stage bounds the transfer.
// Then what one received model costs (Open, validation, its share of a batch commit): the most one
// intake thread can take, before DDS has delivered anything; and what a repeat of a held version costs.
#include <algorithm>
#include <chrono>
#include <filesystem>

#include "bench/bench.h"
#include "common/synthetic_model.h"
#include "core/cbor.h"
#include "core/model.h"
#include "learn/registry.h"
#include "store/store.h"

namespace rmx::bench {
namespace {

template <typename F>
Result<double> TimeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  RMX_RETURN_IF_ERROR(f());
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Size {
  const char* name;
  size_t bytes;
};

// The transfer sizes, the first two in smoke mode, or those --sizes names.
std::vector<Size> IntakeSizes(const BenchOptions& o) {
  std::vector<Size> sizes = {{"64KB", 64 << 10}, {"1MB", 1 << 20}, {"16MB", 16 << 20}, {"64MB", 64 << 20}};
  if (o.smoke) sizes.resize(2);
  if (!o.sizes.empty())
    sizes.erase(std::remove_if(sizes.begin(), sizes.end(),
                               [&](const Size& s) { return std::find(o.sizes.begin(), o.sizes.end(), s.name) == o.sizes.end(); }),
                sizes.end());
  return sizes;
}

// One size's figures, one value per repeat: MB/s per stage, then the cost of a repeat in us.
struct IntakeFigures {
  std::vector<double> sha, open, cbor, validate, put, batch, ceiling, repeat, repeat_before;
};

// One repeat at one size (`bytes` of payload, `mb` MB of envelope): `model` is stored as new versions
// taken from `version`.
Status MeasureIntake(core::Model& model, uint64_t& version, size_t bytes, double mb, const learn::Registry& registry,
                     store::Store& store, IntakeFigures* f) {
  model.version = version++;
  const core::WireModel wire = core::Seal(model);
  RMX_ASSIGN_OR_RETURN(double t_sha, TimeMs([&] { return core::ComputeChecksum(wire).empty() ? Status::Internal("no checksum") : Status::Ok(); }));
  core::Model opened;
  RMX_ASSIGN_OR_RETURN(double t_open, TimeMs([&]() -> Status {
    RMX_ASSIGN_OR_RETURN(opened, core::Open(wire));
    return Status::Ok();
  }));
  RMX_ASSIGN_OR_RETURN(double t_cbor, TimeMs([&] { return core::FromCbor(wire.payload).status(); }));
  RMX_ASSIGN_OR_RETURN(double t_val, TimeMs([&] { return registry.Validate(opened); }));
  RMX_ASSIGN_OR_RETURN(double t_put, TimeMs([&] { return store.PutModel(wire, false, "received"); }));
  f->sha.push_back(mb / t_sha * 1e3);
  f->open.push_back(mb / t_open * 1e3);
  f->cbor.push_back(mb / t_cbor * 1e3);
  f->validate.push_back(mb / t_val * 1e3);
  f->put.push_back(mb / t_put * 1e3);
  // What rmxd's intake does with models that queued up: several received models (here up to 8 and
  // 32 MiB; rmxd takes up to 64 and 32 MiB), one transaction, not hashed again (PutReceivedModels);
  // MB/s of all of them.
  const int kBatch = int(std::clamp<size_t>((size_t(32) << 20) / bytes, 1, 8));
  std::vector<core::WireModel> wires;
  std::vector<const core::WireModel*> ptrs;
  for (int i = 0; i < kBatch; i++) {
    model.version = version++;
    wires.push_back(core::Seal(model));
  }
  for (const auto& w : wires) ptrs.push_back(&w);
  std::vector<Status> results;
  RMX_ASSIGN_OR_RETURN(double t_batch, TimeMs([&] { return store.PutReceivedModels(ptrs, &results); }));
  for (const auto& res : results) RMX_RETURN_IF_ERROR(res);
  f->batch.push_back(mb * kBatch / t_batch * 1e3);
  f->ceiling.push_back(mb / (t_open + t_val + t_batch / kBatch) * 1e3);
  // A repeat of the version just stored (what every joining reader is sent again): rmxd looks up
  // the held checksum; until 2026-12 it opened, validated and read the held version first.
  RMX_ASSIGN_OR_RETURN(double t_held, TimeMs([&] {
    return store.HeldChecksum(wire.owner, wire.learner, wire.version) == wire.checksum
               ? Status::Ok() : Status::Internal("the stored version is not found");
  }));
  RMX_ASSIGN_OR_RETURN(double t_full, TimeMs([&]() -> Status {
    RMX_ASSIGN_OR_RETURN(core::Model again, core::Open(wire));
    RMX_RETURN_IF_ERROR(registry.Validate(again));
    return store.GetModel(wire.owner, wire.learner, wire.version).status();
  }));
  f->repeat.push_back(t_held * 1e3);
  f->repeat_before.push_back(t_full * 1e3);
  return Status::Ok();
}

void ReportIntake(const BenchOptions& so, const std::string& n, const IntakeFigures& f) {
  Report(so, "intake", "sha256 " + n, Summarize(f.sha), "MB/s");
  Report(so, "intake", "open (checksum+meta) " + n, Summarize(f.open), "MB/s");
  Report(so, "intake", "cbor decode " + n, Summarize(f.cbor), "MB/s");
  Report(so, "intake", "validate (decode+checks) " + n, Summarize(f.validate), "MB/s");
  Report(so, "intake", "store put (commit) " + n, Summarize(f.put), "MB/s");
  Report(so, "intake", "store put, batch of received (<= 8, 32 MiB) " + n, Summarize(f.batch), "MB/s");
  Report(so, "intake", "one thread: open+validate+batch put " + n, Summarize(f.ceiling), "MB/s");
  Report(so, "intake", "repeat recognised (held checksum) " + n, Summarize(f.repeat), "us");
  Report(so, "intake", "repeat, open+validate+read first (old) " + n, Summarize(f.repeat_before), "us");
}

}  // namespace

Status RunIntake(const BenchOptions& o) {
  const std::vector<Size> sizes = IntakeSizes(o);
  learn::Registry registry;
  learn::RegisterBuiltinKinds(registry);
  const std::string dir = o.workdir + "/intake";
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir);
  RMX_ASSIGN_OR_RETURN(std::unique_ptr<store::Store> store, store::Store::Open(dir + "/store.db"));
  Note("intake: one process, no DDS; MB/s of the envelope per stage (store on " + dir + ")");
  uint64_t version = 1;
  tools::Progress progress("intake size", int(sizes.size()));
  BenchOptions so = o;
  so.progress = &progress;
  for (const Size& sz : sizes) {
    progress.Next(std::string(sz.name) + ", " + std::to_string(o.repeats) + " repeat(s)");
    RMX_ASSIGN_OR_RETURN(core::Model model, tools::SyntheticPropertyModel({"bench-a", "intake", 1, sz.bytes, 7, 0}));
    const double mb = double(core::Seal(model).ByteSize()) / 1e6;
    IntakeFigures figures;
    for (int r = 0; r < o.repeats; r++)
      RMX_RETURN_IF_ERROR(MeasureIntake(model, version, sz.bytes, mb, registry, *store, &figures));
    ReportIntake(so, sz.name, figures);
  }
  progress.Finish();
  return Status::Ok();
}

}  // namespace rmx::bench
