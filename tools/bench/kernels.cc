// Learner kernels, in one process (no daemon, no DDS), each over a range of sizes (its growth curve)
// and, where a library does the same job, next to that library on the same data:
//   memberships/s of a property learner vs a plain Eigen loop over the same Gaussians (taken from its
//   snapshot); object-svm training time vs instances vs cv::ml::SVM (built-in RBF, same C, γ and
//   stopping rule) one-vs-rest on the same rows; replay UPDATE and EXTRACT time vs size; traversability
//   inference per segment vs channels, one segment at a time and in one batch, vs the same nets and
//   weights in OpenCV's dnn module (bench/cost_nets.h); q-reuse Sarsa(λ) steps/s vs tilings; object-svm merge time vs
//   the peer model's size.
#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/ml.hpp>
#include <random>

#include "bench/bench.h"
#include "bench/cost_nets.h"
#include "core/cbor.h"
#include "learn/object_svm_learner.h"
#include "learn/property_learner.h"
#include "learn/q_reuse_learner.h"
#include "learn/replay_learner.h"
#include "learn/traversability_learner.h"

namespace rmx::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::vector<std::string> Names(const std::string& prefix, int n) {
  std::vector<std::string> v;
  for (int i = 0; i < n; i++) v.push_back(prefix + std::to_string(i));
  return v;
}

// n rows in d dims around `classes` well-separated centres, labels "c0", "c1", ...
core::Dataset Clusters(long n, int d, int classes, double spread, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, spread);
  core::Dataset ds;
  ds.features = Names("x", d);
  ds.x.resize(n, d);
  for (long i = 0; i < n; i++) {
    const int c = int(i % classes);
    for (int j = 0; j < d; j++) ds.x(i, j) = (j == c % d ? 1.0 + c / d : 0.0) + g(rng);
    ds.labels.push_back("c" + std::to_string(c));
  }
  return ds;
}

// "series @size": CSV-safe (no commas), and scripts/bench-plots.sh splits it at " @".
std::string Label(const std::string& what, long size) { return what + " @" + std::to_string(size); }

// ---- memberships ------------------------------------------------------------------------------

// The property learner's Gaussians, read back from its snapshot, evaluated by a plain Eigen loop.
struct PlainGaussians {
  std::vector<std::vector<std::pair<Eigen::VectorXd, Eigen::LLT<Eigen::MatrixXd>>>> props;
  Status Load(const core::Model& m) {
    RMX_ASSIGN_OR_RETURN(core::Json j, core::FromCbor(m.payload));
    for (const auto& p : j["properties"]) {
      RMX_ASSIGN_OR_RETURN(Eigen::MatrixXd means, core::ReadMatrix(p["means"], "means"));
      std::vector<std::pair<Eigen::VectorXd, Eigen::LLT<Eigen::MatrixXd>>> comps;
      for (long c = 0; c < means.cols(); c++) {
        RMX_ASSIGN_OR_RETURN(Eigen::MatrixXd cov, core::ReadMatrix(p["covariances"][size_t(c)], "cov"));
        comps.emplace_back(means.col(c), Eigen::LLT<Eigen::MatrixXd>(cov));
      }
      props.push_back(std::move(comps));
    }
    return Status::Ok();
  }
  void Memberships(const Eigen::VectorXd& x, std::vector<double>* out) const {
    out->resize(props.size());
    for (size_t p = 0; p < props.size(); p++) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& [mean, llt] : props[p]) {
        const Eigen::VectorXd z = llt.matrixL().solve(x - mean);
        best = std::min(best, z.squaredNorm());
      }
      (*out)[p] = std::max(std::exp(-0.5 * best), learn::PropertyLearner::kMinMembership);
    }
  }
};

