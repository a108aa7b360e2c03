// docs/results/kira.md, kira.json and the plots.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "repro.h"

namespace rmx::repro::kira {
namespace {

constexpr double kGuardMargin = 0.02;  // object-svm's default guard_margin

std::string Pct(double v, int digits = 1) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << 100 * v;
  return s.str();
}

std::string MeanSd(const std::vector<double>& v) { return Pct(Mean(v)) + " ± " + Pct(Sd(v)); }

Json Figures(const std::vector<double>& v) { return {{"values", v}, {"mean", Mean(v)}, {"sd", Sd(v)}}; }

std::vector<double> Field(const std::vector<Ceilings>& c, sim::Ceiling Ceilings::*which, bool recall) {
  std::vector<double> out;
  for (const auto& x : c) out.push_back(recall ? (x.*which).recall : (x.*which).precision);
  return out;
}

void MappingSection(std::ostream& md, Json& json, const Options& o, const MappingResult& a) {
  md << "## (a) Correctly mapped properties vs shared instances\n\n"
     << "amigobot (the paper's receiver) proposes the mapping to pioneer from n shared instances (RGB / RGB); "
     << "10 of pioneer's 14 properties exist on amigobot. Both robots hold all of each other's memberships "
     << "before the negotiation starts. Mean ± sd over " << o.seeds_a << " seeds (" << o.first_seed << "–"
     << o.first_seed + o.seeds_a - 1 << "). Paper (Fig. 5): 8 of 10 mapped correctly with all instances.\n\n"
     << "A negotiation that agrees nothing counts as 0 pairs: the proposer's evidence selected no pair, or the "
     << "responder rejected every proposed one.\n\n"
     << "| shared instances | correct pairs | pairs mapped | none selected | rejected |\n|---|---|---|---|---|\n";
  std::ofstream dat(o.out + "/kira-a.dat");
  for (int n : o.shared_counts) {
    const auto& c = a.correct.at(n);
    const auto& m = a.mapped.at(n);
    const int rejected = a.rejected.count(n) ? a.rejected.at(n) : 0;
    const int none = a.none_selected.count(n) ? a.none_selected.at(n) : 0;
    md << "| " << n << " | " << std::fixed << std::setprecision(2) << Mean(c) << " ± " << Sd(c) << " | " << Mean(m)
       << " ± " << Sd(m) << " | " << none << " | " << rejected << " |\n";
    dat << n << " " << Mean(c) << " " << Sd(c) << " " << Mean(m) << "\n";
    json["mapping_vs_shared"].push_back(
        {{"shared_instances", n}, {"correct_pairs", Figures(c)}, {"pairs_mapped", Figures(m)}, {"none_selected", none}, {"rejected", rejected}});
  }
  md << "\n![mapped properties](kira-a.png)\n\n";
  std::ofstream gp(o.out + "/kira-a.gp");
  gp << "set terminal pngcairo size 600,400\nset output '" << o.out << "/kira-a.png'\nset xlabel 'shared instances'\n"
     << "set ylabel 'properties'\nset logscale x\nset yrange [0:11]\nset key bottom right\n"
     << "plot '" << o.out << "/kira-a.dat' using 1:2:3 with yerrorlines title 'correct pairs (mean ± sd)', "
     << "'' using 1:4 with linespoints title 'pairs mapped', 8 title 'paper: 8 of 10' dt 2\n";
}

// The learning-curve table and plot of one condition.
void CurveSection(std::ostream& md, Json& jc, const Options& o, const ConditionResult& r,
                  const std::vector<std::string>& learners) {
  md << "| learner |";
  for (int k : o.ks) md << " k=" << k << " recall / precision |";
  md << "\n|---|";
  for (size_t i = 0; i < o.ks.size(); i++) md << "---|";
  md << "\n";
  std::ofstream dat(o.out + "/kira-b-" + r.condition.slug + ".dat");
  for (int k : o.ks) {
    dat << k;
    for (const auto& l : MainLearners())
      dat << " " << 100 * Mean(r.learners.at(l).recall.at(k)) << " " << 100 * Mean(r.learners.at(l).precision.at(k));
    dat << "\n";
  }
  for (const auto& l : learners) {
    const Curve& c = r.learners.at(l);
    md << "| " << l << " |";
    Json jl = {{"learner", l}, {"k", Json::array()}};
    for (int k : o.ks) {
      md << " " << MeanSd(c.recall.at(k)) << " / " << MeanSd(c.precision.at(k)) << " |";
      jl["k"].push_back({{"k", k}, {"recall", Figures(c.recall.at(k))}, {"precision", Figures(c.precision.at(k))}});
    }
    md << "\n";
    jc["learners"].push_back(jl);
  }
  std::ofstream gp(o.out + "/kira-b-" + r.condition.slug + ".gp");
  const std::string d = o.out + "/kira-b-" + r.condition.slug + ".dat";
  const std::string titles = "own transfer transfer+learn raw-own raw-transfer raw-transfer+learn";
  gp << "set terminal pngcairo size 900,420\nset output '" << o.out << "/kira-b-" << r.condition.slug << ".png'\n"
     << "set multiplot layout 1,2 title '" << r.condition.name << "'\nset xlabel 'own instances per object'\n"
     << "set key bottom right font ',8'\nset yrange [0:100]\nset ylabel 'recall %'\n"
     << "plot for [i=0:5] '" << d << "' using 1:(column(2+2*i)) with linespoints title word('" << titles << "', i+1), "
     << 100 * Mean(Field(r.ceilings, &Ceilings::properties_shared, true)) << " title 'property ceiling' dt 2\n"
     << "set ylabel 'precision %'\nplot for [i=0:5] '" << d << "' using 1:(column(3+2*i)) with linespoints title word('"
     << titles << "', i+1)\nunset multiplot\n";
}

double MeanAt(const ConditionResult& r, const std::string& l, int k, bool recall) {
  const Curve& c = r.learners.at(l);
  return Mean(recall ? c.recall.at(k) : c.precision.at(k));
}

// The checks for one condition, as measured.
void ChecksSection(std::ostream& md, Json& jc, const Options& o, const ConditionResult& r) {
  const double t0r = std::max(MeanAt(r, "objects-transfer", 0, true), MeanAt(r, "objects-transfer-learn", 0, true));
  const double t0p = std::max(MeanAt(r, "objects-transfer", 0, false), MeanAt(r, "objects-transfer-learn", 0, false));
  const int five = 5;
  const bool has5 = r.learners.at("objects-own").recall.count(five);
  const double o5r = has5 ? MeanAt(r, "objects-own", five, true) : 0, o5p = has5 ? MeanAt(r, "objects-own", five, false) : 0;
  const double prop = Mean(Field(r.ceilings, &Ceilings::properties_shared, true));
  const double bayes = Mean(Field(r.ceilings, &Ceilings::bayes_shared, true));
  double slack = 1;
  for (int k : o.ks)
    for (bool recall : {true, false}) {
      const double best = std::max(MeanAt(r, "objects-transfer", k, recall), MeanAt(r, "objects-own", k, recall));
      slack = std::min(slack, MeanAt(r, "objects-transfer-learn", k, recall) - best);
    }
  md << "- transfer (+ learn) at 0 own instances: " << Pct(t0r) << " / " << Pct(t0p) << "; own learning at 5: "
     << Pct(o5r) << " / " << Pct(o5p) << " — " << (t0r > o5r && t0p > o5p ? "**beats it**" : "**does not beat it**")
     << ".\n- against the ceilings (recall): " << std::setprecision(2) << std::fixed << t0r / prop
     << " of the property ceiling, " << t0r / bayes << " of the Bayes ceiling.\n"
     << "- transfer + learn against the better of transfer alone and own learning alone, worst k and figure: "
     << (slack >= 0 ? "+" : "") << Pct(slack) << " points (the guard margin is " << Pct(kGuardMargin, 0) << ").\n\n";
  jc["checks"] = {{"transfer_at_0", {{"recall", t0r}, {"precision", t0p}}},
                  {"own_at_5", {{"recall", o5r}, {"precision", o5p}}},
                  {"beats_own_at_5", t0r > o5r && t0p > o5p},
                  {"of_property_ceiling", t0r / prop},
                  {"of_bayes_ceiling", t0r / bayes},
                  {"transfer_learn_min_slack", slack},
                  {"guard_margin", kGuardMargin}};
}

void ConditionSection(std::ostream& md, Json& json, const Options& o, const ConditionResult& r) {
  const Condition& c = r.condition;
  Json jc = {{"condition", c.name}, {"slug", c.slug}, {"receiver", c.paper_direction ? "amigobot" : "pioneer"},
             {"sender", c.paper_direction ? "pioneer" : "amigobot"}, {"amigobot_colour", c.hsv ? "hsv" : "rgb"},
             {"seeds", int(r.correct_pairs.size())}, {"correct_pairs", Figures(r.correct_pairs)},
             {"pairs_mapped", Figures(r.pairs_mapped)}, {"sender_support_vectors", Figures(r.support_vectors)}};
  jc["ceilings"] = {{"property_shared", {{"recall", Figures(Field(r.ceilings, &Ceilings::properties_shared, true))},
                                         {"precision", Figures(Field(r.ceilings, &Ceilings::properties_shared, false))}}},
                    {"bayes_shared", {{"recall", Figures(Field(r.ceilings, &Ceilings::bayes_shared, true))},
                                      {"precision", Figures(Field(r.ceilings, &Ceilings::bayes_shared, false))}}},
                    {"bayes_all", {{"recall", Figures(Field(r.ceilings, &Ceilings::bayes_all, true))},
                                   {"precision", Figures(Field(r.ceilings, &Ceilings::bayes_all, false))}}}};
  md << "### " << c.name << "\n\nMapping: " << std::fixed << std::setprecision(1) << Mean(r.correct_pairs)
     << " of 10 shared properties mapped correctly (" << Mean(r.pairs_mapped) << " pairs). The sender's object "
     << "classifier sends " << std::setprecision(0) << Mean(r.support_vectors) << " support vectors.\n\n"
     << "The world's ceilings on the receiver's test instances (recall / precision): property combinations "
     << MeanSd(Field(r.ceilings, &Ceilings::properties_shared, true)) << " / "
     << MeanSd(Field(r.ceilings, &Ceilings::properties_shared, false)) << "; Bayes over the shared camera domains "
     << MeanSd(Field(r.ceilings, &Ceilings::bayes_shared, true)) << " / "
     << MeanSd(Field(r.ceilings, &Ceilings::bayes_shared, false)) << "; Bayes over all the receiver senses "
     << MeanSd(Field(r.ceilings, &Ceilings::bayes_all, true)) << " / " << MeanSd(Field(r.ceilings, &Ceilings::bayes_all, false))
     << ".\n\n";
  std::vector<std::string> learners = MainLearners();
  if (c.ablations) learners.insert(learners.end(), AblationLearners().begin(), AblationLearners().end());
  CurveSection(md, jc, o, r, learners);
  md << "\n";
  ChecksSection(md, jc, o, r);
  md << "![" << c.slug << "](kira-b-" << c.slug << ".png)\n\n";
  json["conditions"].push_back(jc);
}

void SweepSection(std::ostream& md, Json& json, const Options& o, const std::vector<ConditionResult>& sweep) {
  if (sweep.empty()) return;
  md << "## (c) Against the world's difficulty\n\nThe paper's direction, RGB / RGB, with the probability that a side "
     << "shows another colour or texture (view change) swept; " << o.sweep_seeds << " seeds each. Recall / precision.\n\n"
     << "| view change | property ceiling | Bayes ceiling | own k=5 | transfer k=0 | transfer+learn k=0 | transfer+learn k=5 |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& r : sweep) {
    const auto fig = [&](const std::string& l, int k) {
      return Pct(MeanAt(r, l, k, true)) + " / " + Pct(MeanAt(r, l, k, false));
    };
    md << "| " << r.condition.world.view_change << " | " << Pct(Mean(Field(r.ceilings, &Ceilings::properties_shared, true)))
       << " | " << Pct(Mean(Field(r.ceilings, &Ceilings::bayes_shared, true))) << " | " << fig("objects-own", 5) << " | "
       << fig("objects-transfer", 0) << " | " << fig("objects-transfer-learn", 0) << " | " << fig("objects-transfer-learn", 5)
       << " |\n";
    Json js = {{"view_change", r.condition.world.view_change}, {"learners", Json::array()}};
    for (const auto& l : {"objects-own", "objects-transfer", "objects-transfer-learn"})
      for (int k : {0, 5})
        js["learners"].push_back({{"learner", l}, {"k", k}, {"recall", Figures(r.learners.at(l).recall.at(k))},
                                  {"precision", Figures(r.learners.at(l).precision.at(k))}});
    js["property_ceiling"] = Figures(Field(r.ceilings, &Ceilings::properties_shared, true));
    js["bayes_ceiling"] = Figures(Field(r.ceilings, &Ceilings::bayes_shared, true));
    json["sweep"].push_back(js);
  }
  md << "\n";
}

}  // namespace

