// repro-chained: chained learning (Potnis 2018) between separate rmxd processes over DDS. One run =
// one data set × one camera arrangement: robot-a is taught from labelled images, robots b, c, d learn
// in a chain from the labels of the robot before them on the scenes they all see (co-located), and
// robot-n adopts robot-a's published model as it is (non-co-located transfer). Every robot is then
// measured on the same test images through its own camera.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/progress.h"
#include "core/cbor.h"
#include "core/dataset.h"
#include "core/status.h"

namespace rmx::repro {

using core::Json;

struct DataSet {
  std::string name;          // "colours" or "digits"
  std::string features;      // the image-classifier extractor
  int width = 0, height = 0, channels = 3;
  core::Dataset train, shared, holdout, test;  // pixel rows; shared keeps its true labels for scoring
  std::string describe;      // one line for the report
};

struct Arrangement {
  std::string name;          // "same camera", "good -> degraded", "degraded -> good"
  std::string teacher_camera, student_camera;  // robot-n has the students' camera
};

struct Hop {
  std::string robot, camera;
  int depth = 0;
  long labels_used = 0;       // teacher labels it trained on (0 for robot-a)
  double label_accuracy = -1; // share of those labels that were right (its teacher on the shared scenes)
  double holdout_accuracy = -1;  // from its model's provenance (-1: none)
  double accuracy = 0, precision = 0, recall = 0, f1 = 0;  // on the test set, macro over classes
  std::vector<std::string> classes;
  Eigen::MatrixXi confusion;
  double seconds = 0;         // its training time
};

struct RunResult {
  std::string data_set, arrangement;
  std::vector<Hop> chain;     // robot-a (depth 0), b, c, d
  Hop direct;                 // robot-n: robot-a's model on the students' camera
  Status status;
};

struct Settings {
  int first_domain = 171;
  std::string workdir = "out/repro-chained";
  std::string out = "docs/results";
  bool quick = false;
  std::string command_line;
  tools::Progress* progress = nullptr;  // where lines of a run go (above the progress line); stderr if none
};

// A line of a run's log: through the progress display when there is one.
void Say(const Settings& s, const std::string& line);

Result<DataSet> MakeColours(const Settings& s);
Result<DataSet> MakeDigits(const Settings& s);
std::vector<Arrangement> Arrangements();

RunResult RunChain(const Settings& s, const DataSet& d, const Arrangement& a, int domain);

Status WriteReport(const Settings& s, const std::vector<DataSet>& sets, const std::vector<RunResult>& runs, double seconds);

}  // namespace rmx::repro