Status Memberships(const BenchOptions& o) {
  const int d = 3;
  const long queries = o.smoke ? 2000 : 20000;
  for (int props : o.smoke ? std::vector<int>{4} : std::vector<int>{2, 8, 32, 128}) {
    learn::PropertyLearner pl({"bench", "color", "color.rgb", Names("x", d), 1}, {1, 1e-3, {}});
    RMX_RETURN_IF_ERROR(pl.Train(Clusters(props * 40L, d, props, 0.2, 3)));
    RMX_ASSIGN_OR_RETURN(core::Model snap, pl.Snapshot());
    PlainGaussians plain;
    RMX_RETURN_IF_ERROR(plain.Load(snap));
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-0.5, 2.5);
    std::vector<Eigen::VectorXd> xs(static_cast<size_t>(queries), Eigen::VectorXd::Zero(d));
    for (auto& x : xs)
      for (int j = 0; j < d; j++) x[j] = u(rng);
    // Same answers, or the comparison is void.
    std::vector<double> ref;
    plain.Memberships(xs[0], &ref);
    RMX_ASSIGN_OR_RETURN(std::vector<double> got, pl.Memberships(xs[0]));
    for (size_t p = 0; p < ref.size(); p++)
      if (std::abs(ref[p] - got[p]) > 1e-9 * std::max(1.0, ref[p]))
        return Status::Internal("plain Eigen memberships differ from the learner's");
    std::vector<double> rmx, eig, ratio;
    for (int r = 0; r < o.repeats; r++) {
      auto t0 = Clock::now();
      double sink = 0;
      for (const auto& x : xs) {
        RMX_ASSIGN_OR_RETURN(std::vector<double> s, pl.Memberships(x));
        sink += s[0];
      }
      const double t_rmx = Seconds(t0);
      t0 = Clock::now();
      std::vector<double> s;
      for (const auto& x : xs) {
        plain.Memberships(x, &s);
        sink += s[0];
      }
      const double t_eig = Seconds(t0);
      if (!std::isfinite(sink)) return Status::Internal("non-finite membership");
      rmx.push_back(double(queries) / t_rmx);
      eig.push_back(double(queries) / t_eig);
      ratio.push_back(t_eig / t_rmx);
    }
    Report(o, "kernels", Label("memberships/s rmx", props), Summarize(rmx), "obs/s");
    Report(o, "kernels", Label("memberships/s plain-eigen", props), Summarize(eig), "obs/s");
    Report(o, "kernels", Label("memberships ratio", props), Summarize(ratio), "rmx/eigen");
  }
  return Status::Ok();
}

// ---- SVM training -----------------------------------------------------------------------------

// What ObjectSvmLearner's fit does, with OpenCV's own RBF kernel: one C-SVC per class, one vs rest.
Status OpenCvOneVsRest(const core::Dataset& ds, double c, double gamma) {
  cv::Mat samples(int(ds.size()), int(ds.x.cols()), CV_32F);
  for (long i = 0; i < ds.size(); i++)
    for (long j = 0; j < ds.x.cols(); j++) samples.at<float>(int(i), int(j)) = float(ds.x(i, j));
  for (const auto& cls : ds.Classes()) {
    cv::Mat y(int(ds.size()), 1, CV_32S);
    for (long i = 0; i < ds.size(); i++) y.at<int>(int(i)) = ds.labels[size_t(i)] == cls ? 1 : -1;
    cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
    svm->setType(cv::ml::SVM::C_SVC);
    svm->setKernel(cv::ml::SVM::RBF);
    svm->setGamma(gamma);
    svm->setC(c);
    svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 1000000, 1e-5));
    if (!svm->train(samples, cv::ml::ROW_SAMPLE, y)) return Status::Internal("cv::ml::SVM did not train");
  }
  return Status::Ok();
}

Status SvmTraining(const BenchOptions& o) {
  const int d = 6, classes = 3;
  for (long n : o.smoke ? std::vector<long>{60} : std::vector<long>{100, 200, 400, 800, 1600}) {
    const core::Dataset ds = Clusters(n, d, classes, 0.5, 11);
    std::vector<double> rmx, cv_ms, ratio;
    for (int r = 0; r < o.repeats; r++) {
      learn::ObjectSvmOptions opts;  // rbf, C = 10, γ = 1/d
      learn::ObjectSvmLearner svm({"bench", "objects", "", ds.features, 1}, opts);
      auto t0 = Clock::now();
      RMX_RETURN_IF_ERROR(svm.Train(ds));
      const double t_rmx = Seconds(t0);
      t0 = Clock::now();
      RMX_RETURN_IF_ERROR(OpenCvOneVsRest(ds, opts.c, 1.0 / d));
      const double t_cv = Seconds(t0);
      rmx.push_back(t_rmx * 1e3);
      cv_ms.push_back(t_cv * 1e3);
      ratio.push_back(t_rmx / t_cv);
    }
    Report(o, "kernels", Label("svm train ms rmx", n), Summarize(rmx), "ms");
    Report(o, "kernels", Label("svm train ms opencv", n), Summarize(cv_ms), "ms");
    Report(o, "kernels", Label("svm train ratio", n), Summarize(ratio), "rmx/opencv");
  }
  return Status::Ok();
}