Status WriteReport(const Options& o, const MappingResult& a, const std::vector<ConditionResult>& b,
                   const std::vector<ConditionResult>& sweep, double minutes, const std::string& command) {
  const sim::WorldOptions w = KiraWorldOptions();
  std::ostringstream md;
  Json json = {{"command", command}, {"minutes", minutes}, {"paper", {{"transfer_recall", 0.740}, {"transfer_precision", 0.737},
               {"own_5_recall", 0.538}, {"own_5_precision", 0.372}, {"mapped_of_10", 8}}}};
  json["world"] = {{"objects", kObjects}, {"instances", kInstances}, {"train", kTrain}, {"property_instances", kPropertyInstances},
                   {"shared_context", {kSharedBegin, kSharedEnd}}, {"spread_scale", w.spread_scale}, {"views", w.views},
                   {"view_scale", w.view_scale}, {"view_change", w.view_change}};
  md << "# Kira 2010 reproduced over DDS\n\nGenerated by `" << command << "` in " << std::fixed << std::setprecision(1)
     << minutes << " min. Two real rmxd processes per run on loopback DDS. Every number is as measured; the paper's are "
     << "beside them. How to read it and what was changed to get here: the *Reading* section at the end.\n\n"
     << "**The world** (lib/sim, `KiraWorldOptions`): 34 objects, 100 instances each, 70 to train and 30 to test. "
     << "Colour (6 properties) and texture (4) are dealt so that a colour + texture pair repeats only once all 24 are taken; "
     << "an object's true value strays from its property's prototype with sd .10 (colour) and .06 (texture), "
     << "against sensor noise .08 / .05 (amigobot) and .088 / .0575 (pioneer, whose camera also has another colour response): "
     << "object spread / sensor noise = 1.25 (colour), 1.2 (texture). Each object has 3 sides; a side strays .05 / .03 "
     << "more and shows another colour (or texture) property with probability " << w.view_change << ". Pioneer's laser adds "
     << "shape and size (missing in 10 % of readings). Each robot trains its properties on " << kPropertyInstances
     << " labelled instances per property of its own sensing.\n\n";
  MappingSection(md, json, o, a);
  md << "## (b) Receiver recall / precision vs its own training instances per object\n\n"
     << "Macro-averaged over the 34 objects on the receiver's 30 test instances per object; mean ± sd over "
     << o.seeds_b << " seeds. The robots first share a context of 30 instances per object (neither test nor own training "
     << "instances of the receiver), from which the receiver negotiates the mapping and its value map. `transfer`: the "
     << "sender's classifier translated and used as it is; `transfer-learn`: its translated support vectors become "
     << "instances beside the receiver's own. Paper (Fig. 7, amigobot receiving, properties, same colour space): transfer + "
     << "learning 74.0 / 73.7 with no own instance, own learning 53.8 / 37.2 after 5; raw-feature transfer fails when "
     << "the colour spaces differ (Fig. 8).\n\n";
  for (const auto& r : b) ConditionSection(md, json, o, r);
  SweepSection(md, json, o, sweep);
  std::ofstream(o.out + "/kira.json") << json.dump(1) << "\n";
  std::string existing;
  {
    std::ifstream in(o.out + "/kira-reading.md");
    std::stringstream buf;
    buf << in.rdbuf();
    existing = buf.str();
  }
  std::ofstream(o.out + "/kira.md") << md.str() << existing;
  for (const auto& plot : {std::string("kira-a")})
    if (std::system(("gnuplot " + o.out + "/" + plot + ".gp").c_str()) != 0) std::fprintf(stderr, "gnuplot %s failed\n", plot.c_str());
  for (const auto& r : b)
    if (std::system(("gnuplot " + o.out + "/kira-b-" + r.condition.slug + ".gp").c_str()) != 0)
      std::fprintf(stderr, "gnuplot for %s failed\n", r.condition.slug.c_str());
  return Status::Ok();
}

}  // namespace rmx::repro::kira