// ---- SVM merge --------------------------------------------------------------------------------

Status SvmMerge(const BenchOptions& o) {
  const int d = 6, classes = 3;
  for (long n : o.smoke ? std::vector<long>{60} : std::vector<long>{100, 200, 400, 800}) {
    learn::ObjectSvmLearner peer({"peer", "objects", "", Names("x", d), 2}, {});
    RMX_RETURN_IF_ERROR(peer.Train(Clusters(n, d, classes, 0.3, 13)));
    RMX_ASSIGN_OR_RETURN(core::Model pm, peer.Snapshot());
    pm.owner = "peer";
    pm.learner = "objects";
    pm.version = 1;
    const core::Dataset own = Clusters(60, d, classes, 0.3, 17);
    std::vector<double> ms;
    for (int r = 0; r < o.repeats; r++) {
      learn::ObjectSvmLearner svm({"bench", "objects", "", own.features, 1}, {});
      RMX_RETURN_IF_ERROR(svm.Train(own));
      const auto t0 = Clock::now();
      auto rep = svm.Merge(pm, core::Mapping::Identity());
      // The merge guard may refuse (held-out accuracy would drop): that is the same work, timed too.
      if (!rep.ok() && rep.status().code() != Code::kFailedPrecondition) return rep.status();
      ms.push_back(Seconds(t0) * 1e3);
    }
    Report(o, "kernels", Label("svm merge ms", long(pm.payload.size())), Summarize(ms), "ms");
  }
  return Status::Ok();
}

// ---- replay -----------------------------------------------------------------------------------

Status Replay(const BenchOptions& o) {
  const int d = 4;
  for (long n : o.smoke ? std::vector<long>{40} : std::vector<long>{50, 100, 200, 400}) {
    std::vector<double> update_ms, extract_ms;
    for (int r = 0; r < o.repeats; r++) {
      learn::ReplayLearnerOptions opts;
      if (o.smoke) {
        opts.epochs = 1;
        opts.samples = 20;
      }
      learn::ReplayLearner rl({"bench", "replay", "", Names("x", d), 1}, opts);
      RMX_RETURN_IF_ERROR(rl.Train(Clusters(n, d, 2, 0.1, 19)));  // first UPDATE: two classes
      auto t0 = Clock::now();
      RMX_RETURN_IF_ERROR(rl.Train(Clusters(n, d, 3, 0.1, 23)));  // UPDATE with replay of what it knew
      update_ms.push_back(Seconds(t0) * 1e3);
      t0 = Clock::now();
      const core::Dataset ex = rl.Extract(29);
      extract_ms.push_back(Seconds(t0) * 1e3);
      (void)ex;  // rows extracted: what the classes accept, not a measure of speed
    }
    Report(o, "kernels", Label("replay UPDATE ms", n), Summarize(update_ms), "ms");
    Report(o, "kernels", Label("replay EXTRACT ms", n), Summarize(extract_ms), "ms");
  }
  return Status::Ok();
}

// ---- traversability ---------------------------------------------------------------------------

// Largest |difference| between two assessments, relative to the larger magnitude (at least 1).
double Disagreement(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double worst = 0;
  for (long i = 0; i < a.size(); i++)
    worst = std::max(worst, std::abs(a[i] - b[i]) / std::max({1.0, std::abs(a[i]), std::abs(b[i])}));
  return worst;
}

// Training rows (heights around 0, labelled with their summed magnitude) and `segments` segments to
// assess, one per column, drawn in that order from one seeded generator.
struct TerrainData {
  core::Dataset train;
  Eigen::MatrixXd segments;
};

TerrainData MakeTerrainData(long segments) {
  std::mt19937_64 rng(31);
  std::normal_distribution<double> g(0, 0.05);
  TerrainData d;
  d.train.features = Names("h", learn::kTraversabilityInputs);
  d.train.x.resize(128, learn::kTraversabilityInputs);
  for (long i = 0; i < d.train.x.size(); i++) d.train.x.data()[i] = g(rng);
  for (long i = 0; i < d.train.size(); i++) d.train.labels.push_back(std::to_string(d.train.x.row(i).cwiseAbs().sum()));
  d.segments.resize(learn::kTraversabilityInputs, segments);
  for (long i = 0; i < d.segments.size(); i++) d.segments.data()[i] = g(rng);
  return d;
}

// Runs `run` `repeats` times, appending each run's microseconds per item (`per` items a run) to `us`.
Status TimeUs(int repeats, const std::function<Status()>& run, std::vector<double>* us, long per) {
  for (int r = 0; r < repeats; r++) {
    const auto t0 = Clock::now();
    RMX_RETURN_IF_ERROR(run());
    us->push_back(Seconds(t0) * 1e6 / double(per));
  }
  return Status::Ok();
}

// The learner's own answers one at a time, against its batch path and the same nets in OpenCV's dnn.
Status CheckTraversabilityAgreement(const learn::TraversabilityLearner& tl, OpenCvCostNets& cv_nets,
                                    const Eigen::MatrixXd& all) {
  const long segments = all.cols();
  Eigen::VectorXd own_cost(segments), own_a(segments);
  for (long i = 0; i < segments; i++) {
    RMX_ASSIGN_OR_RETURN(learn::TerrainAssessment a, tl.AssessOwn(all.col(i)));
    own_cost[i] = a.cost;
    own_a[i] = a.a;
  }
  Eigen::VectorXd cost, a;
  RMX_RETURN_IF_ERROR(tl.AssessOwnBatch(all, &cost, &a));
  if (Disagreement(cost, own_cost) > 1e-9 || Disagreement(a, own_a) > 1e-9)
    return Status::Internal("AssessOwnBatch disagrees with AssessOwn");
  Assess(cv_nets, all, &cost, &a);
  // float32 in OpenCV: agreement to single precision, relative to the larger magnitude.
  const double cv_off = std::max(Disagreement(cost, own_cost), Disagreement(a, own_a));
  if (cv_off > 1e-4)
    return Status::Internal("the OpenCV dnn copy of the nets disagrees with AssessOwn by " + std::to_string(cv_off));
  return Status::Ok();
}

// Microseconds per segment of each repeat: rmx one at a time and in one batch, OpenCV's dnn likewise.
struct TraversabilityTimes {
  std::vector<double> one, batch, cv_one, cv_batch;
};

Status TimeTraversability(int repeats, const learn::TraversabilityLearner& tl, OpenCvCostNets& cv_nets,
                          const Eigen::MatrixXd& all, TraversabilityTimes* t) {
  const long segments = all.cols();
  Eigen::VectorXd cost, a;
  double sink = 0;
  // One thread, as rmx's Eigen runs: the ratio compares the code, not the core count.
  struct OneCvThread {
    const int before = cv::getNumThreads();
    OneCvThread() { cv::setNumThreads(1); }
    ~OneCvThread() { cv::setNumThreads(before); }
  } one_cv_thread;
  RMX_RETURN_IF_ERROR(TimeUs(
      repeats,
      [&]() -> Status {
        for (long i = 0; i < segments; i++) {
          RMX_ASSIGN_OR_RETURN(learn::TerrainAssessment s, tl.AssessOwn(all.col(i)));
          sink += s.cost + s.a;
        }
        return Status::Ok();
      },
      &t->one, segments));
  RMX_RETURN_IF_ERROR(TimeUs(
      repeats,
      [&]() -> Status {
        RMX_RETURN_IF_ERROR(tl.AssessOwnBatch(all, &cost, &a));
        sink += cost.sum() + a.sum();
        return Status::Ok();
      },
      &t->batch, segments));
  RMX_RETURN_IF_ERROR(TimeUs(
      repeats,
      [&] {
        for (long i = 0; i < segments; i++) {
          Assess(cv_nets, all.col(i), &cost, &a);
          sink += cost[0] + a[0];
        }
        return Status::Ok();
      },
      &t->cv_one, segments));
  RMX_RETURN_IF_ERROR(TimeUs(
      repeats,
      [&] {
        Assess(cv_nets, all, &cost, &a);
        sink += cost.sum() + a.sum();
        return Status::Ok();
      },
      &t->cv_batch, segments));
  if (!std::isfinite(sink)) return Status::Internal("non-finite assessment");
  return Status::Ok();
}

void ReportTraversability(const BenchOptions& o, int channels, const TraversabilityTimes& t) {
  std::vector<double> ratio_one, ratio_batch;
  for (size_t r = 0; r < t.one.size(); r++) {
    ratio_one.push_back(t.one[r] / t.cv_one[r]);
    ratio_batch.push_back(t.batch[r] / t.cv_batch[r]);
  }
  Report(o, "kernels", Label("traversability us/segment", channels), Summarize(t.one), "us");
  Report(o, "kernels", Label("traversability us/segment opencv-dnn", channels), Summarize(t.cv_one), "us");
  Report(o, "kernels", Label("traversability ratio", channels), Summarize(ratio_one), "rmx/opencv");
  Report(o, "kernels", Label("traversability batch us/segment", channels), Summarize(t.batch), "us");
  Report(o, "kernels", Label("traversability batch us/segment opencv-dnn", channels), Summarize(t.cv_batch), "us");
  Report(o, "kernels", Label("traversability batch ratio", channels), Summarize(ratio_batch), "rmx/opencv");
}

Status Traversability(const BenchOptions& o) {
  const TerrainData data = MakeTerrainData(o.smoke ? 200 : 2000);
  for (int channels : o.smoke ? std::vector<int>{4} : std::vector<int>{4, 8, 16, 32}) {
    learn::TraversabilityOptions opts;
    opts.regressor_epochs = 2;
    opts.autoencoder_epochs = 2;
    opts.channels = channels;
    learn::TraversabilityLearner tl({"bench", "terrain", "", data.train.features, 1}, opts);
    RMX_RETURN_IF_ERROR(tl.Train(data.train));
    RMX_ASSIGN_OR_RETURN(core::Model snap, tl.Snapshot());
    RMX_ASSIGN_OR_RETURN(OpenCvCostNets cv_nets, OpenCvCostNetsFromPayload(snap.payload));
    RMX_RETURN_IF_ERROR(CheckTraversabilityAgreement(tl, cv_nets, data.segments));
    TraversabilityTimes times;
    RMX_RETURN_IF_ERROR(TimeTraversability(o.repeats, tl, cv_nets, data.segments, &times));
    ReportTraversability(o, channels, times);
  }
  return Status::Ok();
}

// ---- Sarsa ------------------------------------------------------------------------------------

Status Sarsa(const BenchOptions& o) {
  for (int tilings : o.smoke ? std::vector<int>{4} : std::vector<int>{4, 8, 16, 32}) {
    std::vector<double> sps;
    for (int r = 0; r < o.repeats; r++) {
      learn::QReuseOptions opts;
      opts.tilings = tilings;
      learn::QReuseLearner q({"bench", "arm", "", {}, uint64_t(r + 1)}, opts);
      auto steps_of = [&] {
        for (const auto& [k, v] : q.Stats().figures)
          if (k == "steps") return v;
        return 0.0;
      };
      const double before = steps_of();
      const auto t0 = Clock::now();
      RMX_RETURN_IF_ERROR(q.RunEpisodes(o.smoke ? 2 : 25).status());
      const double s = Seconds(t0);
      sps.push_back((steps_of() - before) / s);
    }
    Report(o, "kernels", Label("sarsa steps/s", tilings), Summarize(sps), "steps/s");
  }
  return Status::Ok();
}

}  // namespace

Status RunKernels(const BenchOptions& o) {
  Note("kernels: one process, learners of lib/learn on synthetic data; growth over sizes, library ratio where one does the same job");
  const std::vector<std::pair<std::string, Status (*)(const BenchOptions&)>> kernels = {
      {"memberships", Memberships}, {"svm training", SvmTraining}, {"svm merge", SvmMerge},
      {"replay", Replay},           {"traversability", Traversability}, {"sarsa", Sarsa}};
  tools::Progress progress("kernel", int(kernels.size()));
  BenchOptions so = o;
  so.progress = &progress;
  for (const auto& [name, run] : kernels) {
    progress.Next(name);
    RMX_RETURN_IF_ERROR(run(so).Annotate(name));
  }
  progress.Finish();
  return Status::Ok();
}

}  // namespace rmx::bench
